// Fuzz target: the strict TOML config (apps/config.cpp and every section
// reader linked here: plant, controller, integrator, flight, reference,
// uncertainty, mc, pce).
#include <stdexcept>

#include "apps/config.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    gsashape::app::AppConfig::parse(gsashape::fuzz::text_of(data, size), "fuzz.toml");
  } catch (const std::invalid_argument&) {
    // Bad input, reported as exit 2: the expected outcome.
  }
  return 0;
}
