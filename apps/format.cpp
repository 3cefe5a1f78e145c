#include "apps/format.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "uq/format.hpp"

namespace gsashape::app {

std::string fmt(double x) {
  if (!std::isfinite(x)) return "nan";  // gnuplot data files read "nan" as missing
  return uq::format_number(x);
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

}  // namespace gsashape::app
