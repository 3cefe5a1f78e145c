#include "dynamics/shaper.hpp"

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "test_support.hpp"

using gsashape::dynamics::kMergeTolerance;
using gsashape::dynamics::Shaper;
using gsashape::test::invalid_argument_message;
using gsashape::test::kEps;

namespace {

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

}  // namespace

TEST_CASE("default shaper is the identity", "[shaper]") {
  const Shaper s;
  REQUIRE(s.size() == 1);
  CHECK(s.times()[0] == 0.0);
  CHECK(s.amplitudes()[0] == 1.0);
  CHECK(s.duration() == 0.0);
  const auto u = [](double t) { return t < 0.0 ? 0.0 : 3.0 * t; };
  CHECK(s.shape_at(u, 2.0) == 6.0);
}

TEST_CASE("validation names the field and the value", "[shaper][bad-input]") {
  using V = std::vector<double>;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(invalid_argument_message([] { Shaper(V{}, V{}); }), Catch::Contains("times"));
  CHECK_THAT(invalid_argument_message([] {
               Shaper(V{0.0, 1.0}, V{1.0});
             }),
             Catch::Contains("amplitudes"));
  CHECK_THAT(invalid_argument_message([] {
               Shaper(V{-0.5, 1.0}, V{0.5, 0.5});
             }),
             Catch::Contains("times[0] = -0.5") && Catch::Contains(">= 0"));
  CHECK_THAT(invalid_argument_message([] {
               Shaper(V{0.0, 1.0, 0.5}, V{0.3, 0.3, 0.4});
             }),
             Catch::Contains("times[2] = 0.5") && Catch::Contains("non-decreasing"));
  CHECK_THAT(invalid_argument_message([&] {
               Shaper(V{0.0, nan}, V{0.5, 0.5});
             }),
             Catch::Contains("times[1]"));
  CHECK_THAT(invalid_argument_message([&] {
               Shaper(V{0.0, 1.0}, V{nan, 0.5});
             }),
             Catch::Contains("amplitudes[0]"));
  CHECK_THAT(invalid_argument_message([] {
               Shaper(V{0.0, 1.0}, V{0.5, 0.6});
             }),
             Catch::Contains("sum of amplitudes = 1.1") && Catch::Contains("expected 1"));
  // Table II prints 4 decimals: such a truncated shaper is refused, not silently renormalised.
  CHECK_THAT(invalid_argument_message([] {
               Shaper(V{0.0, 1.0}, V{0.5, 0.5001});
             }),
             Catch::Contains("sum of amplitudes"));
  // Negative amplitudes summing to 1 are legitimate shapers.
  CHECK_NOTHROW(Shaper(V{0.0, 0.5, 1.0}, V{1.0, -1.0, 1.0}));
  // Equal times are allowed (merge() joins them).
  CHECK_NOTHROW(Shaper(V{0.0, 0.0}, V{0.5, 0.5}));
}

TEST_CASE("merge joins impulses within the tolerance and does not chain", "[shaper]") {
  const Shaper s({0.0, 1.0, 1.0 + 0.5e-9, 1.0 + 0.9e-9, 1.0 + 1.5e-9, 2.0},
                 {0.1, 0.2, 0.1, 0.1, 0.2, 0.3});
  const Shaper m = s.merged();
  // 1.0, 1.0+0.5e-9, 1.0+0.9e-9 are within 1e-9 of the group start 1.0; 1.0+1.5e-9 is not,
  // although it is within 1e-9 of its neighbour.
  REQUIRE(m.size() == 4);
  CHECK(m.times()[1] == 1.0);
  CHECK_NEAR(m.amplitudes()[1], 0.4, 4 * kEps);
  CHECK(m.times()[2] == 1.0 + 1.5e-9);
  CHECK_NEAR(sum(m.amplitudes()), 1.0, 8 * kEps);
  CHECK(s.merged(0.0).size() == 6);
  CHECK_THROWS_AS(s.merged(-1.0), std::invalid_argument);
}

TEST_CASE("shaping a command gives sum A_i u(t - T_i)", "[shaper]") {
  const Shaper s({0.0, 1.0, 2.0}, {0.25, 0.5, 0.25});
  const auto step = [](double t) { return t < 0.0 ? 0.0 : 10.0; };
  const auto shaped = s.shape(step);
  CHECK(shaped(-0.1) == 0.0);
  CHECK(shaped(0.5) == 2.5);
  CHECK(shaped(1.5) == 7.5);
  CHECK(shaped(2.0) == 10.0);  // the full step once the last impulse has passed
  const auto ramp = [](double t) { return t < 0.0 ? 0.0 : t; };
  // For t >= T_N a ramp is delayed by the amplitude-weighted mean time, Σ A_i T_i = 1.
  CHECK_NEAR(s.shape_at(ramp, 5.0), 4.0, 8 * kEps);
  // Vector commands (Eigen), as the simulator shapes positions.
  const auto vec_step = [](double t) {
    return t < 0.0 ? Eigen::Vector3d::Zero().eval() : Eigen::Vector3d(2.0, 4.0, 10.0);
  };
  const Eigen::Vector3d p = s.shape_at(vec_step, 1.0);
  CHECK(p.isApprox(0.75 * Eigen::Vector3d(2.0, 4.0, 10.0)));
}

TEST_CASE("a flight's keys: messages name them, no impulses is the identity", "[shaper]") {
  using V = std::vector<double>;
  const auto msg = [](const V& times, const V& amplitudes) {
    return invalid_argument_message([&] { Shaper::from_keys(times, amplitudes); });
  };
  CHECK_THAT(msg({0.0, 1.0}, {0.5, 0.4}), Catch::Contains("shaper.amplitudes sum to 0.9"));
  CHECK_THAT(msg({-0.1, 1.0}, {0.5, 0.5}),
             Catch::Contains("shaper.times[0] = -0.1: expected >= 0"));
  CHECK_THAT(msg({0.0, 1.0, 0.5}, {0.5, 0.25, 0.25}),
             Catch::Contains("shaper.times[2] = 0.5: expected >= shaper.times[1] = 1"));
  CHECK_THAT(msg({0.0, std::nan("")}, {0.5, 0.5}), Catch::Contains("shaper.times[1] = nan"));
  CHECK_THAT(msg({0.0, 1.0}, {1.0}), Catch::Contains("shaper.amplitudes has 1 entries"));
  CHECK_THAT(msg({}, {1.0}), Catch::Contains("shaper.amplitudes has 1 entries"));
  CHECK(Shaper::from_keys({}, {}) == Shaper());
  CHECK(Shaper::from_keys({0.0, 0.9, 1.9}, {0.3, 0.3, 0.4}) ==
        Shaper({0.0, 0.9, 1.9}, {0.3, 0.3, 0.4}));
}
