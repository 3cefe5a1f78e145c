#include "dynamics/flight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "dynamics/flight_hook.hpp"
#include "dynamics/format.hpp"

namespace gsashape::dynamics {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

using detail::fmt;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  double t_lo = 0.0, t_hi = 0.0;  // where lo and hi were attained [s]
  void add(double v, double t = 0.0) {
    if (v < lo) lo = v, t_lo = t;
    if (v > hi) hi = v, t_hi = t;
  }
  double width() const { return hi >= lo ? hi - lo : 0.0; }
};

// Root of g on [a, b] with g(a) g(b) < 0 by the Illinois variant of regula falsi
// (superlinear, never leaves the bracket).
template <class G>
double bracketed_root(G&& g, double a, double b, double ga, double gb) {
  const double t_tol = 1e-13 * (1.0 + std::abs(b));
  int side = 0;
  for (int it = 0; it < 60 && b - a > t_tol; ++it) {
    const double c = (a * gb - b * ga) / (gb - ga);
    const double gc = g(c);
    if (gc == 0.0) return c;
    if ((gc > 0) == (gb > 0)) {
      b = c;
      gb = gc;
      if (side == -1) ga *= 0.5;
      side = -1;
    } else {
      a = c;
      ga = gc;
      if (side == 1) gb *= 0.5;
      side = 1;
    }
  }
  return 0.5 * (a + b);
}

using Step = Dop853<kStateSize>::Step;

// Whether d(t), with values d0, d1 and slopes s0, s1 at the ends of a step of length h,
// may vanish inside it: an end-point sign change, or one of the cubic Hermite
// interpolant at s = 1/4, 1/2, 3/4 (catches a pair of close roots; cheap, no RHS calls).
bool may_vanish(double d0, double d1, double s0, double s1, double h) {
  if (d0 * d1 <= 0.0) return true;
  for (double s : {0.25, 0.5, 0.75}) {
    const double s2 = s * s, s3 = s2 * s;
    const double p = (2 * s3 - 3 * s2 + 1) * d0 + (s3 - 2 * s2 + s) * h * s0 +
                     (-2 * s3 + 3 * s2) * d1 + (s3 - s2) * h * s1;
    if (p * d0 <= 0.0) return true;
  }
  return false;
}

// Adds the interior extremes of value(t) on the step to `range`: roots of deriv(t)
// on the dense output, bracketed on 8 sub-intervals and refined by Illinois.
template <class Deriv, class Value>
void add_interior_extremes(const Step& s, Deriv&& deriv, Value&& value, double d0, double d1,
                           Range& range, Range* also, std::vector<Extremum>* extremes = nullptr) {
  constexpr int kSub = 8;
  const double t0 = s.t0(), h = s.t1() - s.t0();
  double ta = t0, ga = d0;
  for (int j = 1; j <= kSub; ++j) {
    const double tb = j == kSub ? s.t1() : t0 + h * j / kSub;
    const double gb = j == kSub ? d1 : deriv(tb);
    if (ga * gb < 0.0) {
      const double tr = bracketed_root(deriv, ta, tb, ga, gb);
      const double v = value(tr);
      range.add(v, tr);
      if (also) also->add(v, tr);
      if (extremes) extremes->push_back({tr, v * kRadToDeg, ga > 0.0 ? 1 : -1});
    }
    ta = tb;
    ga = gb;
  }
}

void scan_angle(const Step& s, int qi, Range& range, Range* residual,
                std::vector<Extremum>* extremes) {
  const int vi = kStateQd + qi;
  const double d0 = s.y0()[vi], d1 = s.y1()[vi];
  range.add(s.y1()[qi], s.t1());
  if (residual) residual->add(s.y1()[qi], s.t1()), residual->add(s.y0()[qi], s.t0());
  if (!may_vanish(d0, d1, s.f0()[vi], s.f1()[vi], s.t1() - s.t0())) return;
  add_interior_extremes(
      s, [&](double t) { return s.component(vi, t); }, [&](double t) { return s.component(qi, t); },
      d0, d1, range, residual, extremes);
}

// The candidates of the range in time order: the interior extremes, the start
// and end values, and the points where the range's own lo and hi were attained
// (a step end, when an extreme falls on one).
void complete_extremes(std::vector<Extremum>& e, const Range& range, double t_end, double end_value) {
  e.push_back({0.0, 0.0, 0});
  e.push_back({t_end, end_value * kRadToDeg, 0});
  for (const auto& point : {std::pair{range.t_lo, range.lo}, std::pair{range.t_hi, range.hi}}) {
    // (no structured binding: clang 14 cannot capture one in the lambda)
    const double t = point.first;
    const bool present = std::any_of(e.begin(), e.end(), [t](const Extremum& x) { return x.t == t; });
    if (!present) e.push_back({t, point.second * kRadToDeg, 0});
  }
  std::sort(e.begin(), e.end(), [](const Extremum& a, const Extremum& b) { return a.t < b.t; });
}

// cos(tilt) = e3 · C e3 = cos φ cos θ and its time derivative.
double cos_tilt(double phi, double theta) { return std::cos(phi) * std::cos(theta); }
double cos_tilt_rate(double phi, double theta, double phid, double thd) {
  return -std::sin(phi) * std::cos(theta) * phid - std::cos(phi) * std::sin(theta) * thd;
}

void scan_tilt(const Step& s, Range& cos_range) {
  const auto& y0 = s.y0();
  const auto& y1 = s.y1();
  cos_range.add(cos_tilt(y1[kPhi], y1[kTheta]));
  const double d0 = cos_tilt_rate(y0[kPhi], y0[kTheta], y0[kStateQd + kPhi], y0[kStateQd + kTheta]);
  const double d1 = cos_tilt_rate(y1[kPhi], y1[kTheta], y1[kStateQd + kPhi], y1[kStateQd + kTheta]);
  if (d0 * d1 > 0.0) return;  // the tilt is secondary: end-point sign changes suffice
  add_interior_extremes(
      s,
      [&](double t) {
        return cos_tilt_rate(s.component(kPhi, t), s.component(kTheta, t),
                             s.component(kStateQd + kPhi, t), s.component(kStateQd + kTheta, t));
      },
      [&](double t) { return cos_tilt(s.component(kPhi, t), s.component(kTheta, t)); }, d0, d1,
      cos_range, nullptr);
}

void record(Trace& tr, double t, const State& x) {
  tr.t.push_back(t);
  tr.x.push_back(x[kX]);
  tr.y.push_back(x[kY]);
  tr.z.push_back(x[kZ]);
  tr.phi.push_back(x[kPhi]);
  tr.theta.push_back(x[kTheta]);
  tr.psi.push_back(x[kPsi]);
  tr.alpha_deg.push_back(x[kAlpha] * kRadToDeg);
  tr.beta_deg.push_back(x[kBeta] * kRadToDeg);
}

}  // namespace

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

namespace {

// The closed loop that also reports every evaluation to the hook (the same arithmetic).
struct HookedLoop {
  const ClosedLoop& loop;
  detail::FlightHook& hook;
  void operator()(double t, const State& x, State& dxdt) const {
    loop(t, x, dxdt);
    hook.on_rhs(t, x, dxdt);
  }
};

// simulate_flight's body; with a hook (non-null) it reports the loop's events.
FlightResult fly(const PlantParams& plant, const ControllerParams& ctrl, const Reference& reference,
                 const FlightOptions& options, detail::FlightHook* hook) {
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

  FlightResult res;
  Dop853<kStateSize> integ(options.integrator);
  State x = State::Zero();
  Range alpha, beta, alpha_res, beta_res, cos_tilt_range;
  alpha.add(0.0);
  beta.add(0.0);
  cos_tilt_range.add(1.0);
  if (t_residual <= 0.0) {
    alpha_res.add(0.0);
    beta_res.add(0.0);
  }

  const bool tracing = options.trace_interval > 0.0;
  long n_samples = 0, next_sample = 1;
  if (tracing) {
    n_samples = static_cast<long>(std::floor(T / options.trace_interval * (1.0 + 1e-12))) + 1;
    record(res.trace, 0.0, x);
  }

  auto observer = [&](const Step& s) {
    const bool after = s.t0() >= t_residual;
    scan_angle(s, kAlpha, alpha, after ? &alpha_res : nullptr,
               options.record_extremes ? &res.alpha_extremes : nullptr);
    scan_angle(s, kBeta, beta, after ? &beta_res : nullptr,
               options.record_extremes ? &res.beta_extremes : nullptr);
    scan_tilt(s, cos_tilt_range);
    if (hook) {
      hook->on_step(s, res, {alpha.lo, alpha.hi, alpha.t_lo, alpha.t_hi},
                    {beta.lo, beta.hi, beta.t_lo, beta.t_hi});
    }
    while (tracing && next_sample < n_samples) {
      const double ts = std::min(T, next_sample * options.trace_interval);
      if (ts > s.t1()) break;
      if (ts == s.t1()) {
        record(res.trace, ts, s.y1());
      } else {
        record(res.trace, ts, s.state(ts));
      }
      ++next_sample;
    }
    if (options.on_step) options.on_step(s.t0(), s.t1(), s.y1());
  };

  res.t_reached = 0.0;
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    const double a = breaks[k], b = breaks[k + 1];
    const ClosedLoop sys{plant, ctrl, reference.affine_on(a, b)};
    IntegrationStatus st;
    if (hook) {
      hook->on_piece(a, b, sys.command, x);
      const HookedLoop hooked{sys, *hook};
      st = integ.integrate(hooked, a, b, x, observer);
    } else {
      st = integ.integrate(sys, a, b, x, observer);
    }
    res.t_reached = integ.t_reached();
    if (st != IntegrationStatus::kSuccess) {
      res.status = st;
      res.message = to_string(st) + " at t = " + fmt(res.t_reached) + " s";
      break;
    }
  }

  if (options.record_extremes) {
    complete_extremes(res.alpha_extremes, alpha, res.t_reached, x[kAlpha]);
    complete_extremes(res.beta_extremes, beta, res.t_reached, x[kBeta]);
  }
  res.alpha_min_deg = alpha.lo * kRadToDeg;
  res.alpha_max_deg = alpha.hi * kRadToDeg;
  res.beta_min_deg = beta.lo * kRadToDeg;
  res.beta_max_deg = beta.hi * kRadToDeg;
  res.range_alpha_deg = alpha.width() * kRadToDeg;
  res.range_beta_deg = beta.width() * kRadToDeg;
  res.residual_alpha_deg = alpha_res.width() * kRadToDeg;
  res.residual_beta_deg = beta_res.width() * kRadToDeg;
  res.max_tilt_deg = std::acos(std::clamp(cos_tilt_range.lo, -1.0, 1.0)) * kRadToDeg;
  for (int i = 0; i < 3; ++i) res.final_position[i] = x[i];
  res.final_position_error = (x.head<3>() - reference.evaluate(res.t_reached).position).norm();
  res.steps = integ.stats().steps;
  res.rejected_steps = integ.stats().rejected_steps;
  res.rhs_evaluations = integ.stats().rhs_evaluations;
  return res;
}

}  // namespace

FlightResult simulate_flight(const PlantParams& plant, const ControllerParams& ctrl,
                             const Reference& reference, const FlightOptions& options) {
  return fly(plant, ctrl, reference, options, nullptr);
}

namespace detail {
FlightResult simulate_flight_hooked(const PlantParams& plant, const ControllerParams& ctrl,
                                    const Reference& reference, const FlightOptions& options,
                                    FlightHook& hook) {
  return fly(plant, ctrl, reference, options, &hook);
}
}  // namespace detail

}  // namespace gsashape::dynamics
