#include "dynamics/lawson853.hpp"

#include <cmath>

#include "dynamics/flight.hpp"
#include "test_support.hpp"

using namespace gsashape::dynamics;

namespace {

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec2 = Eigen::Matrix<double, 2, 1>;

// A stiff linear filter with feedback, known solution: y0 = sin t, y2 = cos t (an
// oscillator), y1' = r (y2 − y1) filters y2 with lag, y1 = p(t) = (r² cos t + r sin t) /
// (r² + 1) from y1(0) = p(0); the oscillator feels y1 through 5 d + 3 d², d = y1 − p(t)
// (zero on the solution, a coupling of 5 1/s as the rate filter's D term in the flight).
struct StiffFilter {
  double r;
  double p(double t) const { return (r * r * std::cos(t) + r * std::sin(t)) / (r * r + 1); }
  void operator()(double t, const Vec3& y, Vec3& dy) const {
    const double d = y[1] - p(t);
    dy << y[2], r * (y[2] - y[1]), -y[0] + 5.0 * d + 3.0 * d * d;
  }
  Vec3 exact(double t) const { return Vec3(std::sin(t), p(t), std::cos(t)); }
};

FilterLinearPart<3> filter_of(double rate, int src) {
  FilterLinearPart<3> lin;
  lin.rate = rate;
  lin.count = 1;
  lin.dst[0] = 1;
  lin.src[0] = src;
  return lin;
}

// Global error at t = 2 of n fixed steps.
template <class Integ>
double global_error(Integ&& integ, const StiffFilter& sys, int n) {
  Vec3 y = sys.exact(0.0);
  const double h = 2.0 / n;
  for (int i = 0; i < n; ++i) y = integ.fixed_step(sys, i * h, y, h);
  return (y - sys.exact(2.0)).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("lawson853: order 8 where r h is small, DOP853 itself without a linear part",
          "[dynamics][integrator][lawson853]") {
  const StiffFilter mild{1.0};
  for (int src : {2, -1}) {  // the filter pair (y1 from y2), or only its diagonal −r y1
    const auto err = [&](int n) {
      return global_error(Lawson853<3>(IntegratorOptions{}, filter_of(mild.r, src)), mild, n);
    };
    const double e1 = err(4), e2 = err(8), e3 = err(16);  // r h = 0.5, 0.25, 0.125
    CHECK(std::log2(e1 / e2) > 7.3);
    CHECK(std::log2(e2 / e3) > 7.5);
  }
  // Measured at r = 100 (pair): order 6.8, 7.4, 7.7 from r h = 3.1 down to 0.39.
  const StiffFilter stiff{100.0};
  const auto err = [&](int n) {
    return global_error(Lawson853<3>(IntegratorOptions{}, filter_of(stiff.r, 2)), stiff, n);
  };
  const double e1 = err(128), e2 = err(256), e3 = err(512);  // r h = 1.56, 0.78, 0.39
  CHECK(std::log2(e1 / e2) > 7.0);
  CHECK(std::log2(e2 / e3) > 7.3);
  // Without a linear part it is DOP853, step for step.
  Dop853<3> plain(IntegratorOptions{});
  Lawson853<3> none(IntegratorOptions{});
  const Vec3 y0 = stiff.exact(0.0);
  CHECK((none.fixed_step(stiff, 0.0, y0, 0.01) - plain.fixed_step(stiff, 0.0, y0, 0.01))
            .cwiseAbs()
            .maxCoeff() <= 1e-15);
}

TEST_CASE("lawson853: stable far outside DOP853's interval, but not accurate there",
          "[dynamics][integrator][lawson853]") {
  // A pure filter x' = −x, x_f' = N (x − x_f), N = 1000 1/s, x_f(0) = 0, steps h N = 100
  // (DOP853's real stability interval is [−6.39, 0]).
  const double n = 1000.0, h = 0.1;
  auto sys = [n](double, const Vec2& y, Vec2& dy) { dy << -y[0], n * (y[0] - y[1]); };
  const auto exact = [n](double t) { return n / (n - 1) * (std::exp(-t) - std::exp(-n * t)); };
  const auto worst_filter_error = [&](auto&& integ) {
    Vec2 y(1.0, 0.0);
    double worst = 0;
    for (int i = 0; i < 20; ++i) {
      y = integ.fixed_step(sys, i * h, y, h);
      worst = std::max(worst, std::abs(y[1] - exact((i + 1) * h)));
    }
    return std::isfinite(worst) ? worst : 1e300;
  };
  FilterLinearPart<2> pair;
  pair.rate = n;
  pair.count = 1;
  pair.dst[0] = 1;
  pair.src[0] = 0;
  const double e_pair = worst_filter_error(Lawson853<2>(IntegratorOptions{}, pair));
  CHECK(worst_filter_error(Dop853<2>(IntegratorOptions{})) > 1e100);  // explodes
  // Bounded, but the lag x − x_f ≈ x / N (1e-3 here) is wrong by about 3x its size: the
  // integrating factor leaves the forcing e^{Nτ} x(τ) to DOP853's quadrature.
  CHECK(e_pair < 1e-2);
  CHECK(e_pair > 1e-3);

  // Where the filter also feeds back (the flight's D terms), r h = 3 already costs 6
  // orders of magnitude against DOP853 on the same steps (measured 2.3e-3 vs 1.5e-9).
  const StiffFilter stiff{100.0};
  const double e_lawson =
      global_error(Lawson853<3>(IntegratorOptions{}, filter_of(stiff.r, 2)), stiff, 64);
  const double e_dop853 = global_error(Dop853<3>(IntegratorOptions{}), stiff, 64);
  CHECK(e_lawson > 1e3 * e_dop853);
}

TEST_CASE("lawson853: the nominal flight within the contract, names and validation",
          "[dynamics][integrator][lawson853]") {
  CHECK(to_string(IntegrationMethod::kLawson853) == "lawson853");
  CHECK(to_string(IntegrationMethod::kLawson853Diagonal) == "lawson853-diagonal");
  IntegratorOptions o;
  o.method = IntegrationMethod::kLawson853Diagonal;
  CHECK_NOTHROW(o.validate());

  const PlantParams plant;
  const ControllerParams ctrl;
  const Reference ref = Reference::paper_step();
  FlightOptions tight, lawson;
  tight.integrator.rtol = tight.integrator.atol = 1e-12;
  lawson.integrator.method = IntegrationMethod::kLawson853;
  lawson.integrator.rtol = lawson.integrator.atol = 1e-9;  // measured |ΔR| 1.7e-7 deg
  const FlightResult r_ref = simulate_flight(plant, ctrl, ref, tight);
  const FlightResult r_law = simulate_flight(plant, ctrl, ref, lawson);
  REQUIRE(r_law.status == IntegrationStatus::kSuccess);
  constexpr double kContract = 1e-6;  // [deg]
  CHECK(std::abs(r_law.range_alpha_deg - r_ref.range_alpha_deg) <= kContract);
  CHECK(std::abs(r_law.range_beta_deg - r_ref.range_beta_deg) <= kContract);
  // The controller off: no filter dynamics, no linear part; same flight as DOP853.
  ControllerParams off;
  off.enabled = false;
  FlightOptions dop, law;
  dop.duration = law.duration = 2.0;
  law.integrator.method = IntegrationMethod::kLawson853;
  const FlightResult a = simulate_flight(plant, off, ref, dop),
                     b = simulate_flight(plant, off, ref, law);
  CHECK(a.steps == b.steps);
  CHECK(std::abs(a.range_alpha_deg - b.range_alpha_deg) <= 1e-12);
}
