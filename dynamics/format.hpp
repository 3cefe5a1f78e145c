#pragma once
// Internal: numbers in error messages, as the shortest decimal that reads back
// to the same double, so a user finds the offending value in a file. The same
// rule as uq::format_number, which the libraries built on uq use; dynamics may
// not depend on uq, so it keeps this one.
#include <array>
#include <charconv>
#include <string>

namespace gsashape::dynamics::detail {

inline std::string fmt(double v) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

}  // namespace gsashape::dynamics::detail
