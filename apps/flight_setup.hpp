#pragma once
// The flight a subcommand runs, assembled from the config ([plant],
// [controller], [integrator], [flight] sections) and then from flags.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/cli.hpp"
#include "dynamics/flight.hpp"

namespace gsashape::app {

/// The mission flown ([reference] section): the paper's step by default.
struct ReferenceConfig {
  std::string kind = "step";  ///< "step" or "velocity_pulse"
  Eigen::Vector3d start{0.0, 0.0, 0.0};    ///< p0 [m]
  Eigen::Vector3d target{2.0, 4.0, 10.0};  ///< pf [m] (step)
  Eigen::Vector3d velocity{5.0, 0.0, 0.0}; ///< [m/s] (velocity_pulse)
  double pulse_duration = 5.0;             ///< [s] (velocity_pulse)
};

/// Everything one flight needs. The reference is the configured mission,
/// shaped by `shaper` (empty: unshaped).
struct FlightSetup {
  ReferenceConfig mission;
  dynamics::PlantParams plant;
  dynamics::ControllerParams controller;
  dynamics::FlightOptions options;
  dynamics::ImpulseSequence shaper;
  /// The configured reference shaped by `shaper`.
  dynamics::Reference reference() const;
};

/// Flags shared by commands that fly: --duration, --rtol, --atol, --shaper-file.
struct FlightFlags {
  std::optional<double> duration, rtol, atol;
  std::string shaper_file;
};
void add_flight_flags(CLI::App& sub, FlightFlags& flags);

/// The setup from the config alone (defaults: spec §1-§4).
FlightSetup flight_setup(const Context& ctx);
/// The setup from the config, then the flags; validates the controller, the
/// options and the shaper (the caller validates the plant after its own flags).
/// @throws UsageError for a bad value or shaper file.
FlightSetup flight_setup(const Context& ctx, const FlightFlags& flags);

}  // namespace gsashape::app
