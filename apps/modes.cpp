#include "apps/modes.hpp"

#include <stdexcept>

#include "shaping/identify.hpp"

namespace gsashape::app {

std::vector<shaping::Mode> parse_mode_list(const std::string& flag, const std::string& text) {
  std::vector<shaping::Mode> modes;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma == std::string::npos ? comma : comma - begin);
    const std::string field = flag + "[" + std::to_string(modes.size()) + "]";
    const auto colon = item.find(':');
    if (colon == std::string::npos || item.find(':', colon + 1) != std::string::npos) {
      throw UsageError(field + " = \"" + item + "\": expected FREQUENCY_HZ:DAMPING_RATIO");
    }
    shaping::Mode m{parse_double(field + " frequency_hz", item.substr(0, colon)),
                    parse_double(field + " damping_ratio", item.substr(colon + 1))};
    try {
      m.validate();
    } catch (const std::invalid_argument& e) {
      throw UsageError(field + ": " + e.what());
    }
    modes.push_back(m);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return modes;
}

IdentifiedModes identify_nominal_modes(const Context&, const dynamics::FlightScenario& scenario) {
  const shaping::ScenarioModes id = shaping::identify_scenario_modes(scenario);
  if (!id.ok()) throw ComputationError(id.message);
  return {id.modes, "identified from the unshaped flight (alpha, beta)"};
}

}  // namespace gsashape::app
