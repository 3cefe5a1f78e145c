#include "dynamics/integrator.hpp"

#include <cmath>

#include "dynamics/flight.hpp"
#include "dynamics/vern98.hpp"
#include "dynamics_test_support.hpp"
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

// ---- Verner 9(8) ----

namespace {

// Global error at t_end of fixed steps h with Vern98's 9th-order solution, or with its
// embedded 8th-order one propagated instead (the error estimate's own order).
double vern98_fixed_step_error(double h, double t_end, bool embedded) {
  Vern98<2> integ(IntegratorOptions{});
  Oscillator sys;
  Vec2 y = exact(0.0), y8;
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int i = 0; i < n; ++i) {
    const Vec2 y9 = integ.fixed_step(sys, i * h, y, h, &y8);
    y = embedded ? y8 : y9;
  }
  return (y - exact(n * h)).norm();
}

// |Σ terms − expected| against the rounding of the sum: each coefficient is a decimal
// rounded to double (eps/2 relative) and each product and sum adds eps/2, so 8 eps of
// the sum of magnitudes covers the at most ~21-term sums below with room.
bool sum_matches(const std::vector<double>& terms, double expected) {
  double sum = 0.0, magnitude = 0.0;
  for (double x : terms) sum += x, magnitude += std::abs(x);
  return std::abs(sum - expected) <= 8 * kEps * std::max(magnitude, std::abs(expected));
}

}  // namespace

TEST_CASE("integrator: Vern98 tableau satisfies the cheap order conditions",
          "[dynamics][integrator]") {
  const auto& tb = vern98::tableau();
  const auto& c = tb.c;
  SECTION("row sums c_i = Σ_j a_ij, for the step's, f(y1)'s and the interpolant's rows") {
    for (int i = 0; i < 21; ++i) {
      std::vector<double> row(tb.a[i].begin(), tb.a[i].begin() + i);
      INFO("row " << i);
      CHECK(sum_matches(row, c[i]));
      for (int j = i; j < 21; ++j) CHECK(tb.a[i][j] == 0.0);  // explicit
    }
  }
  SECTION("quadrature: Σ b_i c_i^k = 1/(k+1), k <= 8 (9th order); b̂ = b + d, k <= 7") {
    for (int k = 0; k <= 8; ++k) {
      std::vector<double> t9, t8;
      for (int i = 0; i < 16; ++i) {
        t9.push_back(tb.b[i] * std::pow(c[i], k));
        t8.push_back((tb.b[i] + tb.d[i]) * std::pow(c[i], k));
      }
      INFO("k = " << k);
      CHECK(sum_matches(t9, 1.0 / (k + 1)));
      if (k <= 7) CHECK(sum_matches(t8, 1.0 / (k + 1)));
    }
    // The error weights sum to zero (both solutions are consistent) and do not vanish.
    CHECK(sum_matches(std::vector<double>(tb.d.begin(), tb.d.end()), 0.0));
    CHECK(std::abs(tb.d[15]) > 0.01);
  }
  SECTION("Σ_i b_i Σ_j a_ij c_j^k = 1/((k+1)(k+2)), k <= 7 (the bushy-tree conditions)") {
    for (int k = 0; k <= 7; ++k) {
      std::vector<double> terms;
      for (int i = 0; i < 16; ++i) {
        for (int j = 0; j < i; ++j) terms.push_back(tb.b[i] * tb.a[i][j] * std::pow(c[j], k));
      }
      INFO("k = " << k);
      CHECK(sum_matches(terms, 1.0 / ((k + 1) * (k + 2))));
    }
  }
  SECTION("interpolant: b_i(1) = b_i and Σ b_i(θ) c_i^k = θ^(k+1)/(k+1), k <= 7") {
    const auto weight = [&](int i, double theta) {
      std::vector<double> terms;
      for (int j = 0; j < 8; ++j) terms.push_back(tb.p[i][j] * std::pow(theta, j + 1));
      return terms;
    };
    for (int i = 0; i < 21; ++i) {
      INFO("stage " << i);
      CHECK(sum_matches(weight(i, 1.0), i < 16 ? tb.b[i] : 0.0));
    }
    for (double theta : {0.25, 0.5, 0.8}) {
      for (int k = 0; k <= 7; ++k) {
        std::vector<double> terms;
        for (int i = 0; i < 21; ++i) {
          for (double w : weight(i, theta)) terms.push_back(w * std::pow(c[i], k));
        }
        INFO("theta = " << theta << ", k = " << k);
        CHECK(sum_matches(terms, std::pow(theta, k + 1) / (k + 1)));
      }
    }
  }
}

TEST_CASE("integrator: Vern98 converges with order 9, its embedded solution with order 8",
          "[dynamics][integrator]") {
  // Global error C h^p: halving h divides it by 2^p. The smallest step's errors (2e-13,
  // 1.4e-13) stay 30x above the rounding floor (~6e-15 at h = 0.1 over 64 s); the ratios
  // approach 2^p from above (9.7, 9.3 for the 9th-order solution; 8.3, 7.9 for the 8th).
  const double t_end = 64.0;
  const double e1 = vern98_fixed_step_error(0.8, t_end, false),
               e2 = vern98_fixed_step_error(0.4, t_end, false),
               e3 = vern98_fixed_step_error(0.2, t_end, false);
  INFO("9th-order errors " << e1 << " " << e2 << " " << e3);
  CHECK_NEAR(std::log2(e2 / e3), 9.0, 0.5);
  CHECK(std::log2(e1 / e2) > 8.5);
  const double m1 = vern98_fixed_step_error(0.4, t_end, true),
               m2 = vern98_fixed_step_error(0.2, t_end, true),
               m3 = vern98_fixed_step_error(0.1, t_end, true);
  INFO("8th-order errors " << m1 << " " << m2 << " " << m3);
  CHECK_NEAR(std::log2(m2 / m3), 8.0, 0.5);
  CHECK(std::log2(m1 / m2) > 7.5);
  CHECK(m2 > 10 * e3);  // the estimate is the difference: it must see the 8th-order error
}

TEST_CASE("integrator: Vern98 dense output is 8th-order accurate inside a step",
          "[dynamics][integrator]") {
  // One step from 0 to h; local interpolation error O(h^9): ratio 2^9 on halving h.
  const auto interp_error = [](double h) {
    IntegratorOptions opt;
    opt.initial_step = h;
    opt.max_step = h;
    opt.rtol = 1.0;  // accept the step whatever its error: we test the interpolant
    opt.atol = 1.0;
    Vern98<2> integ(opt);
    Oscillator sys;
    Vec2 y = exact(0.0);
    double err = 0.0, end_gap = 0.0;
    integ.integrate(sys, 0.0, h, y, [&](const auto& s) {
      for (double f : {0.2, 0.5, 0.7}) {
        const double t = s.t0() + f * h;
        err = std::max(err, (s.state(t) - exact(t)).norm());
        CHECK_NEAR(s.component(0, t), s.state(t)[0], 4 * kEps);
      }
      end_gap = (s.state(s.t1()) - s.y1()).norm();
      // f0, 15 stages, f(y1), 4 interpolant stages (no HINIT: initial_step is given).
      CHECK(integ.stats().rhs_evaluations == 1 + 15 + 1 + 4);
    });
    // b_i(1) = b_i up to the rounding of the interpolant's O(1e4) coefficients.
    CHECK(end_gap <= 1e-11 * h);
    return err;
  };
  const double e1 = interp_error(0.8), e2 = interp_error(0.4);
  INFO("errors " << e1 << " " << e2);
  CHECK(std::log2(e1 / e2) > 8.0);
}

TEST_CASE("integrator: Vern98 adaptive error follows the tolerance and lands on the end",
          "[dynamics][integrator]") {
  double previous = 1.0;
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    IntegratorOptions opt;
    opt.rtol = tol;
    opt.atol = tol;
    Vern98<2> integ(opt);
    Oscillator sys;
    Vec2 y = exact(0.0);
    double t_last = 0.0;
    REQUIRE(integ.integrate(sys, 0.0, 20.0, y, [&](const auto& s) { t_last = s.t1(); }) ==
            IntegrationStatus::kSuccess);
    CHECK(t_last == 20.0);
    CHECK(integ.t_reached() == 20.0);
    const double err = (y - exact(20.0)).norm();
    CHECK(err <= 1e3 * tol);
    CHECK(err < previous);
    previous = err;
  }
}

TEST_CASE("integrator: Vern98 failures are statuses with the time reached",
          "[dynamics][integrator]") {
  using Vec1 = Eigen::Matrix<double, 1, 1>;
  SECTION("blow-up y' = y^2 from y(0) = 1 (singular at t = 1)") {
    Vern98<1> integ(IntegratorOptions{});
    auto sys = [](double, const Vec1& y, Vec1& dy) { dy[0] = y[0] * y[0]; };
    Vec1 y(1.0);
    CHECK(integ.integrate(sys, 0.0, 2.0, y) == IntegrationStatus::kStepSizeUnderflow);
    CHECK_NEAR(integ.t_reached(), 1.0, 1e-6);
  }
  SECTION("too many steps") {
    IntegratorOptions opt;
    opt.max_steps = 5;
    Vern98<2> integ(opt);
    Oscillator sys;
    Vec2 y = exact(0.0);
    CHECK(integ.integrate(sys, 0.0, 100.0, y) == IntegrationStatus::kTooManySteps);
    CHECK(integ.t_reached() < 100.0);
  }
  SECTION("non-finite right-hand side") {
    Vern98<1> integ(IntegratorOptions{});
    auto sys = [](double t, const Vec1&, Vec1& dy) { dy[0] = t < 0.5 ? 1.0 : std::nan(""); };
    Vec1 y(0.0);
    CHECK(integ.integrate(sys, 0.0, 1.0, y) == IntegrationStatus::kNonFiniteState);
    CHECK(integ.t_reached() <= 0.5);
    CHECK(std::isfinite(y[0]));
  }
}

TEST_CASE("integrator: method selects the flight's pair and is validated",
          "[dynamics][integrator]") {
  IntegratorOptions o;
  CHECK(o.method == IntegrationMethod::kDop853);  // the default stays DOP853
  CHECK(to_string(IntegrationMethod::kVern98) == "vern98");
  o.method = static_cast<IntegrationMethod>(7);
  CHECK_THAT(invalid_argument_message([&] { o.validate(); }),
             Contains("integrator.method = 7: expected dop853 or vern98"));
  CHECK_THAT(invalid_argument_message([&] { Vern98<2>{o}; }), Contains("integrator.method"));
  FlightOptions f;
  f.integrator.method = static_cast<IntegrationMethod>(-1);
  CHECK_THAT(invalid_argument_message([&] { f.validate(); }), Contains("integrator.method = -1"));

  // The nominal paper flight with Verner's pair agrees with DOP853's converged R within
  // the 1e-6 deg contract (spec §4) at the default tolerance.
  const PlantParams plant;
  const ControllerParams ctrl;
  const Reference ref = Reference::paper_step();
  FlightOptions tight, vern;
  tight.integrator.rtol = tight.integrator.atol = 1e-12;
  vern.integrator.method = IntegrationMethod::kVern98;
  const FlightResult r_ref = simulate_flight(plant, ctrl, ref, tight);
  const FlightResult r_vern = simulate_flight(plant, ctrl, ref, vern);
  REQUIRE(r_vern.status == IntegrationStatus::kSuccess);
  constexpr double kContract = 1e-6;  // [deg]
  CHECK(std::abs(r_vern.range_alpha_deg - r_ref.range_alpha_deg) <= kContract);
  CHECK(std::abs(r_vern.range_beta_deg - r_ref.range_beta_deg) <= kContract);
}
