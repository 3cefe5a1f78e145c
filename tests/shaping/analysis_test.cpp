#include "shaping/analysis.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "shaping/classic.hpp"
#include "test_support.hpp"

using namespace gsashape::shaping;
using gsashape::dynamics::Shaper;
using gsashape::test::kEps;

namespace {
// V is in %, a sum of a few terms of size ≤ 1 → rounding of order 100 × n eps.
constexpr double kZeroVibration = 100 * 32 * kEps;
const Mode kAlpha{0.56294, 0.033};
const Mode kBeta{0.49667, 0.0711};
}  // namespace

TEST_CASE("the unshaped command has 100% vibration at every frequency", "[analysis]") {
  for (double f : {0.1, 0.56, 3.0}) CHECK_NEAR(residual_vibration(Shaper(), f, 0.05), 100.0, 1e-12);
}

TEST_CASE("V = 0 at the design mode for ZV and ZVD, also cascaded", "[analysis]") {
  for (const Mode& m : {kAlpha, kBeta}) {
    CHECK_NEAR(residual_vibration(zv(m), m.frequency_hz, m.damping_ratio), 0.0, kZeroVibration);
    CHECK_NEAR(residual_vibration(zvd(m), m.frequency_hz, m.damping_ratio), 0.0, kZeroVibration);
    const Shaper both = cascade_modes({kAlpha, kBeta}, zvd);
    CHECK_NEAR(residual_vibration(both, m.frequency_hz, m.damping_ratio), 0.0, kZeroVibration);
  }
}

TEST_CASE("ZVD has dV/df = 0 at the design mode, ZV does not", "[analysis]") {
  // V(f0 ± h) is O(h) for ZV (a simple zero of the complex sum) and O(h²) for ZVD (a
  // double zero). The one-sided difference quotient D(h) = V(f0 + h)/h therefore tends to
  // a non-zero limit for ZV and to 0 linearly for ZVD: halving h halves D for ZVD and
  // leaves it unchanged for ZV. Step h = 1e-3 f0: the next-order terms change the ratio
  // by O(h/f0) = 1e-3 relative, and V(f0 + h) ~ (h/f0)² = 1e-6 % is far above rounding
  // (~1e-13 %). kRatioTol = 10 h/f0 leaves room for the constants.
  for (const Mode& m : {kAlpha, kBeta}) {
    const double f0 = m.frequency_hz, z = m.damping_ratio, h = 1e-3 * f0;
    constexpr double kRatioTol = 1e-2;
    for (double sign : {1.0, -1.0}) {
      const auto quotient = [&](const Shaper& s, double step) {
        return residual_vibration(s, f0 + sign * step, z) / step;
      };
      CHECK_NEAR(quotient(zvd(m), h) / quotient(zvd(m), h / 2), 2.0, 2 * kRatioTol);
      CHECK_NEAR(quotient(zv(m), h) / quotient(zv(m), h / 2), 1.0, kRatioTol);
      CHECK(quotient(zvd(m), h) < 1e-2 * quotient(zv(m), h));
    }
  }
}

TEST_CASE("minimax is equiripple over its band, below ZVD's worst case", "[analysis]") {
  const Mode m{0.56294, 0.0};  // undamped, as the closed form assumes
  const Shaper mm = minimax(m);
  const double f0 = m.frequency_hz;
  const double ripple = 100.0 * minimax_ripple();
  CHECK_NEAR(ripple, 11.489, 1e-3);  // (1 + cos 0.7π)/(3 − cos 0.7π) = 11.4893 %
  constexpr double kEqual = 100 * 16 * kEps;
  CHECK_NEAR(residual_vibration(mm, 0.7 * f0, 0.0), ripple, kEqual);
  CHECK_NEAR(residual_vibration(mm, f0, 0.0), ripple, kEqual);
  CHECK_NEAR(residual_vibration(mm, 1.3 * f0, 0.0), ripple, kEqual);
  // The ripple is the maximum over the band (Chebyshev alternation at 3 points), and
  // ZVD's worst case over the same band is larger (cos²(0.35π) = 20.6 % at the edges).
  double worst_mm = 0.0, worst_zvd = 0.0;
  for (const auto& p : sensitivity_curve(mm, 0.7 * f0, 1.3 * f0, 601, 0.0)) {
    worst_mm = std::max(worst_mm, p.vibration);
  }
  for (const auto& p : sensitivity_curve(zvd(m), 0.7 * f0, 1.3 * f0, 601, 0.0)) {
    worst_zvd = std::max(worst_zvd, p.vibration);
  }
  CHECK(worst_mm <= ripple + kEqual);
  CHECK_NEAR(worst_zvd, 100 * std::pow(std::cos(0.35 * std::numbers::pi), 2), 1e-9);
  CHECK(worst_mm < worst_zvd);
}

TEST_CASE("insensitivity width matches the undamped closed forms", "[analysis]") {
  // Undamped ZV: V = |cos(π f / 2 f0)| ≤ tol ⇔ f/f0 ∈ [2 acos(tol)/π, 2 − 2 acos(tol)/π].
  // ZVD: V = cos², so tol → √tol. Root finding to ~1e-13 relative.
  constexpr double kRoot = 1e-10;
  const Mode m{0.5, 0.0};
  const double tol = 0.05;
  const auto width = [](double level) { return 2.0 - 4.0 * std::acos(level) / std::numbers::pi; };
  const InsensitivityBand b1 = insensitivity(zv(m), 0.5, 0.0);
  CHECK(b1.meets_tolerance);
  CHECK_NEAR(b1.width, width(tol), kRoot);
  CHECK_NEAR(b1.f_low, 0.5 * 2.0 * std::acos(tol) / std::numbers::pi, kRoot);
  const InsensitivityBand b2 = insensitivity(zvd(m), 0.5, 0.0);
  CHECK_NEAR(b2.width, width(std::sqrt(tol)), kRoot);
  CHECK(b2.width > b1.width);
  // A wider tolerance widens the band; a shaper that misses its own design frequency has none.
  CHECK(insensitivity(zvd(m), 0.5, 0.0, {.tolerance = 10.0}).width > b2.width);
  const InsensitivityBand off = insensitivity(zv(m), 0.8, 0.0);
  CHECK_FALSE(off.meets_tolerance);
  CHECK(off.width == 0.0);
  // Damped design: the band is finite and contains the design frequency.
  const InsensitivityBand d = insensitivity(zvd(kBeta), kBeta.frequency_hz, kBeta.damping_ratio);
  CHECK(d.f_low < kBeta.frequency_hz);
  CHECK(d.f_high > kBeta.frequency_hz);
  CHECK_NEAR(residual_vibration(zvd(kBeta), d.f_low, kBeta.damping_ratio), 5.0, 1e-9);
  CHECK_NEAR(residual_vibration(zvd(kBeta), d.f_high, kBeta.damping_ratio), 5.0, 1e-9);
}

TEST_CASE("analysis rejects bad frequencies and damping", "[analysis][bad-input]") {
  CHECK_THROWS_AS(residual_vibration(Shaper(), 0.0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(residual_vibration(Shaper(), 1.0, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(sensitivity_curve(Shaper(), 1.0, 0.5, 10, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(sensitivity_curve(Shaper(), 0.5, 1.0, 1, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(insensitivity(Shaper(), 0.5, 0.0, {.tolerance = -1.0}), std::invalid_argument);
}
