#include "apps/distribution_spec.hpp"

#include <stdexcept>

#include "apps/cli.hpp"
#include "uq/distribution_text.hpp"

namespace gsashape::app {

uq::Distribution parse_distribution(const std::string& field, const std::string& text) {
  try {
    return uq::parse_distribution(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(field + " = \"" + text + "\": " + e.what());
  }
}

}  // namespace gsashape::app
