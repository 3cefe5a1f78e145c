// Fuzz target: the CSV run tables of `fit --data` and `eval --data`.
#include <stdexcept>

#include "apps/io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto t = gsashape::app::parse_csv("--data", gsashape::fuzz::text_of(data, size), "f.csv");
    // Every row is as wide as the header, and the header names are unique.
    for (const auto& row : t.rows) {
      if (row.size() != t.columns.size()) __builtin_trap();
    }
    for (const auto& c : t.columns) t.column(c);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
