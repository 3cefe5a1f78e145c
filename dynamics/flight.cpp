#include "dynamics/flight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "dynamics/flight_observer.hpp"
#include "dynamics/format.hpp"

namespace gsashape::dynamics {

using detail::fmt;

ControlOutput controller_output(const PlantParams& plant, const ControllerParams& c,
                                const Reference::Command& command, const State& x, State& dxdt) {
  return controller_output(plant, c, command, x, AngleTrig(x.head<8>()), dxdt);
}

ControlOutput controller_output(const PlantParams& plant, const ControllerParams& c,
                                const Reference::Command& command, const State& x,
                                const AngleTrig& trig, State& dxdt) {
  if (!c.enabled) {
    dxdt.segment<12>(kStateVelocityIntegral).setZero();
    return ControlOutput{0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  }
  const double n = c.derivative_filter;
  const double sphi = trig.sphi, cphi = trig.cphi, sth = trig.sth, cth = trig.cth;
  const double spsi = trig.spsi, cpsi = trig.cpsi;

  // 1–2. Position P and velocity PID, derivative on the filtered measurement.
  const Eigen::Vector3d kp(c.xy.kp, c.xy.kp, c.z.kp), kpv(c.xy.kpv, c.xy.kpv, c.z.kpv),
      kiv(c.xy.kiv, c.xy.kiv, c.z.kiv), kdv(c.xy.kdv, c.xy.kdv, c.z.kdv);
  const Eigen::Vector3d p = x.segment<3>(kStateQ + kX);
  const Eigen::Vector3d v = x.segment<3>(kStateQd + kX);
  const Eigen::Vector3d v_sp = kp.cwiseProduct(command.position - p) + command.velocity;
  const Eigen::Vector3d e_v = v_sp - v;
  const Eigen::Vector3d d_v = n * (v - x.segment<3>(kStateVelocityFilter));
  const Eigen::Vector3d a_sp = kpv.cwiseProduct(e_v) +
                               kiv.cwiseProduct(x.segment<3>(kStateVelocityIntegral)) -
                               kdv.cwiseProduct(d_v);
  dxdt.segment<3>(kStateVelocityIntegral) = e_v;
  dxdt.segment<3>(kStateVelocityFilter) = d_v;

  // 3. Thrust with the nominal payload mass, or the inertial force it stands for.
  const double g = plant.gravity;
  const double m_c = plant.uav_mass + c.nominal_payload_mass;
  const bool thrust_actuation = plant.actuation == Actuation::kThrust;
  const double thrust = thrust_actuation ? m_c * (g + a_sp[2]) / (cphi * cth) : 0.0;

  // 4–5. Attitude set-point (small-angle inversion with yaw, or level) and attitude P.
  const Eigen::Vector3d eta_sp = c.attitude_setpoint == AttitudeSetpoint::kTracking
                                     ? Eigen::Vector3d((a_sp[0] * spsi - a_sp[1] * cpsi) / g,
                                                       (a_sp[0] * cpsi + a_sp[1] * spsi) / g, 0.0)
                                     : Eigen::Vector3d::Zero();
  const Eigen::Vector3d katt(c.roll_pitch.kp, c.roll_pitch.kp, c.yaw.kp);
  const Eigen::Vector3d w_sp = katt.cwiseProduct(eta_sp - x.segment<3>(kStateQ + kPhi));

  // 6. Rate PID on body rates ω = W η̇.
  const double phid = x[kStateQd + kPhi], thd = x[kStateQd + kTheta], psid = x[kStateQd + kPsi];
  const Eigen::Vector3d w(phid - sth * psid, cphi * thd + cth * sphi * psid,
                          -sphi * thd + cth * cphi * psid);
  const Eigen::Vector3d kpw(c.roll_pitch.kpv, c.roll_pitch.kpv, c.yaw.kpv),
      kiw(c.roll_pitch.kiv, c.roll_pitch.kiv, c.yaw.kiv),
      kdw(c.roll_pitch.kdv, c.roll_pitch.kdv, c.yaw.kdv);
  const Eigen::Vector3d e_w = w_sp - w;
  const Eigen::Vector3d d_w = n * (w - x.segment<3>(kStateRateFilter));
  const Eigen::Vector3d torque = kpw.cwiseProduct(e_w) +
                                 kiw.cwiseProduct(x.segment<3>(kStateRateIntegral)) -
                                 kdw.cwiseProduct(d_w);
  dxdt.segment<3>(kStateRateIntegral) = e_w;
  dxdt.segment<3>(kStateRateFilter) = d_w;
  if (thrust_actuation) return ControlOutput{thrust, torque};
  return ControlOutput{0.0, torque,
                       Eigen::Vector3d(m_c * a_sp[0], m_c * a_sp[1], m_c * (g + a_sp[2]))};
}

void closed_loop_rhs(const PlantParams& plant, const ControllerParams& ctrl,
                     const Reference::Command& command, const State& x, State& dxdt) {
  const Coordinates q = x.segment<8>(kStateQ), qd = x.segment<8>(kStateQd);
  const AngleTrig trig(q);
  const ControlOutput u = controller_output(plant, ctrl, command, x, trig, dxdt);
  dxdt.segment<8>(kStateQ) = qd;
  dxdt.segment<8>(kStateQd) = plant.actuation == Actuation::kThrust
                                  ? accelerations(plant, trig, q, qd, u.thrust, u.torque)
                                  : accelerations(plant, trig, q, qd, u.force, u.torque);
}

void FlightOptions::validate() const {
  if (!(std::isfinite(duration) && duration > 0.0)) {
    throw std::invalid_argument("flight.duration = " + fmt(duration) +
                                ": expected a finite value > 0");
  }
  if (!(std::isfinite(trace_interval) && trace_interval >= 0.0)) {
    throw std::invalid_argument("flight.trace_interval = " + fmt(trace_interval) +
                                ": expected a finite value >= 0");
  }
  integrator.validate();
}

FlightResult simulate_flight(const PlantParams& plant, const ControllerParams& ctrl,
                             const Reference& reference, const FlightOptions& options) {
  plant.validate();
  ctrl.validate();
  options.validate();
  if (ctrl.enabled && !(plant.gravity > 0.0)) {
    throw std::invalid_argument("plant.gravity = " + fmt(plant.gravity) +
                                ": expected > 0 with the controller enabled");
  }
  const double T = options.duration;

  std::vector<double> breaks = reference.discontinuities(T);
  breaks.push_back(0.0);
  breaks.push_back(T);
  std::sort(breaks.begin(), breaks.end());
  // Jumps closer than kMergeGap are one jump: impulse times from convolved shapers can
  // differ by an ulp, and a piece that short could only end in a step-size underflow.
  constexpr double kMergeGap = 1e-12;  // [s]
  std::vector<double> merged{breaks.front()};
  for (double b : breaks) {
    if (b > merged.back() + kMergeGap) merged.push_back(b);
  }
  merged.back() = T;
  breaks.swap(merged);
  const double t_residual = std::min(std::max(reference.last_discontinuity(), 0.0), T);

  switch (options.integrator.method) {
    case IntegrationMethod::kVern98:
      return detail::fly_vern98(plant, ctrl, reference, options, breaks, t_residual);
    case IntegrationMethod::kDop853:
      break;
  }
  return detail::fly<Dop853<kStateSize>>(plant, ctrl, reference, options, breaks, t_residual);
}

}  // namespace gsashape::dynamics
