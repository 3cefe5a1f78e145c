// The flight as a model of named inputs: the peaks variant agrees with the plain one.
#include "shaping/design/flight_model.hpp"

#include <cmath>

#include <catch2/catch.hpp>

namespace gs = gsashape::design;
namespace dyn = gsashape::dynamics;

TEST_CASE("the peaks model returns the plain ranges and the peaks that decide them",
          "[shaping][flight_model]") {
  dyn::FlightScenario scenario;
  const gs::ShapedModel plain = gs::shaped_flight_model(scenario, {"mass", "length"});
  const gs::ShapedModel peaks = gs::shaped_peaks_model(scenario, {"mass", "length"});
  const dyn::Shaper shaper({0.0, 0.9}, {0.5, 0.5});
  const Eigen::Vector2d x(0.6, 1.1);
  const Eigen::VectorXd y = plain(shaper, x);
  const Eigen::VectorXd z = peaks(shaper, x);
  constexpr auto K = static_cast<Eigen::Index>(gs::kPeakCandidates);
  REQUIRE(z.size() == 2 + 8 * K);
  // The same flight: the ranges are bit-identical.
  CHECK(z(0) == y(0));
  CHECK(z(1) == y(1));
  for (Eigen::Index o = 0; o < 2; ++o) {
    const Eigen::Index max_at = 2 + o * 4 * K, min_at = max_at + 2 * K;
    // The first pair of each side is the range's own max (min).
    const double kScaling = 1e-13 * y(o);  // rounding of the degree conversion
    CHECK(std::abs(z(max_at + 1) - z(min_at + 1) - y(o)) <= kScaling);
    for (Eigen::Index j = 1; j < K; ++j) {
      if (z(max_at + 2 * j) == gs::kNoPeak) break;
      CHECK(z(max_at + 2 * j + 1) <= z(max_at + 2 * j - 1));  // largest first
      CHECK(z(max_at + 2 * j) >= 0.0);                        // a time in the flight
      CHECK(z(max_at + 2 * j) <= scenario.options.duration);
    }
    for (Eigen::Index j = 1; j < K; ++j) {
      if (z(min_at + 2 * j) == gs::kNoPeak) break;
      CHECK(z(min_at + 2 * j + 1) >= z(min_at + 2 * j - 1));  // smallest first
    }
  }
  CHECK_THROWS_WITH(gs::shaped_peaks_model(scenario, {"mass", "no.such.key"}),
                    Catch::Matchers::Contains("no.such.key"));
}

TEST_CASE("the peaks sensitivity model: the peaks model's outputs, and their derivatives",
          "[shaping][flight_model]") {
  dyn::FlightScenario scenario;
  scenario.options.integrator.rtol = scenario.options.integrator.atol = 1e-11;
  const std::vector<std::string> inputs{"mass", "length"};
  const gs::ShapedModel peaks = gs::shaped_peaks_model(scenario, inputs);
  // Two directions that keep the shaper valid: T_1 later; amplitude from A_0 to A_1.
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4, 2);
  d(1, 0) = 1.0;
  d(2, 1) = -1.0;
  d(3, 1) = 1.0;
  const gs::ShapedModel sens = gs::shaped_peaks_sensitivity_model(scenario, inputs, d);
  const dyn::Shaper shaper({0.0, 0.9}, {0.5, 0.5});
  const Eigen::Vector2d x(0.6, 1.1);
  const Eigen::VectorXd z = peaks(shaper, x);
  const Eigen::VectorXd s = sens(shaper, x);
  constexpr auto K = static_cast<Eigen::Index>(gs::kPeakCandidates);
  constexpr auto C = static_cast<Eigen::Index>(gs::kPeakColumns);
  REQUIRE(s.size() == C + (2 + 4 * K) * 2);
  // The same flight: the peaks model's columns to the bit.
  CHECK(s.head(C) == z);
  // The derivatives against central differences of the peaks model along each direction:
  // the peaks' times move by ~1e-3 s per 1e-4 step, well inside their matching window, and
  // the central differences' error, h^2 |y'''| / 6 + tol/h, is ~1e-6 of these gradients.
  constexpr double h = 1e-4;
  constexpr double kTol = 1e-5;  // relative to the largest gradient of the flight
  const auto moved = [&](Eigen::Index dir, double sign) {
    std::vector<double> t = shaper.times(), a = shaper.amplitudes();
    t[1] += sign * h * d(1, dir);
    a[0] += sign * h * d(2, dir);
    a[1] += sign * h * d(3, dir);
    return peaks(dyn::Shaper(t, a), x);
  };
  for (Eigen::Index dir = 0; dir < 2; ++dir) {
    const Eigen::VectorXd cd = (moved(dir, 1.0) - moved(dir, -1.0)) / (2.0 * h);
    double scale = 0.0;
    for (Eigen::Index o = 0; o < 2; ++o) scale = std::max(scale, std::abs(s(C + o * 2 + dir)));
    REQUIRE(scale > 0.0);
    for (Eigen::Index o = 0; o < 2; ++o) {  // dR_alpha, dR_beta
      INFO("output " << o << ", direction " << dir);
      CHECK(std::abs(s(C + o * 2 + dir) - cd(o)) <= kTol * scale);
    }
    for (Eigen::Index slot = 0; slot < 4 * K; ++slot) {
      if (z(2 + 2 * slot) == gs::kNoPeak) continue;
      INFO("slot " << slot << ", direction " << dir);
      CHECK(std::abs(s(C + 4 + slot * 2 + dir) - cd(3 + 2 * slot)) <= kTol * scale);
    }
  }
  // Not a step: refused, naming the reference.
  dyn::FlightScenario pulse = scenario;
  pulse.mission.kind = dyn::Mission::Kind::kVelocityPulse;
  CHECK_THROWS_WITH(gs::shaped_peaks_sensitivity_model(pulse, inputs, d),
                    Catch::Contains("reference"));
}
