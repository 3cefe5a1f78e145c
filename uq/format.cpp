#include "uq/format.hpp"

#include <array>
#include <charconv>

namespace gsashape::uq {

std::string format_number(double x) {
  std::array<char, 32> buf{};  // the longest double, "-2.2250738585072014e-308", is 24
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), res.ptr);
}

}  // namespace gsashape::uq
