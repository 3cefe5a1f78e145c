#pragma once
// The flight a subcommand runs (a dynamics::FlightScenario), read from the
// config ([plant], [controller], [integrator], [flight], [reference]) and then
// from flags.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/cli.hpp"
#include "dynamics/scenario.hpp"

namespace gsashape::app {

/// Flags shared by commands that fly: --horizon (deprecated alias --duration), --rtol,
/// --atol, --shaper-file.
struct FlightFlags {
  std::optional<double> duration, rtol, atol;  ///< duration: the flight horizon T_f [s]
  std::string shaper_file;
  bool duration_alias = false;  ///< the horizon came as --duration
};
void add_flight_flags(CLI::App& sub, FlightFlags& flags);

/// plant.validate(), its message naming --mass or --length when that flag set the field.
/// @throws UsageError.
void validate_plant(const dynamics::PlantParams& plant, bool mass_flag, bool length_flag);

/// Rejects a shaper whose last impulse is at or after the flight's end.
/// @throws UsageError naming `field`.
void check_shaper_in_flight(const std::string& field, const dynamics::Shaper& shaper,
                            double duration);

/// The scenario from the config alone (defaults: spec §1-§4).
dynamics::FlightScenario flight_scenario(const Context& ctx);
/// The scenario from the config, then the flags; validates the controller, the
/// options and the shaper (the caller validates the plant after its own flags).
/// @throws UsageError for a bad value or shaper file.
dynamics::FlightScenario flight_scenario(const Context& ctx, const FlightFlags& flags);

}  // namespace gsashape::app
