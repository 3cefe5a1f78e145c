#pragma once
// The cascaded P–PID controller of shared/spec/model.md §2 in continuous time.
// Its integrators and derivative filters are ODE states (see flight.hpp).
#include <string>
#include <string_view>

namespace gsashape::dynamics {

/// Gains of one axis: outer P, inner PID (derivative on the filtered measurement).
struct AxisGains {
  double kp;   ///< outer P: [1/s] (position → velocity, angle → rate)
  double kpv;  ///< inner P: [1/s] (velocity → acceleration) or [N m s/rad] (rate → torque)
  double kiv;  ///< inner I: [1/s^2] or [N m/rad]
  double kdv;  ///< inner D on the measurement: [-] or [N m s^2/rad]
};

/// Roll and pitch set-points of the attitude loop (spec §2 item 4, or held level).
enum class AttitudeSetpoint {
  kTracking,  ///< small-angle inversion of the commanded horizontal acceleration (default)
  kLevel,     ///< φ_sp = θ_sp = 0: the attitude loops only hold the UAV level
};

/// "tracking" / "level". @throws std::invalid_argument naming "controller.attitude_setpoint",
/// the value and the choices.
AttitudeSetpoint attitude_setpoint_from_string(std::string_view name);
std::string to_string(AttitudeSetpoint s);

/// Controller parameters; defaults are the paper's Table I (spec §2).
struct ControllerParams {
  AxisGains xy{1.0, 0.9, 0.2, 0.005};
  AxisGains z{1.0, 0.4, 0.07, 0.0};
  AxisGains roll_pitch{6.0, 0.3, 0.1, 0.005};
  AxisGains yaw{3.0, 0.24, 0.1, 0.0};
  double derivative_filter = 100.0;   ///< N [1/s] of D(v) = N (v - v_f), v̇_f = N (v - v_f)
  double nominal_payload_mass = 0.6;  ///< m_nom [kg]; thrust uses m_c = M + m_nom
  bool enabled = true;                ///< false: passive plant, zero thrust and torque
  AttitudeSetpoint attitude_setpoint = AttitudeSetpoint::kTracking;  ///< roll/pitch set-points

  /// @throws std::invalid_argument naming the field, e.g.
  ///         "controller.z.kpv = nan: expected a finite value >= 0"; gains must be finite and
  ///         >= 0, derivative_filter finite and > 0, nominal_payload_mass finite and >= 0.
  void validate() const;
};

}  // namespace gsashape::dynamics
