// The design estimators on models with closed-form statistics.
#include "shaping/design/estimator.hpp"

#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "test_support.hpp"

namespace gs = gsashape::design;
namespace uq = gsashape::uq;
using gsashape::dynamics::Shaper;

namespace {

// Y = c1 m + c2 L + c3 m L with c depending on the shaper, m ~ U(0.2, 1),
// L ~ U(0.2, 1.8). With dm = m - E m, dL = L - E L:
//   Y - E Y = (c1 + c3 E L) dm + (c2 + c3 E m) dL + c3 dm dL,
// so V_m = (c1 + c3 E L)^2 v_m, V_L = (c2 + c3 E m)^2 v_L, V_mL = c3^2 v_m v_L.
struct Bilinear {
  double c1, c2, c3;
  static constexpr double m_lo = 0.2, m_hi = 1.0, l_lo = 0.2, l_hi = 1.8;
  static double em() { return 0.5 * (m_lo + m_hi); }
  static double el() { return 0.5 * (l_lo + l_hi); }
  static double vm() { return (m_hi - m_lo) * (m_hi - m_lo) / 12.0; }
  static double vl() { return (l_hi - l_lo) * (l_hi - l_lo) / 12.0; }
  double mean() const { return c1 * em() + c2 * el() + c3 * em() * el(); }
  double v_m() const { return std::pow(c1 + c3 * el(), 2) * vm(); }
  double v_l() const { return std::pow(c2 + c3 * em(), 2) * vl(); }
  double v_ml() const { return c3 * c3 * vm() * vl(); }
  double var() const { return v_m() + v_l() + v_ml(); }
  double shapley_m() const { return (v_m() + 0.5 * v_ml()) / var(); }
  double shapley_l() const { return (v_l() + 0.5 * v_ml()) / var(); }
};

Bilinear coefficients(const Shaper& s) {
  const double a0 = s.amplitudes()[0];
  return {1.0 + a0, 2.0 - a0, 0.5 + s.duration()};
}

gs::ShapedModel bilinear_model() {
  return [](const Shaper& s, const Eigen::Ref<const Eigen::VectorXd>& x) {
    const Bilinear b = coefficients(s);
    Eigen::VectorXd y(2);
    y(0) = b.c1 * x(0) + b.c2 * x(1) + b.c3 * x(0) * x(1);
    y(1) = -y(0);
    return y;
  };
}

uq::JointDistribution paper_inputs() {
  return uq::JointDistribution({"mass", "length"},
                               {uq::Distribution::uniform(Bilinear::m_lo, Bilinear::m_hi),
                                uq::Distribution::uniform(Bilinear::l_lo, Bilinear::l_hi)});
}

Shaper two_impulses() { return {{0.0, 0.8}, {0.4, 0.6}}; }

}  // namespace

TEST_CASE("PCE estimator is exact on a bilinear model", "[shaping][design_estimator]") {
  gs::PceEstimatorOptions o;
  o.nodes = 3;  // degree 2 >= the model's total degree 2
  o.batch.threads = 2;
  const gs::PceEstimator pce(bilinear_model(), paper_inputs(), o);
  CHECK(pce.flights_per_estimate() == 9);
  const auto s = two_impulses();
  const auto e = pce.estimate(s);
  REQUIRE(e.ok());
  const Bilinear b = coefficients(s);
  // Gauss projection of a polynomial inside the exactness degree: only
  // rounding in the 9-node sums remains.
  const double tol = 1e3 * gsashape::test::kEps * std::abs(b.mean());
  CHECK_NEAR(e.outputs[0].mean, b.mean(), tol);
  CHECK_NEAR(e.outputs[1].mean, -b.mean(), tol);
  CHECK_NEAR(e.outputs[0].std, std::sqrt(b.var()), tol);
  CHECK_NEAR(e.outputs[0].sobol_first[0], b.v_m() / b.var(), 1e-12);
  CHECK_NEAR(e.outputs[0].sobol_total[1], (b.v_l() + b.v_ml()) / b.var(), 1e-12);
  CHECK_NEAR(e.outputs[0].shapley[0], b.shapley_m(), 1e-12);
  CHECK_NEAR(e.outputs[0].shapley[1], b.shapley_l(), 1e-12);
  CHECK_NEAR(e.outputs[0].shapley[0] + e.outputs[0].shapley[1], 1.0, 1e-12);
}

TEST_CASE("PCE estimate_many equals one estimate per shaper", "[shaping][design_estimator]") {
  gs::PceEstimatorOptions o;
  o.nodes = 4;
  const gs::PceEstimator pce(bilinear_model(), paper_inputs(), o);
  const Shaper a = two_impulses(), b{{0.0, 1.0, 2.0}, {0.25, 0.5, 0.25}};
  const auto many = pce.estimate_many({a, b});
  REQUIRE(many.size() == 2);
  CHECK(many[1].outputs[0].mean == pce.estimate(b).outputs[0].mean);  // bit-identical
  CHECK(many[0].outputs[0].shapley[1] == pce.estimate(a).outputs[0].shapley[1]);
}

TEST_CASE("PCE regression on a Sobol' design is exact for a polynomial", "[shaping][design_estimator]") {
  gs::PceEstimatorOptions o;
  o.nodes = 0;
  o.samples = 32;
  o.degree = 2;
  const gs::PceEstimator pce(bilinear_model(), paper_inputs(), o);
  const auto s = two_impulses();
  const auto e = pce.estimate(s);
  REQUIRE(e.ok());
  const Bilinear b = coefficients(s);
  // Least squares reproduces a polynomial in its span up to the QR's rounding.
  CHECK_NEAR(e.outputs[0].mean, b.mean(), 1e-10);
  CHECK_NEAR(e.outputs[0].shapley[1], b.shapley_l(), 1e-10);
}

TEST_CASE("MC estimator brackets the exact statistics", "[shaping][design_estimator]") {
  uq::SensitivityOptions so;
  so.samples = 4000;
  so.seed = 7;
  const gs::McEstimator mc(bilinear_model(), paper_inputs(), so);
  CHECK(mc.flights_per_estimate() == 16000);
  const auto s = two_impulses();
  const auto e = mc.estimate(s);
  REQUIRE(e.ok());
  const Bilinear b = coefficients(s);
  const auto& o = e.outputs[0];
  REQUIRE(o.mean_ci);
  CHECK(o.mean_ci->contains(b.mean()));
  CHECK(o.shapley_ci[0].contains(b.shapley_m()));
  CHECK(o.shapley_ci[1].contains(b.shapley_l()));
}

TEST_CASE("failed flights are reported, not hidden", "[shaping][design_estimator]") {
  const gs::ShapedModel failing =
      [](const Shaper&, const Eigen::Ref<const Eigen::VectorXd>& x) -> Eigen::VectorXd {
    if (x(1) < 0.5) throw std::runtime_error("step-size underflow at t = 1.2 s");
    return Eigen::VectorXd::Constant(2, x(0));
  };
  gs::PceEstimatorOptions o;
  o.nodes = 3;
  const gs::PceEstimator pce(failing, paper_inputs(), o);
  const auto e = pce.estimate(two_impulses());
  CHECK_FALSE(e.ok());
  CHECK(e.failures.size() == 3);  // the 3 nodes with the smallest L
  CHECK(e.message.find("underflow") != std::string::npos);
}

TEST_CASE("statistic_value picks the right entry and rejects missing ones", "[shaping][design_estimator]") {
  gs::PceEstimatorOptions o;
  o.nodes = 3;
  o.quantiles = {0.9};
  const gs::PceEstimator pce(bilinear_model(), paper_inputs(), o);
  const auto e = pce.estimate(two_impulses());
  using K = gs::StatisticRef::Kind;
  CHECK(gs::statistic_value(e, {K::kShapley, 0, 1}) == e.outputs[0].shapley[1]);
  CHECK(gs::statistic_value(e, {K::kVariance, 1, 0}) == Approx(e.outputs[1].std * e.outputs[1].std));
  const double q90 = gs::statistic_value(e, {K::kQuantile, 0, 0, 0.9});
  CHECK(q90 > e.outputs[0].mean);
  CHECK_THROWS_AS(gs::statistic_value(e, {K::kQuantile, 0, 0, 0.5}), std::invalid_argument);
  CHECK_THROWS_AS(gs::statistic_value(e, {K::kMean, 2, 0}), std::invalid_argument);
  CHECK_THROWS_AS(gs::statistic_value(e, {K::kShapley, 0, 2}), std::invalid_argument);
}

TEST_CASE("PCE estimator options are validated", "[shaping][design_estimator]") {
  gs::PceEstimatorOptions o;
  o.nodes = 1;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("pce.nodes"));
  o.nodes = 4;
  o.degree = 4;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("pce.degree"));
  o.degree = 0;
  o.quantiles = {1.5};
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("quantile"));
}

TEST_CASE("the quadrature estimator is exact for piecewise polynomials", "[shaping][design_estimator]") {
  // y = m^3 + L^2 + m L on m, L ~ U(0, 1). Every statistic integrates a
  // polynomial of degree <= 6 per input (y^2, E[y | m]^2), and composite
  // Gauss-Legendre with 4 points per panel is exact to degree 7: the rule's
  // statistics are the exact ones up to rounding.
  const gs::ShapedModel model = [](const Shaper&, const Eigen::Ref<const Eigen::VectorXd>& x) {
    return Eigen::VectorXd::Constant(1, x(0) * x(0) * x(0) + x(1) * x(1) + x(0) * x(1));
  };
  const uq::JointDistribution in({"mass", "length"},
                                 {uq::Distribution::uniform(0.0, 1.0), uq::Distribution::uniform(0.0, 1.0)});
  gs::QuadratureOptions qo;
  qo.panels = 3;
  qo.points = 4;
  const gs::QuadratureEstimator q(model, in, qo);
  CHECK(q.flights_per_estimate() == 144);
  const auto e = q.estimate({});
  REQUIRE(e.ok());
  // Exact moments by hand: E[y] = 1/4 + 1/3 + 1/4; E[y | m] = m^3 + 1/3 + m/2.
  const double mean = 0.25 + 1.0 / 3 + 0.25;
  const double var_m = 1.0 / 7 + 1.0 / 5 + 1.0 / 12 - 0.25;  // Var(m^3 + m/2)
  const double var_l = 1.0 / 5 + 1.0 / 4 + 1.0 / 12 - std::pow(7.0 / 12, 2);  // Var(L^2 + L/2)
  // E[y^2] term by term: m^6, L^4, m^2 L^2, 2 m^3 L^2, 2 m^4 L, 2 m L^3.
  const double ey2 = 1.0 / 7 + 1.0 / 5 + 1.0 / 9 + 1.0 / 6 + 1.0 / 5 + 1.0 / 4;
  const double var = ey2 - mean * mean;
  constexpr double kTol = 64 * gsashape::test::kEps;
  CHECK_NEAR(e.outputs[0].mean, mean, kTol);
  CHECK_NEAR(e.outputs[0].std * e.outputs[0].std, var, kTol);
  CHECK_NEAR(e.outputs[0].sobol_first[0], var_m / var, 1e-12);
  CHECK_NEAR(e.outputs[0].sobol_first[1], var_l / var, 1e-12);
  CHECK_NEAR(e.outputs[0].shapley[0] + e.outputs[0].shapley[1], 1.0, 1e-12);
  // One rule has no error estimate of its own: no interval, not a zero-width one.
  CHECK_FALSE(e.outputs[0].mean_ci);
  CHECK_FALSE(e.outputs[0].std_ci);
}

TEST_CASE("share_equally gives the remainder to the first elements", "[shaping][design_estimator]") {
  CHECK(gs::share_equally(10, 3) == std::vector<std::size_t>{4, 3, 3});
  CHECK(gs::share_equally(9, 3) == std::vector<std::size_t>{3, 3, 3});
  CHECK(gs::share_equally(1, 2) == std::vector<std::size_t>{1, 0});
}

TEST_CASE("fit_split_pce: the second stage keeps every first-stage flight and the fit is exact",
          "[shaping][design_estimator]") {
  // Bilinear: degree 2 in each element, which the degree-adaptive LARS finds
  // exactly; so the statistics are exact whatever the runs' shares.
  const auto s = two_impulses();
  const Bilinear b = coefficients(s);
  const auto model = bilinear_model();
  std::vector<Eigen::MatrixXd> flown;
  auto fly = [&](const Eigen::MatrixXd& x) {
    flown.push_back(x);
    Eigen::MatrixXd y(x.rows(), 2);
    for (Eigen::Index r = 0; r < x.rows(); ++r) y.row(r) = model(s, x.row(r).transpose()).transpose();
    return y;
  };
  gsashape::surrogate::SplitRegressionOptions o;
  o.split_input = 1;
  o.breaks = {0.5};
  o.fit.max_degree = 3;
  const gs::SplitPceFit one = gs::fit_split_pce(model, paper_inputs(), o, 40, 40, fly);
  CHECK(flown.size() == 1);
  CHECK(one.first_stage_runs == std::vector<std::size_t>{20, 20});
  CHECK(one.options.runs == one.first_stage_runs);
  flown.clear();
  const gs::SplitPceFit two = gs::fit_split_pce(model, paper_inputs(), o, 40, 100, fly);
  REQUIRE(two.estimate.ok());
  CHECK(two.first_stage_runs == std::vector<std::size_t>{20, 20});
  CHECK(two.options.runs[0] + two.options.runs[1] == 100);
  CHECK(two.estimate.flights == 100);
  // Flown: the first stage, then only the new points (60), never a first-stage point again.
  std::size_t rows = 0;
  for (const auto& x : flown) rows += static_cast<std::size_t>(x.rows());
  CHECK(rows == 100);
  // Exact: a degree-2 polynomial fitted on each element from >= 20 runs.
  constexpr double kTol = 1e4 * gsashape::test::kEps;  // least squares on ~50 runs, condition ~1e2
  CHECK_NEAR(two.estimate.outputs[0].mean, b.mean(), kTol);
  CHECK_NEAR(two.estimate.outputs[0].std, std::sqrt(b.var()), kTol);
  CHECK_THROWS_WITH(gs::fit_split_pce(model, paper_inputs(), o, 40, 39, fly),
                    "total = 39: expected >= first_stage = 40");
}
