#include "dynamics/scenario.hpp"

#include <cmath>
#include <stdexcept>

#include "dynamics/format.hpp"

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
  const double k = mission.scale;
  if (!(std::isfinite(k) && k > 0.0)) {
    throw std::invalid_argument("reference.scale = " + detail::fmt(k) +
                                ": expected a finite factor > 0");
  }
  static const Shaper kUnshaped;
  const Shaper& s = shaper ? *shaper : kUnshaped;
  if (mission.kind == Mission::Kind::kVelocityPulse) {
    return Reference::velocity_pulse(k * mission.velocity, mission.pulse_duration, mission.start,
                                     0.0, s);
  }
  return Reference::step(mission.start, mission.start + k * (mission.target - mission.start), 0.0,
                         s);
}

FlightScenario FlightScenario::with_shaper(Shaper s) const {
  FlightScenario out = *this;
  out.shaper = std::move(s);
  return out;
}

void FlightScenario::validate() const {
  plant.validate();
  controller.validate();
  options.validate();
}

namespace {

using Access = double& (*)(FlightScenario&);

// One uncertain-parameter key: its name (the config key gsashape config prints, or the classic
// short name) and where it lives in the scenario.
struct Key {
  const char* name;
  Access field;
  bool moves_reference;  ///< the mission's reference must be rebuilt after setting it
};

#define GSASHAPE_KEY(name, member) \
  {name, [](FlightScenario& s) -> double& { return s.member; }, false}
#define GSASHAPE_MISSION_KEY(name, member) \
  {name, [](FlightScenario& s) -> double& { return s.member; }, true}
#define GSASHAPE_AXIS_KEYS(axis)                                                            \
  GSASHAPE_KEY("controller." #axis ".kp", controller.axis.kp),                              \
      GSASHAPE_KEY("controller." #axis ".kpv", controller.axis.kpv),                        \
      GSASHAPE_KEY("controller." #axis ".kiv", controller.axis.kiv),                        \
      GSASHAPE_KEY("controller." #axis ".kdv", controller.axis.kdv)

// The classic pair first: their short names are the ones every report uses.
const Key kKeys[] = {
    GSASHAPE_KEY("mass", plant.payload_mass),
    GSASHAPE_KEY("length", plant.cable_length),
    GSASHAPE_KEY("plant.uav_mass", plant.uav_mass),
    GSASHAPE_KEY("plant.ixx", plant.ixx),
    GSASHAPE_KEY("plant.iyy", plant.iyy),
    GSASHAPE_KEY("plant.izz", plant.izz),
    GSASHAPE_KEY("plant.arm", plant.arm),
    GSASHAPE_KEY("plant.gravity", plant.gravity),
    GSASHAPE_KEY("plant.payload_mass", plant.payload_mass),
    GSASHAPE_KEY("plant.cable_length", plant.cable_length),
    GSASHAPE_AXIS_KEYS(xy),
    GSASHAPE_AXIS_KEYS(z),
    GSASHAPE_AXIS_KEYS(roll_pitch),
    GSASHAPE_AXIS_KEYS(yaw),
    GSASHAPE_KEY("controller.derivative_filter", controller.derivative_filter),
    GSASHAPE_KEY("controller.nominal_payload_mass", controller.nominal_payload_mass),
    GSASHAPE_MISSION_KEY("reference.start.x", mission.start.x()),
    GSASHAPE_MISSION_KEY("reference.start.y", mission.start.y()),
    GSASHAPE_MISSION_KEY("reference.start.z", mission.start.z()),
    GSASHAPE_MISSION_KEY("reference.target.x", mission.target.x()),
    GSASHAPE_MISSION_KEY("reference.target.y", mission.target.y()),
    GSASHAPE_MISSION_KEY("reference.target.z", mission.target.z()),
    GSASHAPE_MISSION_KEY("reference.velocity.x", mission.velocity.x()),
    GSASHAPE_MISSION_KEY("reference.velocity.y", mission.velocity.y()),
    GSASHAPE_MISSION_KEY("reference.velocity.z", mission.velocity.z()),
    GSASHAPE_MISSION_KEY("reference.pulse_duration", mission.pulse_duration),
    GSASHAPE_MISSION_KEY("reference.scale", mission.scale),
};

#undef GSASHAPE_AXIS_KEYS
#undef GSASHAPE_MISSION_KEY
#undef GSASHAPE_KEY

// Keys gsashape config prints that are settings but not numbers, or numbers that are not model
// parameters: named in the error so that a user learns why they are refused.
constexpr const char* kNotNumeric[] = {"plant.swing_angles", "plant.actuation",
                                       "controller.enabled", "controller.attitude_setpoint",
                                       "reference.kind"};

const Key* find_key(std::string_view name) {
  for (const auto& k : kKeys) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

const Key& key_of(std::string_view name) {
  if (const Key* k = find_key(name)) return *k;
  for (const char* n : kNotNumeric) {
    if (name == n) {
      throw std::invalid_argument("input = \"" + std::string(name) +
                                  "\": expected a numeric model parameter (this setting is a "
                                  "choice, not a number)");
    }
  }
  throw std::invalid_argument("input = \"" + std::string(name) +
                              "\": expected mass, length or a numeric plant.*, controller.* or "
                              "reference.* key (gsashape config lists them)");
}

}  // namespace

double& scenario_parameter(FlightScenario& scenario, std::string_view name) {
  return key_of(name).field(scenario);
}

bool parameter_moves_reference(std::string_view name) { return key_of(name).moves_reference; }

std::string canonical_parameter(std::string_view name) {
  // Two keys are the same parameter when they reach the same field.
  FlightScenario probe;
  const double* field = &key_of(name).field(probe);
  for (const auto& k : kKeys) {
    if (&k.field(probe) == field) return k.name;
  }
  return std::string(name);
}

std::vector<std::string> scenario_parameter_names() {
  std::vector<std::string> names;
  for (const auto& k : kKeys) names.emplace_back(k.name);
  return names;
}

namespace {

// Sets the named parameters; true when one of them moves the mission.
bool set_parameters(FlightScenario& scenario, const std::vector<std::string>& names,
                    const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (static_cast<Eigen::Index>(names.size()) != values.size()) {
    throw std::invalid_argument("input values = " + std::to_string(values.size()) +
                                ": expected one per input (" + std::to_string(names.size()) + ")");
  }
  bool rebuild = false;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Key& k = key_of(names[i]);
    k.field(scenario) = values(static_cast<Eigen::Index>(i));
    rebuild = rebuild || k.moves_reference;
  }
  return rebuild;
}

}  // namespace

FlightResult fly_at(FlightScenario scenario, const Reference& reference,
                    const std::vector<std::string>& names,
                    const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (set_parameters(scenario, names, values)) {
    return simulate_flight(scenario.plant, scenario.controller, scenario.reference(),
                           scenario.options);
  }
  return simulate_flight(scenario.plant, scenario.controller, reference, scenario.options);
}

FlightSensitivity fly_sensitivity_at(FlightScenario scenario, const Reference& reference,
                                     const std::vector<std::string>& names,
                                     const Eigen::Ref<const Eigen::VectorXd>& values,
                                     const Eigen::MatrixXd& directions) {
  if (set_parameters(scenario, names, values)) {
    return simulate_flight_sensitivity(scenario.plant, scenario.controller, scenario.reference(),
                                       scenario.options, directions);
  }
  return simulate_flight_sensitivity(scenario.plant, scenario.controller, reference,
                                     scenario.options, directions);
}

}  // namespace gsashape::dynamics
