#include "apps/format.hpp"

#include <charconv>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace gsashape::app {

std::string fmt(double x) {
  if (!std::isfinite(x)) return "nan";  // gnuplot data files read "nan" as missing
  // Shortest decimal that reads back to the same double: "0.6", not
  // "0.59999999999999998"; exact, so a value can be found in its file.
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

nlohmann::json per_input(const std::vector<std::string>& names, const std::vector<double>& v) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size() && i < v.size(); ++i) j[names[i]] = number(v[i]);
  return j;
}

nlohmann::json per_input(const std::vector<std::string>& names,
                         const std::vector<uq::Interval>& v) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size() && i < v.size(); ++i) j[names[i]] = {v[i].lo, v[i].hi};
  return j;
}

std::string fixed(double x, int decimals) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(decimals) << x;
  return o.str();
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t b = 0;
  while (true) {
    const auto e = s.find(sep, b);
    parts.push_back(s.substr(b, e == std::string::npos ? e : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return parts;
}

}  // namespace gsashape::app
