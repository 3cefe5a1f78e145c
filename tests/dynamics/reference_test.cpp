#include "dynamics/reference.hpp"

#include <cmath>

#include "test_support.hpp"

using namespace gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::invalid_argument_message;
using gsashape::test::kEps;

namespace {
// Sums of a few O(10) terms.
constexpr double kTol = 64 * kEps * 10;
}  // namespace

TEST_CASE("reference: the paper step, unshaped", "[dynamics][reference]") {
  const Reference r = Reference::paper_step();
  CHECK_NEAR((r.evaluate(-1.0).position).norm(), 0.0, kTol);
  CHECK_NEAR((r.evaluate(0.0).position - Eigen::Vector3d(2, 4, 10)).norm(), 0.0, kTol);
  CHECK_NEAR(r.evaluate(5.0).velocity.norm(), 0.0, kTol);
  CHECK(r.discontinuities(15.0) == std::vector<double>{0.0});
  CHECK(r.last_discontinuity() == 0.0);
}

TEST_CASE("reference: a shaped step is the impulse-weighted sum of delayed steps",
          "[dynamics][reference]") {
  const Shaper zv{{0.0, 0.9, 1.8}, {0.25, 0.5, 0.25}};
  const Reference r = Reference::paper_step(zv);
  const Eigen::Vector3d pf(2, 4, 10);
  CHECK_NEAR((r.evaluate(0.5).position - 0.25 * pf).norm(), 0.0, kTol);
  CHECK_NEAR((r.evaluate(0.9).position - 0.75 * pf).norm(), 0.0, kTol);
  CHECK_NEAR((r.evaluate(2.0).position - pf).norm(), 0.0, kTol);
  CHECK(r.discontinuities(15.0) == std::vector<double>{0.0, 0.9, 1.8});
  CHECK(r.discontinuities(1.0) == std::vector<double>{0.0, 0.9});
  CHECK(r.last_discontinuity() == 1.8);
  // Between jumps the affine command is the left limit at the right end.
  const Reference::AffineCommand a = r.affine_on(0.0, 0.9);
  CHECK_NEAR((a.at(0.9).position - 0.25 * pf).norm(), 0.0, kTol);
}

TEST_CASE("reference: a shaped velocity pulse shapes position and velocity",
          "[dynamics][reference]") {
  const Eigen::Vector3d v(5, 0, 0);
  const Shaper two{{0.0, 1.0}, {0.5, 0.5}};
  const Reference r = Reference::velocity_pulse(v, 5.0, Eigen::Vector3d::Zero(), 0.0, two);
  // On [1, 5) both delayed pulses are active; on [5, 6) only the second.
  CHECK_NEAR((r.evaluate(0.5).velocity - 0.5 * v).norm(), 0.0, kTol);
  CHECK_NEAR((r.evaluate(2.0).velocity - v).norm(), 0.0, kTol);
  CHECK_NEAR((r.evaluate(5.5).velocity - 0.5 * v).norm(), 0.0, kTol);
  CHECK_NEAR(r.evaluate(6.5).velocity.norm(), 0.0, kTol);
  // Position is the integral: 0.5 * 5 * 2 + 0.5 * 5 * 1 at t = 2.
  CHECK_NEAR(r.evaluate(2.0).position.x(), 7.5, kTol);
  CHECK_NEAR(r.evaluate(10.0).position.x(), 25.0, kTol);
  CHECK(r.discontinuities(15.0) == std::vector<double>{0.0, 1.0, 5.0, 6.0});
}

TEST_CASE("reference: piecewise linear and piecewise constant profiles", "[dynamics][reference]") {
  const std::vector<double> t{1.0, 3.0, 4.0};
  const std::vector<Eigen::Vector3d> p{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(2, 0, 1),
                                       Eigen::Vector3d(2, 2, 1)};
  const Reference lin = Reference::piecewise_linear(t, p);
  CHECK_NEAR((lin.evaluate(0.0).position - p[0]).norm(), 0.0, kTol);
  CHECK_NEAR((lin.evaluate(2.0).position - Eigen::Vector3d(1, 0, 1)).norm(), 0.0, kTol);
  CHECK_NEAR((lin.evaluate(2.0).velocity - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, kTol);
  CHECK_NEAR((lin.evaluate(3.5).velocity - Eigen::Vector3d(0, 2, 0)).norm(), 0.0, kTol);
  CHECK_NEAR((lin.evaluate(9.0).position - p[2]).norm(), 0.0, kTol);
  CHECK_NEAR(lin.evaluate(9.0).velocity.norm(), 0.0, kTol);
  const Reference zoh = Reference::piecewise_constant(t, p);
  CHECK_NEAR((zoh.evaluate(3.5).position - p[1]).norm(), 0.0, kTol);
  CHECK_NEAR(zoh.evaluate(3.5).velocity.norm(), 0.0, kTol);
  CHECK(zoh.discontinuities(15.0) == std::vector<double>{1.0, 3.0, 4.0});
}

TEST_CASE("reference: the identity shaper is the unshaped command", "[dynamics][reference]") {
  // A file's keys with no impulses at all are the identity (shaper_test: their checks).
  const Reference r = Reference::paper_step(Shaper::from_keys({}, {}));
  CHECK(r.shaper() == Shaper());
  CHECK(r.discontinuities(15.0) == std::vector<double>{0.0});
  CHECK_NEAR((r.evaluate(0.0).position - Eigen::Vector3d(2, 4, 10)).norm(), 0.0, kTol);
}

TEST_CASE("reference: bad profiles throw naming the field", "[dynamics][reference]") {
  CHECK_THAT(
      invalid_argument_message([] {
        Reference::piecewise_linear({0.0, 0.0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()});
      }),
      Contains("reference.knot_times[1] = 0"));
  CHECK_THAT(
      invalid_argument_message([] { Reference::velocity_pulse(Eigen::Vector3d(5, 0, 0), -1.0); }),
      Contains("reference.pulse_duration = -1"));
}
