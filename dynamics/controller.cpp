#include "dynamics/controller.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dynamics/format.hpp"

namespace gsashape::dynamics {
namespace {

using detail::fmt;

void require(bool ok, const std::string& field, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument("controller." + field + " = " + fmt(value) + ": expected " +
                                expected);
  }
}

void validate_axis(const AxisGains& g, const std::string& axis) {
  const char* nonneg = "a finite value >= 0";
  require(std::isfinite(g.kp) && g.kp >= 0.0, axis + ".kp", g.kp, nonneg);
  require(std::isfinite(g.kpv) && g.kpv >= 0.0, axis + ".kpv", g.kpv, nonneg);
  require(std::isfinite(g.kiv) && g.kiv >= 0.0, axis + ".kiv", g.kiv, nonneg);
  require(std::isfinite(g.kdv) && g.kdv >= 0.0, axis + ".kdv", g.kdv, nonneg);
}

}  // namespace

AttitudeSetpoint attitude_setpoint_from_string(std::string_view name) {
  if (name == "tracking") return AttitudeSetpoint::kTracking;
  if (name == "level") return AttitudeSetpoint::kLevel;
  throw std::invalid_argument("controller.attitude_setpoint = \"" + std::string(name) +
                              "\": expected \"tracking\" or \"level\"");
}

std::string to_string(AttitudeSetpoint s) {
  return s == AttitudeSetpoint::kTracking ? "tracking" : "level";
}

void ControllerParams::validate() const {
  validate_axis(xy, "xy");
  validate_axis(z, "z");
  validate_axis(roll_pitch, "roll_pitch");
  validate_axis(yaw, "yaw");
  require(std::isfinite(derivative_filter) && derivative_filter > 0.0, "derivative_filter",
          derivative_filter, "a finite value > 0");
  require(std::isfinite(nominal_payload_mass) && nominal_payload_mass >= 0.0,
          "nominal_payload_mass", nominal_payload_mass, "a finite value >= 0");
}

}  // namespace gsashape::dynamics
