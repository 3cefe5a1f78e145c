#pragma once
// Swing modes for the classic shapers: parsed from "f:zeta,..." or identified
// from the nominal unshaped flight (spec §5).
#include <string>
#include <vector>

#include "apps/config_flight.hpp"
#include "shaping/classic.hpp"

namespace gsashape::app {

struct IdentifiedModes {
  std::vector<shaping::Mode> modes;
  std::string source;  ///< where they came from, for reports
};

/// Parses "0.56294:0.033,0.49667:0.0711" (damped frequency [Hz] : damping ratio).
/// @throws UsageError naming the entry and the field.
std::vector<shaping::Mode> parse_mode_list(const std::string& field, const std::string& text);

/// Flies `setup` unshaped and identifies the alpha and beta modes.
/// @throws ComputationError if the flight or the identification fails.
IdentifiedModes identify_nominal_modes(const Context& ctx, const dynamics::FlightScenario& scenario);

}  // namespace gsashape::app
