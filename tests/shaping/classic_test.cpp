#include "shaping/classic.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "shaping/analysis.hpp"
#include "shaping/cascade.hpp"
#include "test_support.hpp"

using namespace gsashape::shaping;
using gsashape::dynamics::Shaper;
using gsashape::test::kEps;

namespace {

// The modes behind the paper's Table II (spec §5).
const std::vector<Mode> kPaperModes = {{0.56294, 0.033}, {0.49667, 0.0711}};

// Table II prints 4 decimals: a value that rounds to it is within half a unit
// of the last place, 0.5e-4. The table's minimax 0.1234 is A0 (1 − 2 A0) =
// 0.12334992..., rounded twice (to 0.12335, then 0.1234), so the tolerance
// admits double rounding, 0.5e-4 + 0.5e-5; a wrong formula misses by far more.
constexpr double kFourDecimals = 0.55e-4;

// Table II rows after T_0 = 0 (switch times) and A_0.. (magnitudes).
void check_table(const Shaper& s, const std::vector<double>& times,
                 const std::vector<double>& amplitudes) {
  REQUIRE(s.size() == amplitudes.size());
  CHECK(s.times()[0] == 0.0);
  for (std::size_t i = 0; i < times.size(); ++i) {
    INFO("T_" << i + 1);
    CHECK_NEAR(s.times()[i + 1], times[i], kFourDecimals);
  }
  for (std::size_t i = 0; i < amplitudes.size(); ++i) {
    INFO("A_" << i);
    CHECK_NEAR(s.amplitudes()[i], amplitudes[i], kFourDecimals);
  }
}

}  // namespace

TEST_CASE("paper Table II: non-robust (ZV x ZV), 4 impulses", "[classic][paper]") {
  check_table(cascade_modes(kPaperModes, zv), {0.8882, 1.0067, 1.8949},
              {0.2923, 0.2635, 0.2336, 0.2106});
  CHECK_NEAR(cascade_modes(kPaperModes, zv).duration(), 1.8949, kFourDecimals);
}

TEST_CASE("paper Table II: robust (ZVD x ZVD), 9 impulses", "[classic][paper]") {
  const Shaper s = cascade_modes(kPaperModes, zvd);
  check_table(s, {0.8882, 1.0067, 1.7764, 1.8949, 2.0134, 2.7831, 2.9016, 3.7898},
              {0.0854, 0.1540, 0.1366, 0.0694, 0.2462, 0.0546, 0.1110, 0.0984, 0.0444});
  CHECK_NEAR(s.duration(), 3.7898, kFourDecimals);
}

TEST_CASE("paper Table II: minimax, 9 impulses, A4 = 0.1959", "[classic][paper]") {
  const Shaper s = cascade_modes(kPaperModes, [](const Mode& m) { return minimax(m); });
  // The table prints A4 = 0.1956; the closed form (and the paper's text) give 0.1959.
  check_table(s, {0.8882, 1.0067, 1.7764, 1.8949, 2.0134, 2.7831, 2.9016, 3.7898},
              {0.0777, 0.1234, 0.1234, 0.0777, 0.1959, 0.0777, 0.1234, 0.1234, 0.0777});
}

TEST_CASE("minimax A0: general-band formula reduces to the spec's at the default band",
          "[classic]") {
  const double c = std::cos(0.7 * std::numbers::pi);
  const double spec_a0 = 2.0 * (1.0 + c) / (5.0 + 4.0 * c - std::cos(1.4 * std::numbers::pi));
  const Shaper s = minimax({0.5, 0.0});
  CHECK_NEAR(s.amplitudes()[0], spec_a0, 8 * kEps);
  CHECK_NEAR(s.amplitudes()[2], spec_a0, 8 * kEps);
  CHECK_NEAR(s.times()[1], 1.0, 4 * kEps);  // π/ω_d = 1/(2f)
  CHECK_NEAR(minimax_ripple(), 100.0 / 100.0 * (1.0 + c) / (3.0 - c), 8 * kEps);
  // An asymmetric band: centre (0.6 + 1.2)/2 = 0.9 ω_d sets the times.
  const Shaper a = minimax({0.5, 0.0}, {0.6, 1.2});
  CHECK_NEAR(a.times()[1], 1.0 / 0.9, 8 * kEps);
  CHECK_THROWS_AS(minimax({0.5, 0.0}, {1.2, 0.6}), std::invalid_argument);
  CHECK_THROWS_AS(minimax({0.5, 0.0}, {0.0, 1.3}), std::invalid_argument);
}

TEST_CASE("ZV^n is ZV convolved n times", "[classic]") {
  const Mode m{0.56294, 0.033};
  Shaper power = zv(m);
  for (int n = 2; n <= 4; ++n) {
    power = cascade(power, zv(m));
    const Shaper closed = zv_power(m, n);
    REQUIRE(closed.size() == static_cast<std::size_t>(n + 1));
    REQUIRE(power.size() == closed.size());
    for (std::size_t i = 0; i < closed.size(); ++i) {
      CHECK_NEAR(closed.times()[i], power.times()[i], 16 * kEps);
      CHECK_NEAR(closed.amplitudes()[i], power.amplitudes()[i], 16 * kEps);
    }
  }
  CHECK(zvdd(m) == zv_power(m, 3));
  // ZV with the spec's K': A = (K', 1)/(1 + K').
  const double k = std::exp(0.033 * std::numbers::pi / std::sqrt(1.0 - 0.033 * 0.033));
  CHECK_NEAR(zv(m).amplitudes()[0], k / (1.0 + k), 4 * kEps);
  CHECK_NEAR(half_period_decay_ratio(m), k, 4 * kEps);
}

TEST_CASE("EI: undamped closed form, damped curve fit near its tolerance", "[classic]") {
  const double v = 0.05;
  const Shaper u = ei({0.5, 0.0}, v);
  // Undamped, the fit's constant terms are the exact ((1+V)/4, (1−V)/2, (1+V)/4) to the
  // fit's 5 digits (0.24968 + 0.24961 V vs 0.25 + 0.25 V).
  constexpr double kFitDigits = 1e-3;
  CHECK_NEAR(u.amplitudes()[0], (1 + v) / 4, kFitDigits);
  CHECK_NEAR(u.amplitudes()[1], (1 - v) / 2, kFitDigits);
  CHECK_NEAR(u.times()[1], 1.0, kFitDigits);  // T_d/2
  CHECK_NEAR(u.times()[2], 2.0, 4 * kEps);    // T_d = 1/f
  // V at the design frequency is V_tol (in %) up to the fit's accuracy: the fit's
  // amplitude errors of ~1e-3 move V by at most ~4e-3 → 0.4 percentage points.
  constexpr double kFitVibration = 0.4;
  for (double z : {0.0, 0.033, 0.0711, 0.15}) {
    INFO("zeta = " << z);
    const Shaper s = ei({0.5, z}, v);
    CHECK_NEAR(residual_vibration(s, 0.5, z), 100 * v, kFitVibration);
    // Two zeros, one either side: the vibration dips far below V_tol around 0.5 ± 0.1 f.
    const auto curve = sensitivity_curve(s, 0.3, 0.5, 401, z);
    double low = 100.0;
    for (const auto& p : curve) low = std::min(low, p.vibration);
    CHECK(low < 0.5);
  }
  CHECK_THROWS_AS(ei({0.5, 0.0}, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(ei({0.5, 0.4}, 0.05), std::invalid_argument);
}

TEST_CASE("modes are validated: f > 0 and 0 <= zeta < 1", "[classic][bad-input]") {
  const auto message = [](const Mode& m) {
    try {
      m.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(message({0.0, 0.03}), Catch::Contains("frequency_hz = 0"));
  CHECK_THAT(message({-1.0, 0.03}), Catch::Contains("frequency_hz = -1"));
  CHECK_THAT(message({0.5, 1.0}), Catch::Contains("damping_ratio = 1"));
  CHECK_THAT(message({0.5, -0.1}), Catch::Contains("damping_ratio = -0.1"));
  CHECK_THAT(message({std::nan(""), 0.1}), Catch::Contains("frequency_hz"));
  CHECK_THROWS_AS(zv({0.5, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(zv_power({0.5, 0.0}, 0), std::invalid_argument);
  CHECK_THROWS_AS(cascade_modes({}, zv), std::invalid_argument);
}
