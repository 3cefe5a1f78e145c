// Fuzz target: shaper files (`--shaper-file`, `--start`, `--analyze`): the
// JSON parser, the shaper reader and the library's validation behind them.
#include <stdexcept>

#include "apps/io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto j =
        gsashape::app::parse_json_text("--shaper-file", gsashape::fuzz::text_of(data, size));
    const auto f = gsashape::app::shaper_from_json(j, "--shaper-file", "f.json");
    if (f.shaper.times().size() != f.shaper.amplitudes().size() || f.shaper.size() == 0) {
      __builtin_trap();
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
