#include "dynamics/integrator.hpp"

#include <cmath>

#include "test_support.hpp"

using namespace gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::invalid_argument_message;
using gsashape::test::kEps;

namespace {

using Vec2 = Eigen::Matrix<double, 2, 1>;
// Harmonic oscillator y'' = −y: y = (cos t, −sin t) from (1, 0).
struct Oscillator {
  void operator()(double, const Vec2& y, Vec2& dy) const { dy << y[1], -y[0]; }
};
Vec2 exact(double t) { return Vec2(std::cos(t), -std::sin(t)); }

double fixed_step_error(double h, double t_end) {
  Dop853<2> integ(IntegratorOptions{});
  Oscillator sys;
  Vec2 y = exact(0.0);
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int i = 0; i < n; ++i) y = integ.fixed_step(sys, i * h, y, h);
  return (y - exact(n * h)).norm();
}

}  // namespace

TEST_CASE("integrator: DOP853 converges with order 8 at fixed steps", "[dynamics][integrator]") {
  // Global error C h^8: halving h divides it by 2^8 = 256. The steps are large enough
  // that the error (1e-7 .. 1e-11) stays far above rounding (~1e-15).
  const double e1 = fixed_step_error(0.8, 8.0), e2 = fixed_step_error(0.4, 8.0),
               e3 = fixed_step_error(0.2, 8.0);
  INFO("errors " << e1 << " " << e2 << " " << e3);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  // The asymptotic regime is reached from above; ±0.6 allows the pre-asymptotic drift.
  CHECK_NEAR(order23, 8.0, 0.6);
  CHECK(order12 > 6.5);
}

TEST_CASE("integrator: dense output is 7th-order accurate inside a step",
          "[dynamics][integrator]") {
  // One step from 0 to h; local interpolation error O(h^8): ratio 2^8 on halving h.
  const auto interp_error = [](double h) {
    IntegratorOptions opt;
    opt.initial_step = h;
    opt.max_step = h;
    opt.rtol = 1.0;  // accept the step whatever its error: we test the interpolant
    opt.atol = 1.0;
    Dop853<2> integ(opt);
    Oscillator sys;
    Vec2 y = exact(0.0);
    double err = 0.0;
    integ.integrate(sys, 0.0, h, y, [&](const auto& s) {
      for (double f : {0.2, 0.5, 0.7}) {
        const double t = s.t0() + f * h;
        err = std::max(err, (s.state(t) - exact(t)).norm());
        CHECK_NEAR(s.component(0, t), s.state(t)[0], 4 * kEps);
      }
    });
    return err;
  };
  const double e1 = interp_error(0.8), e2 = interp_error(0.4);
  INFO("errors " << e1 << " " << e2);
  CHECK(std::log2(e1 / e2) > 7.0);
}

TEST_CASE("integrator: adaptive error follows the tolerance and lands on the end",
          "[dynamics][integrator]") {
  double previous = 1.0;
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    IntegratorOptions opt;
    opt.rtol = tol;
    opt.atol = tol;
    Dop853<2> integ(opt);
    Oscillator sys;
    Vec2 y = exact(0.0);
    double t_last = 0.0;
    REQUIRE(integ.integrate(sys, 0.0, 20.0, y, [&](const auto& s) { t_last = s.t1(); }) ==
            IntegrationStatus::kSuccess);
    CHECK(t_last == 20.0);
    CHECK(integ.t_reached() == 20.0);
    const double err = (y - exact(20.0)).norm();
    // Global error over ~3 periods: a few hundred times the local tolerance at most.
    CHECK(err <= 1e3 * tol);
    CHECK(err < previous);
    previous = err;
  }
}

TEST_CASE("integrator: failures are statuses with the time reached", "[dynamics][integrator]") {
  using Vec1 = Eigen::Matrix<double, 1, 1>;
  SECTION("blow-up y' = y^2 from y(0) = 1 (singular at t = 1)") {
    Dop853<1> integ(IntegratorOptions{});
    auto sys = [](double, const Vec1& y, Vec1& dy) { dy[0] = y[0] * y[0]; };
    Vec1 y(1.0);
    const IntegrationStatus st = integ.integrate(sys, 0.0, 2.0, y);
    // The step size collapses at the singularity (to within the accumulated error of
    // the solution, which grows like 1/(1 − t)).
    CHECK(st == IntegrationStatus::kStepSizeUnderflow);
    CHECK_NEAR(integ.t_reached(), 1.0, 1e-6);
  }
  SECTION("too many steps") {
    IntegratorOptions opt;
    opt.max_steps = 5;
    Dop853<2> integ(opt);
    Oscillator sys;
    Vec2 y = exact(0.0);
    CHECK(integ.integrate(sys, 0.0, 100.0, y) == IntegrationStatus::kTooManySteps);
    CHECK(integ.t_reached() < 100.0);
  }
  SECTION("non-finite right-hand side") {
    Dop853<1> integ(IntegratorOptions{});
    auto sys = [](double t, const Vec1&, Vec1& dy) { dy[0] = t < 0.5 ? 1.0 : std::nan(""); };
    Vec1 y(0.0);
    CHECK(integ.integrate(sys, 0.0, 1.0, y) == IntegrationStatus::kNonFiniteState);
    CHECK(integ.t_reached() <= 0.5);
    CHECK(std::isfinite(y[0]));
  }
  CHECK(to_string(IntegrationStatus::kStepSizeUnderflow) == "step-size underflow");
  CHECK(to_string(IntegrationStatus::kNonFiniteState) == "non-finite state");
}

TEST_CASE("integrator: invalid options throw naming the field", "[dynamics][integrator]") {
  IntegratorOptions o;
  o.rtol = 0.0;
  CHECK_THAT(invalid_argument_message([&] { o.validate(); }), Contains("integrator.rtol = 0"));
  o = IntegratorOptions{};
  o.atol = std::nan("");
  CHECK_THAT(invalid_argument_message([&] { o.validate(); }), Contains("integrator.atol = nan"));
  o = IntegratorOptions{};
  o.max_steps = 0;
  CHECK_THAT(invalid_argument_message([&] { Dop853<2>{o}; }), Contains("integrator.max_steps"));
}
