#include "uq/format.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace gsashape::uq {

std::string format_number(double x) {
  std::array<char, 32> buf{};  // the longest double, "-2.2250738585072014e-308", is 24
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), res.ptr);
}

double parse_number(const std::string& field, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  // Decimal only: strtod would also take hexadecimal ("0x10" = 16).
  const bool hex = text.find_first_of("xX") != std::string::npos;
  if (used == 0 || used != text.size() || !std::isfinite(value) || hex) {
    throw std::invalid_argument(field + " = \"" + text + "\": expected a finite number");
  }
  return value;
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
