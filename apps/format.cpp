#include "apps/format.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace gsashape::app {

std::string fmt(double x) {
  if (!std::isfinite(x)) return "nan";
  std::ostringstream o;
  o << std::setprecision(17) << x;
  return o.str();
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

}  // namespace gsashape::app
