#pragma once
// A flight scenario: everything one flight needs (mission, plant, controller,
// integrator and horizon, shaper) as one value, and the uncertain-parameter
// keys by which a study or a design sets a plant parameter per flight.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "dynamics/flight.hpp"
#include "dynamics/flight_sensitivity.hpp"
#include "dynamics/reference.hpp"
#include "dynamics/shaper.hpp"

namespace gsashape::dynamics {

/// The mission flown before shaping: the paper's step by default (spec §3).
struct Mission {
  enum class Kind { kStep, kVelocityPulse };
  Kind kind = Kind::kStep;
  Eigen::Vector3d start{0.0, 0.0, 0.0};     ///< p0 [m]
  Eigen::Vector3d target{2.0, 4.0, 10.0};   ///< pf [m] (step)
  Eigen::Vector3d velocity{5.0, 0.0, 0.0};  ///< [m/s] (velocity pulse)
  double pulse_duration = 5.0;              ///< [s] (velocity pulse)
  /// Scales the step (target - start) or the pulse's velocity [-]: one number for "the step
  /// distance" as an uncertain input (reference.scale).
  double scale = 1.0;
};

/// "step" or "velocity_pulse". @throws std::invalid_argument naming "reference.kind".
Mission::Kind mission_kind_from_string(std::string_view name);
std::string to_string(Mission::Kind kind);

/// Everything one flight needs. The reference is the mission shaped by `shaper`.
struct FlightScenario {
  Mission mission;
  PlantParams plant;
  ControllerParams controller;
  FlightOptions options;
  /// None: unshaped, flown as the identity Shaper() (a program reports it as unshaped, not
  /// as a one-impulse shaper).
  std::optional<Shaper> shaper;

  /// The mission shaped by `shaper` (the identity when there is none).
  /// @throws std::invalid_argument for an invalid mission (e.g. "reference.scale =
  /// 0: expected a finite factor > 0").
  Reference reference() const;
  /// The same scenario with another shaper.
  FlightScenario with_shaper(Shaper s) const;
  /// @throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// A reading of the paper's model: the three variant settings that its text leaves open
/// (docs/results.md, "Model readings").
struct ModelReading {
  SwingAngles swing_angles = SwingAngles::kRxRy;
  Actuation actuation = Actuation::kThrust;
  AttitudeSetpoint attitude_setpoint = AttitudeSetpoint::kTracking;
};

/// The named readings: "spec" (rx_ry, thrust, tracking: shared/spec/model.md, the defaults),
/// "literal" (ry_rx, inertial_force, tracking: the paper's eq. 3a with α the x–z swing and its
/// generalised forces [F_x, F_y, F_z] taken as commanded inertial forces) and "level" (as
/// literal, with level attitude set-points).
/// @throws std::invalid_argument naming "reading", the value and the choices.
ModelReading model_reading(std::string_view name);
/// The names model_reading() accepts, in a fixed order.
std::vector<std::string> model_reading_names();
/// Sets the reading's three settings in `plant` and `controller`, leaving every other field.
void apply_reading(const ModelReading& reading, PlantParams& plant, ControllerParams& controller);

/// The model parameter a study may make uncertain, by name: "mass" (payload
/// mass m [kg]) and "length" (cable length L [m]) as the classic pair, and every
/// numeric setting by the config key `gsashape config` prints: plant.* (e.g.
/// "plant.uav_mass" [kg]), controller.* (e.g. "controller.xy.kpv" [1/s],
/// "controller.nominal_payload_mass" [kg]) and the mission's components
/// "reference.{start,target,velocity}.{x,y,z}" [m or m/s],
/// "reference.pulse_duration" [s] and "reference.scale" [-].
/// @throws std::invalid_argument naming "input" for an unknown name, or for a
/// setting that is a choice rather than a number (plant.actuation, ...).
double& scenario_parameter(FlightScenario& scenario, std::string_view name);

/// True when setting `name` changes the mission, so that the reference must be
/// rebuilt per flight (reference.* keys). @throws as scenario_parameter().
bool parameter_moves_reference(std::string_view name);

/// The one name of the parameter `name` reaches: "mass" for plant.payload_mass,
/// "length" for plant.cable_length, `name` itself otherwise; two inputs with the
/// same canonical name are the same parameter. @throws as scenario_parameter().
std::string canonical_parameter(std::string_view name);

/// Every name scenario_parameter() accepts, in a fixed order.
std::vector<std::string> scenario_parameter_names();

/// Flies the scenario with the named parameters set to `values` (one per name),
/// on `reference`, or on the mission's reference rebuilt from the new values when
/// a name moves it (parameter_moves_reference()).
/// @throws std::invalid_argument naming "input" for an unknown name or a size mismatch.
FlightResult fly_at(FlightScenario scenario, const Reference& reference,
                    const std::vector<std::string>& names,
                    const Eigen::Ref<const Eigen::VectorXd>& values);

/// fly_at with the forward sensitivities of the flight's swing extremes with respect
/// to the shaper, along `directions` (simulate_flight_sensitivity; the reference must
/// be a shaped step).
/// @throws as fly_at and simulate_flight_sensitivity.
FlightSensitivity fly_sensitivity_at(FlightScenario scenario, const Reference& reference,
                                     const std::vector<std::string>& names,
                                     const Eigen::Ref<const Eigen::VectorXd>& values,
                                     const Eigen::MatrixXd& directions = {});

}  // namespace gsashape::dynamics
