#pragma once
// Helpers shared by the tests. Every comparison here fails on NaN, because
// `!(x <= tol)` is true when x is NaN.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

namespace gsashape::test {

/// Machine epsilon, the unit all derived tolerances are written in.
inline constexpr double kEps = std::numeric_limits<double>::epsilon();

/// |a - b| <= tol, false for NaN in either argument.
inline bool near(double a, double b, double tol) {
  return std::isfinite(a) && std::isfinite(b) && std::abs(a - b) <= tol;
}

/// |a - b| <= rel * max(|a|, |b|), false for NaN.
inline bool near_rel(double a, double b, double rel) {
  return std::isfinite(a) && std::isfinite(b) &&
         std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b));
}

/// The what() of the std::invalid_argument that f throws, or a marker if it throws
/// nothing (so a CHECK on the message fails readably).
template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument thrown>";
}

}  // namespace gsashape::test

/// CHECK that a and b agree within tol, printing all three on failure; fails on NaN.
#define CHECK_NEAR(a, b, tol)                                    \
  do {                                                           \
    const double check_near_a_ = (a), check_near_b_ = (b);       \
    INFO(#a " = " << check_near_a_ << ", " #b " = " << check_near_b_ \
              << ", tol = " << (tol));                           \
    CHECK(::gsashape::test::near(check_near_a_, check_near_b_, (tol))); \
  } while (false)

#define REQUIRE_NEAR(a, b, tol)                                  \
  do {                                                           \
    const double check_near_a_ = (a), check_near_b_ = (b);       \
    INFO(#a " = " << check_near_a_ << ", " #b " = " << check_near_b_ \
              << ", tol = " << (tol));                           \
    REQUIRE(::gsashape::test::near(check_near_a_, check_near_b_, (tol))); \
  } while (false)
