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
