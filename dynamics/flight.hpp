#pragma once
// Closed-loop flights of the UAV–payload system (shared/spec/model.md §1–§4):
// the ODE right-hand side, and simulate_flight() with its observables.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "dynamics/controller.hpp"
#include "dynamics/integrator.hpp"
#include "dynamics/plant.hpp"
#include "dynamics/reference.hpp"

namespace gsashape::dynamics {

/// The closed-loop ODE state: q (8), q̇ (8), then the controller's states, all zero
/// at t = 0 (spec §2): ∫e_v (3, [m]), velocity filter v_f (3, [m/s]),
/// ∫e_ω (3, [rad]), rate filter ω_f (3, [rad/s]).
inline constexpr int kStateSize = 28;
using State = Eigen::Matrix<double, kStateSize, 1>;
inline constexpr int kStateQ = 0, kStateQd = 8, kStateVelocityIntegral = 16,
                     kStateVelocityFilter = 19, kStateRateIntegral = 22, kStateRateFilter = 25;

/// Thrust [N] and body torque [N m] of the controller (spec §2, items 1–6), and the
/// derivatives of its 12 states written into dxdt.segment<12>(16). With
/// Actuation::kInertialForce the translation is commanded by `force` instead, the inertial
/// force m_c (a_sp,x, a_sp,y, g + a_sp,z) [N], and `thrust` is 0.
struct ControlOutput {
  double thrust;
  Eigen::Vector3d torque;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};
ControlOutput controller_output(const PlantParams& plant, const ControllerParams& ctrl,
                                const Reference::Command& command, const State& x, State& dxdt);
/// Same, with the angles' trigonometry precomputed (the hot path).
ControlOutput controller_output(const PlantParams& plant, const ControllerParams& ctrl,
                                const Reference::Command& command, const State& x,
                                const AngleTrig& trig, State& dxdt);

/// dx/dt of the closed loop for the command value at this time. A const function of
/// its arguments: parallel flights may share the parameters.
void closed_loop_rhs(const PlantParams& plant, const ControllerParams& ctrl,
                     const Reference::Command& command, const State& x, State& dxdt);

/// The system functor f(t, x, dxdt) on one piece between command discontinuities;
/// usable with Dop853<kStateSize> and with Boost.Odeint. Immutable.
struct ClosedLoop {
  const PlantParams& plant;
  const ControllerParams& ctrl;
  Reference::AffineCommand command;
  void operator()(const State& x, State& dxdt, double t) const {
    closed_loop_rhs(plant, ctrl, command.at(t), x, dxdt);
  }
  void operator()(double t, const State& x, State& dxdt) const { (*this)(x, dxdt, t); }
};

/// Uniform samples of a flight (from the dense output).
struct Trace {
  std::vector<double> t;                    ///< [s]
  std::vector<double> x, y, z;              ///< UAV position [m]
  std::vector<double> phi, theta, psi;      ///< Euler angles [rad]
  std::vector<double> alpha_deg, beta_deg;  ///< swing angles [deg]
  std::size_t size() const { return t.size(); }
};

/// A point of a swing angle's record: time [s] and value [deg].
struct Extremum {
  double t = 0.0;
  double value_deg = 0.0;
  int kind = 0;  ///< +1 a local maximum, -1 a local minimum, 0 an end or step point
};

struct FlightOptions {
  double duration = 15.0;  ///< T_f [s]
  IntegratorOptions integrator;
  double trace_interval = 0.0;  ///< [s]; > 0 records a Trace at t = 0, Δ, 2Δ, ... <= T_f
  /// Optional: called after every accepted step with its interval [t0, t1] and the state
  /// at t1. Must be thread-safe if flights run in parallel with the same options.
  std::function<void(double t0, double t1, const State& x1)> on_step;
  /// Records every local extremum of α and β in FlightResult (for the design's
  /// stationarity test, which needs the peaks that compete for the range's max and min).
  bool record_extremes = false;

  /// @throws std::invalid_argument naming the field ("flight.duration = -1: expected a finite
  ///         value > 0", "flight.trace_interval ...", or the integrator's fields).
  void validate() const;
};

struct FlightResult {
  IntegrationStatus status = IntegrationStatus::kSuccess;
  std::string message;     ///< empty on success; otherwise the status and the time reached
  double t_reached = 0.0;  ///< [s]; == duration on success
  /// R = max − min over [0, t_reached] [deg]; extremes located on the dense output.
  double range_alpha_deg = 0.0, range_beta_deg = 0.0;
  double alpha_min_deg = 0.0, alpha_max_deg = 0.0, beta_min_deg = 0.0, beta_max_deg = 0.0;
  std::array<double, 3> final_position{};  ///< r_Q(t_reached) [m]
  double final_position_error = 0.0;       ///< |r_Q(T) − p_cmd(T)| [m] (commanded position)
  double max_tilt_deg = 0.0;  ///< max over t of the angle between body z and inertial z [deg]
  /// Range of α, β over [t_r, T], t_r = the command's last discontinuity (for a step: the
  /// shaper's last impulse), clamped to T [deg].
  double residual_alpha_deg = 0.0, residual_beta_deg = 0.0;
  long steps = 0, rejected_steps = 0, rhs_evaluations = 0;
  Trace trace;  ///< empty unless FlightOptions::trace_interval > 0
  /// With FlightOptions::record_extremes: every interior extremum of α (β) located on the
  /// dense output, the values at t = 0 and t_reached, and the points where the range's
  /// min and max were attained, in time order. Their max − min is range_alpha_deg.
  std::vector<Extremum> alpha_extremes, beta_extremes;
};

/// Flies the reference from the all-zero state for options.duration seconds,
/// integrating piecewise between the command's discontinuities (no step straddles one).
/// Thread-safe: shares nothing mutable. Numerical failure is reported in the result's
/// status, never thrown.
/// @throws std::invalid_argument if any parameter set or option is invalid (names the field);
///         also if the controller is enabled with plant.gravity = 0 (its attitude set-point
///         divides by g).
FlightResult simulate_flight(const PlantParams& plant, const ControllerParams& ctrl,
                             const Reference& reference, const FlightOptions& options);

}  // namespace gsashape::dynamics
