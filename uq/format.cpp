#include "uq/format.hpp"

#include <array>
#include <charconv>

namespace gsashape::uq {

std::string format_number(double x) {
  std::array<char, 32> buf{};  // the longest double, "-2.2250738585072014e-308", is 24
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), res.ptr);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t pos = s.find(sep, start);
    parts.push_back(s.substr(start, pos == std::string::npos ? pos : pos - start));
    if (pos == std::string::npos) return parts;
    start = pos + 1;
  }
}

}  // namespace gsashape::uq
