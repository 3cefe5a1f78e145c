// Fuzz target: distribution specs ("uniform:0.2:1", `--input x=SPEC`,
// [uncertainty] keys). Besides not crashing, an accepted spec must survive
// its round trip: parse(describe(d)) describes the same distribution.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "uq/distribution_text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto d = gsashape::uq::parse_distribution(gsashape::fuzz::text_of(data, size));
    const std::string text = d.describe();
    if (gsashape::uq::parse_distribution(text).describe() != text) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
