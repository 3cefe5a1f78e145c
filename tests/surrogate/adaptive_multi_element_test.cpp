#include "surrogate/adaptive_multi_element.hpp"

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

#include "surrogate/index_set.hpp"
#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

namespace {

const OrthonormalFamily kLeg = OrthonormalFamily::legendre();
const OrthonormalFamily kHerm = OrthonormalFamily::hermite();

GermBox box(std::vector<double> lo, std::vector<double> hi) {
  GermBox b;
  b.lower = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  b.upper = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
  return b;
}

// Deterministic O(1) coefficients, different per element (no RNG needed).
ChaosExpansion element(const std::vector<OrthonormalFamily>& fam, unsigned degree, int seed) {
  PolynomialBasis basis(fam, MultiIndexSet::total_degree(fam.size(), degree));
  Eigen::VectorXd c(static_cast<Eigen::Index>(basis.size()));
  for (Eigen::Index j = 0; j < c.size(); ++j) c(j) = std::sin(1.7 * (j + 1) + 0.9 * seed);
  return ChaosExpansion(std::move(basis), c);
}

// The statistics below are sums of at most a few thousand products of O(1)
// numbers (coefficients and polynomial values of size <= ~10), each with a
// relative rounding of a few eps: 4096 eps covers them with room to spare.
constexpr double kSumTol = 4096 * kEps;

// A kinked model with a kink on the dyadic face x = 0.5 (reached by two bisections):
// quadratic pieces, so a degree-3 expansion on each side is exact.
constexpr double kFace = 0.5;
double kinked(double x, double y) { return std::abs(x - kFace) * (1.0 + y) + y * y; }

GermBatchModel batch_of(double (*f)(double, double), std::atomic<long>* calls = nullptr) {
  return [f, calls](const Eigen::MatrixXd& z) {
    if (calls) *calls += z.rows();
    Eigen::MatrixXd y(z.rows(), 2);
    for (Eigen::Index r = 0; r < z.rows(); ++r) {
      y(r, 0) = f(z(r, 0), z(r, 1));
      y(r, 1) = 2.0 * z(r, 1) + z(r, 0) * z(r, 0) * z(r, 1);  // a cubic: exact everywhere
    }
    return y;
  };
}

// Closed variances of a function by a composite Gauss rule broken at `edges` on each
// Legendre axis (and `hermite_points` Gauss-Hermite points on a Hermite axis): exact for
// piecewise polynomials broken there, and computed from point values only.
std::vector<double> brute_force(const PiecewiseExpansion& e,
                                const std::vector<std::vector<double>>& edges, unsigned points) {
  std::vector<Rule1D> axes;
  for (std::size_t i = 0; i < e.dimension(); ++i) {
    axes.push_back(e.families()[i].kind() == OrthonormalFamily::Kind::kLegendre
                       ? composite_gauss_legendre(edges[i], points)
                       : e.families()[i].gauss(points));
  }
  const TensorRule rule(std::move(axes));
  return rule.closed_variances(e.evaluate_rows(rule.nodes()));
}

void check_indices(const SensitivitySummary& s) {
  CHECK_NEAR(s.shapley.sum(), 1.0, kSumTol);
  for (Eigen::Index i = 0; i < s.shapley.size(); ++i) {
    CHECK(s.first(i) <= s.shapley(i) + kSumTol);
    CHECK(s.shapley(i) <= s.total(i) + kSumTol);
    CHECK(s.first(i) >= -kSumTol);
  }
}

}  // namespace

TEST_CASE("closed variances of a 2-D box partition match a brute-force composite rule") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  // Four boxes whose edges do not line up: the refinement has 3 x 3 cells.
  const std::vector<GermBox> boxes{box({-1, -1}, {0, 1}), box({0, -1}, {1, 0.5}),
                                   box({0, 0.5}, {0.5, 1}), box({0.5, 0.5}, {1, 1})};
  std::vector<ChaosExpansion> el;
  for (int k = 0; k < 4; ++k) el.push_back(element(fam, 3, k));
  const PiecewiseExpansion e(boxes, el);
  const std::vector<double> closed = e.closed_variances();
  // Degree 3 pieces: g_u^2 has degree 6, so 4 Gauss points per panel are exact.
  const std::vector<std::vector<double>> edges{{-1, 0, 0.5, 1}, {-1, 0.5, 1}};
  const std::vector<double> ref = brute_force(e, edges, 4);
  const std::vector<double> finer = brute_force(e, {{-1, -0.5, 0, 0.25, 0.5, 1}, {-1, 0, 0.5, 1}}, 5);
  for (std::uint32_t u = 1; u < 4; ++u) {
    CHECK_NEAR(closed[u], ref[u], kSumTol * ref[3]);
    CHECK_NEAR(finer[u], ref[u], kSumTol * ref[3]);
  }
  CHECK_NEAR(e.variance(), ref[3], kSumTol * ref[3]);
  double p = 0.0;
  for (std::size_t k = 0; k < e.size(); ++k) p += e.probability(k);
  CHECK_NEAR(p, 1.0, 8 * kEps);
  check_indices(e.sensitivity());
  CHECK(e.element_of(Eigen::Vector2d(0.75, 0.75)) == 3);
  CHECK(e.element_of(Eigen::Vector2d(0.0, 0.0)) == 0);  // on a face: lower-numbered box
}

TEST_CASE("closed variances of a 3-D partition with an unsplit Hermite input are exact") {
  const std::vector<OrthonormalFamily> fam{kLeg, kLeg, kHerm};
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<GermBox> boxes{box({-1, -1, -inf}, {0, 1, inf}),
                                   box({0, -1, -inf}, {1, -0.5, inf}),
                                   box({0, -0.5, -inf}, {1, 1, inf})};
  std::vector<ChaosExpansion> el;
  for (int k = 0; k < 3; ++k) el.push_back(element(fam, 3, k + 10));
  const PiecewiseExpansion e(boxes, el);
  const std::vector<double> closed = e.closed_variances();
  const std::vector<double> ref = brute_force(e, {{-1, 0, 1}, {-1, -0.5, 1}, {}}, 4);
  for (std::uint32_t u = 1; u < 8; ++u) CHECK_NEAR(closed[u], ref[u], kSumTol * ref[7]);
  check_indices(e.sensitivity());
  // A box that cuts the Hermite input is refused.
  std::vector<GermBox> bad = boxes;
  bad[0].upper(2) = 0.0;
  CHECK_THROWS_AS(PiecewiseExpansion(bad, el), std::invalid_argument);
}

TEST_CASE("on a one-input split the box formulas agree with MultiElementExpansion") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  const std::vector<double> edges{-1.0, -0.25, 0.6, 1.0};
  std::vector<ChaosExpansion> el;
  std::vector<GermBox> boxes;
  for (int k = 0; k < 3; ++k) {
    el.push_back(element(fam, 4, k + 3));
    boxes.push_back(box({-1, edges[k]}, {1, edges[k + 1]}));
  }
  const MultiElementExpansion old(1, edges, el);
  const PiecewiseExpansion e(boxes, el);
  for (std::uint32_t u = 1; u < 4; ++u) {
    CHECK_NEAR(e.closed_variance(u), old.closed_variance(u), kSumTol * old.variance());
  }
  CHECK_NEAR(e.mean(), old.mean(), kSumTol);
}

TEST_CASE("boxes that overlap or leave a gap are refused") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  std::vector<ChaosExpansion> el{element(fam, 1, 0), element(fam, 1, 1)};
  CHECK_THROWS_AS(PiecewiseExpansion({box({-1, -1}, {0.1, 1}), box({0, -1}, {1, 1})}, el),
                  std::invalid_argument);
  CHECK_THROWS_AS(PiecewiseExpansion({box({-1, -1}, {-0.1, 1}), box({0, -1}, {1, 1})}, el),
                  std::invalid_argument);
  CHECK_THROWS_AS(PiecewiseExpansion({box({-1, -1}, {0, 1})}, el), std::invalid_argument);
}

TEST_CASE("adaptation reproduces a piecewise polynomial with a kink on a dyadic face exactly") {
  AdaptiveMultiElementOptions o;
  o.degree = 3;
  o.max_flights = 200;
  // Exact pieces leave rounding only: residuals ~1e-15, so the relative MSE is ~1e-29.
  o.tolerance = 1e-20;
  // The LOO: the decay indicator would keep flagging the exact cubic second output,
  // whose degree-3 coefficients are not an error.
  o.element.indicator = ErrorIndicator::kLoo;
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  std::atomic<long> calls{0};
  const auto r = adapt_multi_element(fam, batch_of(&kinked, &calls), o);
  REQUIRE(r.ok());
  CHECK(r.status == AdaptiveStatus::kToleranceMet);
  CHECK(static_cast<std::size_t>(calls.load()) == r.flights);
  // Every element lies on one side of the kink, and some element has the face as an edge.
  bool face = false;
  for (const auto& el : r.elements) {
    CHECK((el.germ.upper(0) <= kFace || el.germ.lower(0) >= kFace));
    face = face || el.germ.upper(0) == kFace;
  }
  CHECK(face);
  // Exact moments from a composite rule broken at the face (exact for these pieces).
  const TensorRule rule({composite_gauss_legendre({-1.0, kFace, 1.0}, 3), kLeg.gauss(3)});
  const Eigen::MatrixXd x = rule.nodes();
  Eigen::VectorXd v(x.rows());
  for (Eigen::Index k = 0; k < x.rows(); ++k) v(k) = kinked(x(k, 0), x(k, 1));
  const auto exact = rule.statistics(v);
  const auto& s = r.fit.outputs[0].statistics;
  // Least squares on ~15-node designs with condition ~10-100 loses two digits more.
  const double fit_tol = 100 * kSumTol;
  CHECK_NEAR(s.mean, exact.mean, fit_tol);
  CHECK_NEAR(s.variance, exact.variance, fit_tol);
  for (Eigen::Index i = 0; i < 2; ++i) {
    CHECK_NEAR(s.first(i), exact.first(i), fit_tol);
    CHECK_NEAR(s.total(i), exact.total(i), fit_tol);
    CHECK_NEAR(s.shapley(i), exact.shapley(i), fit_tol);
  }
  check_indices(s);
  for (double px : {-0.9, 0.2, 0.49, 0.51, 0.95}) {
    CHECK_NEAR(r.fit.expansions[0].evaluate(Eigen::Vector2d(px, 0.3)), kinked(px, 0.3), fit_tol);
  }
  // The refit of the fixed design on the same values is the result's fit; the mean is
  // linear in the values with the design's weights.
  const PartitionFit again = r.design->fit(r.values);
  CHECK(again.outputs[0].statistics.mean == s.mean);
  CHECK_NEAR(r.design->mean_weights().dot(r.values.col(0)), s.mean, fit_tol);
  CHECK_NEAR(r.design->mean_weights().sum(), 1.0, fit_tol);
}

TEST_CASE("the flight budget is never exceeded and every run is counted") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  auto sharp = +[](double x, double y) { return std::abs(x - 0.3) + std::abs(y + 0.1137); };
  for (std::size_t budget : {15u, 23u, 40u, 57u, 100u}) {
    AdaptiveMultiElementOptions o;
    o.degree = 3;
    o.oversampling = 1.5;  // 15 nodes per element
    o.max_flights = budget;
    o.tolerance = 0.0;  // never met: only the budget stops
    std::atomic<long> calls{0};
    const auto r = adapt_multi_element(fam, batch_of(sharp, &calls), o);
    INFO("budget " << budget);
    REQUIRE(r.ok());
    CHECK(r.status == AdaptiveStatus::kBudgetReached);
    CHECK(r.flights <= budget);
    CHECK(static_cast<std::size_t>(calls.load()) == r.flights);
    CHECK(static_cast<std::size_t>(r.design->nodes().rows()) == r.flights);
    for (std::size_t h = 1; h < r.history.size(); ++h) {
      CHECK(r.history[h].flights > r.history[h - 1].flights);
      CHECK(r.history[h].elements == r.history[h - 1].elements + 1);
    }
  }
  AdaptiveMultiElementOptions o;
  o.degree = 3;
  o.oversampling = 1.5;
  o.max_flights = 14;  // below the first element's ceil(1.5 * 10) = 15 nodes
  CHECK_THROWS_AS(adapt_multi_element(fam, batch_of(sharp), o), std::invalid_argument);
}

TEST_CASE("splits reuse the parent's nodes: children fly only their top-up") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  AdaptiveMultiElementOptions o;
  o.degree = 3;
  o.oversampling = 1.5;  // 15 nodes per element
  o.max_flights = 1000;
  o.max_elements = 2;
  const auto r = adapt_multi_element(fam, batch_of(&kinked), o);
  REQUIRE(r.elements.size() == 2);
  // Without reuse two children of 15 nodes would cost 30 more than the root's 15.
  CHECK(r.flights < 15 + 30);
  for (const auto& el : r.elements) CHECK(el.nodes >= 15);
  CHECK(r.status == AdaptiveStatus::kMaxElements);
}

TEST_CASE("adaptation is deterministic and independent of the thread count") {
  const gsashape::uq::JointDistribution inputs(
      {"m", "L"}, {gsashape::uq::Distribution::uniform(0.2, 1.0),
                   gsashape::uq::Distribution::uniform(0.2, 1.8)});
  const gsashape::uq::Model model = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return Eigen::Vector2d(std::abs(x(1) - 0.5) * x(0), std::sin(3 * x(1)) + x(0) * x(0));
  };
  AdaptiveMultiElementOptions o;
  o.degree = 4;
  o.max_flights = 80;
  gsashape::uq::BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = adapt_multi_element(model, inputs, o, one);
  const auto b = adapt_multi_element(model, inputs, o, two);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a.design->nodes() == b.design->nodes());
  CHECK(a.values == b.values);
  for (std::size_t j = 0; j < 2; ++j) {
    CHECK(a.fit.outputs[j].statistics.mean == b.fit.outputs[j].statistics.mean);
    CHECK(a.fit.outputs[j].statistics.shapley == b.fit.outputs[j].statistics.shapley);
  }
  // Physical bounds follow the marginals.
  for (const auto& el : a.elements) {
    CHECK(el.physical_lower(1) >= 0.2 - kSumTol);
    CHECK(el.physical_upper(1) <= 1.8 + kSumTol);
  }
}

TEST_CASE("inputs with a non-uniform germ are never split") {
  const std::vector<OrthonormalFamily> fam{kLeg, kHerm};
  // The kink is in the Hermite input: only the Legendre one may be cut.
  const GermBatchModel model = [](const Eigen::MatrixXd& z) {
    Eigen::MatrixXd y(z.rows(), 1);
    for (Eigen::Index r = 0; r < z.rows(); ++r) y(r, 0) = std::abs(z(r, 1)) + z(r, 0);
    return y;
  };
  AdaptiveMultiElementOptions o;
  o.degree = 3;
  o.max_flights = 60;
  const auto r = adapt_multi_element(fam, model, o);
  REQUIRE(r.ok());
  for (const auto& el : r.elements) {
    CHECK(std::isinf(el.germ.lower(1)));
    CHECK(std::isinf(el.germ.upper(1)));
  }
  o.splittable = {true, true};
  CHECK_THROWS_AS(adapt_multi_element(fam, model, o), std::invalid_argument);
  o.splittable = {false, false};
  const auto none = adapt_multi_element(fam, model, o);
  CHECK(none.status == AdaptiveStatus::kNoSplittableElement);
  CHECK(none.elements.size() == 1);
}

TEST_CASE("a failing model ends the adaptation with a status, keeping the last partition") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  int batches = 0;
  const GermBatchModel model = [&](const Eigen::MatrixXd& z) {
    if (++batches == 2) throw std::runtime_error("flight 3 diverged");
    return batch_of(&kinked)(z);
  };
  AdaptiveMultiElementOptions o;
  o.degree = 3;
  const auto r = adapt_multi_element(fam, model, o);
  CHECK(r.status == AdaptiveStatus::kModelFailed);
  CHECK(r.message.find("flight 3 diverged") != std::string::npos);
  REQUIRE(r.design.has_value());
  CHECK(r.elements.size() == 1);
  CHECK(r.flights > static_cast<std::size_t>(r.design->nodes().rows()));
  CHECK_FALSE(r.ok());
}

TEST_CASE("hp-refinement raises the degree of a smooth model instead of splitting it") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  const GermBatchModel model = [](const Eigen::MatrixXd& z) {
    Eigen::MatrixXd y(z.rows(), 1);
    for (Eigen::Index r = 0; r < z.rows(); ++r) {
      y(r, 0) = std::exp(0.7 * z(r, 0)) * std::cos(z(r, 1));
    }
    return y;
  };
  AdaptiveMultiElementOptions o;
  o.degree = 2;
  o.max_degree = 10;
  o.max_flights = 300;
  // Analytic: the LOO falls by orders of magnitude per degree, so degree beats splits;
  // 1e-12 relative MSE needs degree ~9-10 (Legendre coefficients of e^0.7x, cos y).
  o.tolerance = 1e-12;
  const auto h = adapt_multi_element(fam, model, o);
  REQUIRE(h.ok());
  CHECK(h.status == AdaptiveStatus::kToleranceMet);
  // At degree 2 on 12 nodes the LOO is too coarse to call it smooth, so the root may be
  // split once; after that only degrees rise (to 8 here, from 2).
  CHECK(h.elements.size() <= 2);
  for (const auto& el : h.elements) CHECK(el.degree >= o.degree + 4);
  bool raised = false;
  for (const auto& step : h.history) raised = raised || step.degree_raised;
  CHECK(raised);
  // The exact mean: E e^0.7x = sinh(0.7) / 0.7, E cos y = sin(1).
  const double mean = std::sinh(0.7) / 0.7 * std::sin(1.0);
  CHECK_NEAR(h.fit.outputs[0].statistics.mean, mean, 1e-6 * mean);
}

TEST_CASE("adaptive options are validated, naming the field") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  auto throws_naming = [&](AdaptiveMultiElementOptions o, const std::string& field) {
    try {
      o.validate(fam);
      FAIL("no throw for " << field);
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find(field) == 0);
    }
  };
  AdaptiveMultiElementOptions o;
  CHECK_NOTHROW(o.validate(fam));
  auto v = o;
  v.max_flights = 0;
  throws_naming(v, "max_flights");
  v = o;
  v.tolerance = std::nan("");
  throws_naming(v, "tolerance");
  v = o;
  v.oversampling = 1.0;
  throws_naming(v, "oversampling");
  v = o;
  v.max_elements = 0;
  throws_naming(v, "max_elements");
  v = o;
  v.min_width = 0.0;
  throws_naming(v, "min_width");
  v = o;
  v.splittable = {true};
  throws_naming(v, "splittable");
  v = o;
  v.candidates_per_input = 3;
  throws_naming(v, "candidates_per_input");
  v = o;
  v.max_candidates = 0;
  throws_naming(v, "max_candidates");
  v = o;
  v.degree = 4;
  v.max_degree = 3;
  throws_naming(v, "max_degree");
  v = o;
  v.p_gain = 0.0;
  throws_naming(v, "p_gain");
  CHECK_THROWS_AS(o.validate({}), std::invalid_argument);
  CHECK_THROWS_AS(error_indicator_from_string("l2"), std::invalid_argument);
  CHECK(error_indicator_from_string(to_string(ErrorIndicator::kDecay)) == ErrorIndicator::kDecay);
  CHECK(to_string(AdaptiveStatus::kBudgetReached) == "budget_reached");
}

TEST_CASE("a partition design refits new values linearly and checks its inputs") {
  const std::vector<OrthonormalFamily> fam(2, kLeg);
  AdaptiveMultiElementOptions o;
  o.degree = 3;
  o.max_flights = 60;
  const auto r = adapt_multi_element(fam, batch_of(&kinked), o);
  REQUIRE(r.ok());
  const PartitionDesign& d = *r.design;
  const Eigen::VectorXd y1 = r.values.col(0), y2 = r.values.col(1);
  Eigen::MatrixXd both(y1.rows(), 1);
  both.col(0) = 2.0 * y1 - 3.0 * y2;
  const double m = d.fit(both).outputs[0].statistics.mean;
  const double m1 = r.fit.outputs[0].statistics.mean, m2 = r.fit.outputs[1].statistics.mean;
  CHECK_NEAR(m, 2.0 * m1 - 3.0 * m2, kSumTol * (std::abs(m1) + std::abs(m2)));
  CHECK_NEAR(d.mean_weights().dot(y2), m2, kSumTol * (1.0 + std::abs(m2)));
  CHECK_THROWS_AS(d.fit(Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument);
  Eigen::MatrixXd bad = r.values;
  bad(0, 0) = std::nan("");
  CHECK_THROWS_AS(d.fit(bad), std::invalid_argument);
  // Too few nodes for the terms is refused, naming "runs".
  CHECK_THROWS_AS(PartitionDesign(fam, {full_box(fam)}, Eigen::MatrixXd::Zero(5, 2), 3),
                  std::invalid_argument);
}
