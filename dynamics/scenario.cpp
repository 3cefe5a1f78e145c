#include "dynamics/scenario.hpp"

#include <stdexcept>

namespace gsashape::dynamics {

Mission::Kind mission_kind_from_string(std::string_view name) {
  if (name == "step") return Mission::Kind::kStep;
  if (name == "velocity_pulse") return Mission::Kind::kVelocityPulse;
  throw std::invalid_argument("reference.kind = \"" + std::string(name) +
                              "\": expected \"step\" or \"velocity_pulse\"");
}

std::string to_string(Mission::Kind kind) {
  return kind == Mission::Kind::kStep ? "step" : "velocity_pulse";
}

namespace {
struct NamedReading {
  const char* name;
  ModelReading reading;
};
constexpr NamedReading kReadings[] = {
    {"spec", {SwingAngles::kRxRy, Actuation::kThrust, AttitudeSetpoint::kTracking}},
    {"literal", {SwingAngles::kRyRx, Actuation::kInertialForce, AttitudeSetpoint::kTracking}},
    {"level", {SwingAngles::kRyRx, Actuation::kInertialForce, AttitudeSetpoint::kLevel}},
};
}  // namespace

ModelReading model_reading(std::string_view name) {
  for (const auto& r : kReadings) {
    if (name == r.name) return r.reading;
  }
  throw std::invalid_argument("reading = \"" + std::string(name) +
                              "\": expected \"spec\", \"literal\" or \"level\"");
}

std::vector<std::string> model_reading_names() {
  std::vector<std::string> names;
  for (const auto& r : kReadings) names.emplace_back(r.name);
  return names;
}

void apply_reading(const ModelReading& reading, PlantParams& plant, ControllerParams& controller) {
  plant.swing_angles = reading.swing_angles;
  plant.actuation = reading.actuation;
  controller.attitude_setpoint = reading.attitude_setpoint;
}

Reference FlightScenario::reference() const {
  if (mission.kind == Mission::Kind::kVelocityPulse) {
    return Reference::velocity_pulse(mission.velocity, mission.pulse_duration, mission.start, 0.0,
                                     shaper);
  }
  return Reference::step(mission.start, mission.target, 0.0, shaper);
}

FlightScenario FlightScenario::with_shaper(ImpulseSequence s) const {
  FlightScenario out = *this;
  out.shaper = std::move(s);
  return out;
}

void FlightScenario::validate() const {
  plant.validate();
  controller.validate();
  options.validate();
  shaper.validate();
}

namespace {
struct Key {
  const char* name;
  double PlantParams::*field;
};
// The classic pair first: their short names are the ones every report uses.
constexpr Key kKeys[] = {
    {"mass", &PlantParams::payload_mass},
    {"length", &PlantParams::cable_length},
    {"plant.uav_mass", &PlantParams::uav_mass},
    {"plant.ixx", &PlantParams::ixx},
    {"plant.iyy", &PlantParams::iyy},
    {"plant.izz", &PlantParams::izz},
    {"plant.arm", &PlantParams::arm},
    {"plant.gravity", &PlantParams::gravity},
    {"plant.payload_mass", &PlantParams::payload_mass},
    {"plant.cable_length", &PlantParams::cable_length},
};
}  // namespace

double& scenario_parameter(FlightScenario& scenario, std::string_view name) {
  for (const auto& k : kKeys) {
    if (name == k.name) return scenario.plant.*k.field;
  }
  throw std::invalid_argument("input = \"" + std::string(name) +
                              "\": expected mass, length or a plant.* key");
}

std::vector<std::string> scenario_parameter_names() {
  std::vector<std::string> names;
  for (const auto& k : kKeys) names.emplace_back(k.name);
  return names;
}

FlightResult fly_at(FlightScenario scenario, const Reference& reference,
                    const std::vector<std::string>& names,
                    const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (static_cast<Eigen::Index>(names.size()) != values.size()) {
    throw std::invalid_argument("input values = " + std::to_string(values.size()) +
                                ": expected one per input (" + std::to_string(names.size()) + ")");
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    scenario_parameter(scenario, names[i]) = values(static_cast<Eigen::Index>(i));
  }
  return simulate_flight(scenario.plant, scenario.controller, reference, scenario.options);
}

}  // namespace gsashape::dynamics
