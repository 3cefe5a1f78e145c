#pragma once
// f(x, y) = |x - 0.3| + y^2 + 1 on U(-1, 1)^2: a kink across the whole domain at
// x = 0.3 with exact statistics (derivation in tests/surrogate/multi_element_test.cpp):
//   mean = 0.545 + 1/3 + 1, V_x = 1/3 + 0.09 - 0.545^2, V_y = 4/45, no interaction.
// The constant keeps relative errors of the mean well defined.
#include <cmath>

#include <Eigen/Core>

#include "uq/distribution.hpp"

namespace gsashape::test::kinked {

inline constexpr double kKink = 0.3;
inline const double kVarX = 1.0 / 3 + 0.09 - 0.545 * 0.545;
inline const double kVarY = 4.0 / 45;
inline const double kMean = 0.545 + 1.0 / 3 + 1.0;

inline double value(double x, double y) { return std::abs(x - kKink) + y * y + 1.0; }

inline uq::JointDistribution square() {
  return uq::JointDistribution(
      {"x", "y"}, {uq::Distribution::uniform(-1, 1), uq::Distribution::uniform(-1, 1)});
}

}  // namespace gsashape::test::kinked
