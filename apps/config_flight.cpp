#include "apps/config_flight.hpp"

#include <initializer_list>
#include <string>
#include <utility>

#include "apps/format.hpp"
#include "apps/io.hpp"

namespace gsashape::app {
namespace {

// A string key naming one of a model variant's settings. The library's parser owns the
// choices ("plant.actuation = \"x\": expected \"thrust\" or \"inertial_force\""); the message
// is reworded as every other config error, "config: key 'plant.actuation' = ...".
template <class Enum, class Parse>
void read_choice(const ConfigTable& t, std::string_view key, Enum& value, Parse parse) {
  std::string name = dynamics::to_string(value);
  t.get(key, name);
  try {
    value = parse(name);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const auto expected = what.find(": expected");
    throw UsageError("config: key '" + t.full_key(key) + "' = \"" + name + "\"" +
                     (expected == std::string::npos ? ": " + what : what.substr(expected)));
  }
}

// A library message about a field a flag set, under the flag's name (the user
// typed --duration, not flight.duration), with the field in parentheses: the
// config key of the same setting. An empty flag keeps the message as it is.
std::string flag_named(const std::string& what,
                       std::initializer_list<std::pair<const char*, const char*>> fields) {
  for (const auto& [field, flag] : fields) {
    const std::string f = field;
    if (*flag != '\0' && what.rfind(f + " ", 0) == 0) {
      return std::string(flag) + " (" + f + ")" + what.substr(f.size());
    }
  }
  return what;
}

void read_plant(const ConfigTable& t, dynamics::PlantParams& p) {
  t.get("uav_mass", p.uav_mass);
  t.get("ixx", p.ixx);
  t.get("iyy", p.iyy);
  t.get("izz", p.izz);
  t.get("arm", p.arm);
  t.get("gravity", p.gravity);
  t.get("payload_mass", p.payload_mass);
  t.get("cable_length", p.cable_length);
  read_choice(t, "swing_angles", p.swing_angles, dynamics::swing_angles_from_string);
  read_choice(t, "actuation", p.actuation, dynamics::actuation_from_string);
}

void read_gains(const ConfigTable& t, dynamics::AxisGains& g) {
  t.get("kp", g.kp);
  t.get("kpv", g.kpv);
  t.get("kiv", g.kiv);
  t.get("kdv", g.kdv);
}

void read_controller(const ConfigTable& t, dynamics::ControllerParams& c) {
  read_gains(t.table("xy"), c.xy);
  read_gains(t.table("z"), c.z);
  read_gains(t.table("roll_pitch"), c.roll_pitch);
  read_gains(t.table("yaw"), c.yaw);
  t.get("derivative_filter", c.derivative_filter);
  t.get("nominal_payload_mass", c.nominal_payload_mass);
  t.get("enabled", c.enabled);
  read_choice(t, "attitude_setpoint", c.attitude_setpoint, dynamics::attitude_setpoint_from_string);
}

void read_integrator(const ConfigTable& t, dynamics::IntegratorOptions& o) {
  t.get("rtol", o.rtol);
  t.get("atol", o.atol);
  t.get("initial_step", o.initial_step);
  t.get("max_step", o.max_step);
  t.get("min_step", o.min_step);
  t.get("max_steps", o.max_steps);
  t.get("pi_beta", o.pi_beta);
  t.get("safety", o.safety);
  t.get("min_factor", o.min_factor);
  t.get("max_factor", o.max_factor);
}

// The [flight] section holds the horizon; the integrator has its own section.
struct FlightSection {
  double duration = dynamics::FlightOptions{}.duration;
};
void read_flight(const ConfigTable& t, FlightSection& f) { t.get("duration", f.duration); }

Eigen::Vector3d read_vector(const ConfigTable& t, std::string_view key, Eigen::Vector3d v) {
  std::vector<double> values{v.x(), v.y(), v.z()};
  t.get(key, values);
  if (values.size() != 3) {
    throw UsageError("config: key '" + t.full_key(key) + "' has " +
                     std::to_string(values.size()) + " elements: expected 3 (x, y, z)");
  }
  return {values[0], values[1], values[2]};
}

void read_reference(const ConfigTable& t, dynamics::Mission& r) {
  std::string kind = dynamics::to_string(r.kind);
  t.get("kind", kind);
  if (kind != "step" && kind != "velocity_pulse") {
    throw UsageError("config: key '" + t.full_key("kind") + "' = \"" + kind +
                     "\": expected \"step\" or \"velocity_pulse\"");
  }
  r.kind = dynamics::mission_kind_from_string(kind);
  r.start = read_vector(t, "start", r.start);
  r.target = read_vector(t, "target", r.target);
  r.velocity = read_vector(t, "velocity", r.velocity);
  t.get("pulse_duration", r.pulse_duration);
  t.get("scale", r.scale);
  if (!(r.scale > 0.0)) {
    throw UsageError("config: key '" + t.full_key("scale") + "' = " + fmt(r.scale) +
                     ": expected a factor > 0 of the step (target - start) or pulse velocity");
  }
}

const ConfigSection<dynamics::PlantParams> kPlant{"plant", &read_plant};
const ConfigSection<dynamics::ControllerParams> kController{"controller", &read_controller};
const ConfigSection<dynamics::IntegratorOptions> kIntegrator{"integrator", &read_integrator};
const ConfigSection<FlightSection> kFlight{"flight", &read_flight};
const ConfigSection<dynamics::Mission> kReference{"reference", &read_reference};

}  // namespace

void add_flight_flags(CLI::App& sub, FlightFlags& flags) {
  auto* horizon =
      sub.add_option("--horizon", flags.duration, "Flight horizon T_f [s] (default 15; [flight] duration)");
  add_deprecated_alias(sub, "--duration", horizon, flags.duration, flags.duration_alias);
  sub.add_option("--rtol", flags.rtol, "Integrator relative tolerance (default 2e-9: R within 1e-6 deg, 18x margin)");
  sub.add_option("--atol", flags.atol, "Integrator absolute tolerance (default 2e-9)");
  sub.add_option("--shaper-file", flags.shaper_file,
                 "Shaper JSON {\"times\": [...], \"amplitudes\": [...]} (default: unshaped)");
}

void validate_plant(const dynamics::PlantParams& plant, bool mass_flag, bool length_flag) {
  try {
    plant.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(flag_named(e.what(), {{"plant.payload_mass", mass_flag ? "--mass" : ""},
                                           {"plant.cable_length", length_flag ? "--length" : ""}}));
  }
}

void check_shaper_in_flight(const std::string& field, const dynamics::Shaper& shaper,
                            double duration) {
  // An impulse at or after the end is never applied: its residual would read 0.
  if (!(shaper.duration() < duration)) {
    throw UsageError(field + ": shaper.times[" + std::to_string(shaper.size() - 1) +
                     "] = " + fmt(shaper.duration()) + " s: expected < the flight's " +
                     fmt(duration) + " s (an impulse after the end is never applied)");
  }
}

dynamics::FlightScenario flight_scenario(const Context& ctx) {
  dynamics::FlightScenario s;
  s.plant = ctx.config.get<dynamics::PlantParams>();
  s.controller = ctx.config.get<dynamics::ControllerParams>();
  s.options.integrator = ctx.config.get<dynamics::IntegratorOptions>();
  s.options.duration = ctx.config.get<FlightSection>().duration;
  s.mission = ctx.config.get<dynamics::Mission>();
  return s;
}

dynamics::FlightScenario flight_scenario(const Context& ctx, const FlightFlags& flags) {
  dynamics::FlightScenario s = flight_scenario(ctx);
  warn_deprecated(ctx, flags.duration_alias, "--duration", "--horizon");
  if (flags.duration) s.options.duration = *flags.duration;
  if (flags.rtol) s.options.integrator.rtol = *flags.rtol;
  if (flags.atol) s.options.integrator.atol = *flags.atol;
  if (!flags.shaper_file.empty()) s.shaper = read_shaper_flag("--shaper-file", flags.shaper_file);
  // The plant is validated by the caller, after its own flags (--mass,
  // --length) have been applied: a bad config value that a flag overrides is
  // not an error.
  s.controller.validate();
  try {
    s.options.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(flag_named(e.what(), {{"flight.duration", !flags.duration ? "" : flags.duration_alias ? "--duration" : "--horizon"},
                                           {"integrator.rtol", flags.rtol ? "--rtol" : ""},
                                           {"integrator.atol", flags.atol ? "--atol" : ""}}));
  }
  if (s.shaper) {
    check_shaper_in_flight("--shaper-file " + flags.shaper_file, *s.shaper, s.options.duration);
  }
  return s;
}

}  // namespace gsashape::app
