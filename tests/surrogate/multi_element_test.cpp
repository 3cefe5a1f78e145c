#include "surrogate/multi_element.hpp"

#include <cmath>

#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

namespace {

// The kinked fixture f(x, y) = |x - 0.3| + y^2 on U(-1, 1)^2, with exact moments:
//   E|x - 0.3| = ((1.3)^2 + (0.7)^2) / 4 = 0.545,  E(x - 0.3)^2 = 1/3 + 0.09,
//   Var y^2 = 1/5 - 1/9 = 4/45, additive so V = V_x + V_y.
constexpr double kKink = 0.3;
double kinked(double x, double y) { return std::abs(x - kKink) + y * y; }
const double kMeanX = 0.545;
const double kVarX = 1.0 / 3 + 0.09 - 0.545 * 0.545;
const double kVarY = 4.0 / 45;
const double kMean = kMeanX + 1.0 / 3;

// A piecewise model with an interaction whose pieces are polynomials of degree <= 3:
//   g = y max(x - 0.3, 0) + x^2 [x < 0.3] + y.
double piecewise(double x, double y) {
  return y * std::max(x - kKink, 0.0) + (x < kKink ? x * x : 0.0) + y;
}

// Sums of a handful of O(1) terms of a tensor rule of ~100 nodes: 100 n eps is generous.
constexpr double kRuleTol = 1000 * kEps;

}  // namespace

TEST_CASE("composite Gauss-Legendre is exact for piecewise polynomials broken at an edge") {
  const Rule1D r = composite_gauss_legendre({-1.0, kKink, 1.0}, 2);
  CHECK(r.nodes.size() == 4);
  CHECK_NEAR(r.weights.sum(), 1.0, 4 * kEps);
  double m = 0.0;
  for (Eigen::Index k = 0; k < r.nodes.size(); ++k)
    m += r.weights(k) * std::abs(r.nodes(k) - kKink);
  CHECK_NEAR(m, kMeanX, 8 * kEps);
  CHECK_THROWS_AS(composite_gauss_legendre({-1.0, 0.5, 0.2, 1.0}, 2), std::invalid_argument);
  CHECK_THROWS_AS(composite_gauss_legendre({-0.9, 1.0}, 2), std::invalid_argument);
  CHECK_THROWS_AS(composite_gauss_legendre({-1.0, 1.0}, 0), std::invalid_argument);
}

TEST_CASE("a tensor rule gives the exact closed variances of the kinked fixture") {
  const TensorRule rule(
      {composite_gauss_legendre({-1.0, kKink, 1.0}, 2), OrthonormalFamily::legendre().gauss(3)});
  const Eigen::MatrixXd x = rule.nodes();
  CHECK(x.rows() == 12);
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index k = 0; k < x.rows(); ++k) y(k) = kinked(x(k, 0), x(k, 1));
  const std::vector<double> closed = rule.closed_variances(y);
  CHECK_NEAR(closed[1], kVarX, kRuleTol);
  CHECK_NEAR(closed[2], kVarY, kRuleTol);
  CHECK_NEAR(closed[3], kVarX + kVarY, kRuleTol);
  const auto s = rule.statistics(y);
  CHECK_NEAR(s.mean, kMean, kRuleTol);
  CHECK_NEAR(s.first(0), kVarX / (kVarX + kVarY), kRuleTol);
  CHECK_NEAR(s.total(0), kVarX / (kVarX + kVarY), kRuleTol);
  CHECK_NEAR(s.shapley(1), kVarY / (kVarX + kVarY), kRuleTol);
  CHECK_THROWS_AS(rule.closed_variances(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST_CASE("indices from closed variances agree with the PCE analytics, Shapley sums to one") {
  // Three inputs, with interactions, as in chaos_test.cpp.
  const auto set =
      MultiIndexSet::from_list(3, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 1}});
  Eigen::VectorXd c(5);
  c << 2.0, 1.0, 2.0, 3.0, 1.0;
  const ChaosExpansion e(
      PolynomialBasis(std::vector<OrthonormalFamily>(3, OrthonormalFamily::legendre()), set), c);
  std::vector<double> closed(8, 0.0);
  for (std::uint32_t u = 1; u < 8; ++u) {
    closed[u] = e.variance() * e.sobol_closed({bool(u & 1), bool(u & 2), bool(u & 4)});
  }
  const auto s = sensitivity_from_closed_variances(e.mean(), closed);
  const double tol = 64 * kEps;
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK_NEAR(s.first(Eigen::Index(i)), e.sobol_first(i), tol);
    CHECK_NEAR(s.total(Eigen::Index(i)), e.sobol_total(i), tol);
    CHECK_NEAR(s.shapley(Eigen::Index(i)), e.shapley(i), tol);
  }
  CHECK_NEAR(s.shapley.sum(), 1.0, tol);
  CHECK_THROWS_AS(sensitivity_from_closed_variances(0.0, {0.0, 1.0, 2.0}), std::invalid_argument);
}

TEST_CASE("a multi-element projection split at the kink reproduces the kinked fixture exactly") {
  const std::vector<OrthonormalFamily> fam(2, OrthonormalFamily::legendre());
  const MultiElementProjection proj(fam, 0, {-1.0, kKink, 1.0}, {3, 3});
  CHECK(proj.elements() == 2);
  const Eigen::MatrixXd& x = proj.nodes();
  CHECK(x.rows() == 18);
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index k = 0; k < x.rows(); ++k) y(k) = kinked(x(k, 0), x(k, 1));
  const auto fit = proj.fit(y);
  const MultiElementExpansion& e = fit.expansion;
  CHECK_NEAR(e.probability(0), 0.65, 4 * kEps);
  CHECK(e.element_of(kKink) == 1);
  CHECK(e.element_of(1.0) == 1);
  CHECK(e.element_of(-1.0) == 0);
  CHECK_NEAR(e.mean(), kMean, kRuleTol);
  CHECK_NEAR(e.variance(), kVarX + kVarY, kRuleTol);
  const auto s = e.sensitivity();
  CHECK_NEAR(s.first(0), kVarX / (kVarX + kVarY), kRuleTol);
  CHECK_NEAR(s.total(1), kVarY / (kVarX + kVarY), kRuleTol);
  CHECK_NEAR(s.shapley.sum(), 1.0, kRuleTol);
  for (double px : {-0.9, 0.0, 0.29, 0.31, 0.95}) {
    for (double py : {-0.7, 0.2})
      CHECK_NEAR(e.evaluate(Eigen::Vector2d(px, py)), kinked(px, py), kRuleTol);
  }
}

TEST_CASE("multi-element closed variances match a composite rule on a model with interactions") {
  // Both are exact for piecewise polynomials broken at 0.3: the split-input and
  // the other-input formulas of the closed variance must agree with the quadrature.
  const std::vector<OrthonormalFamily> fam(2, OrthonormalFamily::legendre());
  for (std::size_t split : {std::size_t{0}}) {
    const MultiElementProjection proj(fam, split, {-1.0, kKink, 1.0}, {4, 4});
    Eigen::VectorXd y(proj.nodes().rows());
    for (Eigen::Index k = 0; k < y.size(); ++k)
      y(k) = piecewise(proj.nodes()(k, 0), proj.nodes()(k, 1));
    const auto e = proj.fit(y).expansion;
    const TensorRule rule(
        {composite_gauss_legendre({-1.0, kKink, 1.0}, 3), OrthonormalFamily::legendre().gauss(3)});
    const Eigen::MatrixXd x = rule.nodes();
    Eigen::VectorXd v(x.rows());
    for (Eigen::Index k = 0; k < x.rows(); ++k) v(k) = piecewise(x(k, 0), x(k, 1));
    const std::vector<double> closed = rule.closed_variances(v);
    for (std::uint32_t u = 1; u < 4; ++u) CHECK_NEAR(e.closed_variance(u), closed[u], kRuleTol);
    CHECK_NEAR(e.mean(), rule.weights().dot(v), kRuleTol);
    const auto s = e.sensitivity();
    CHECK(s.shapley.minCoeff() >= 0.0);
    CHECK_NEAR(s.shapley(0), (s.first(0) + s.total(0)) / 2, kRuleTol);
  }
}

TEST_CASE("multi-element inputs are checked") {
  const std::vector<OrthonormalFamily> fam{OrthonormalFamily::legendre(),
                                           OrthonormalFamily::hermite()};
  CHECK_THROWS_AS(MultiElementProjection(fam, 1, {-1.0, 0.0, 1.0}, {3, 3}), std::invalid_argument);
  CHECK_THROWS_AS(MultiElementProjection(fam, 2, {-1.0, 0.0, 1.0}, {3, 3}), std::invalid_argument);
  CHECK_THROWS_AS(MultiElementProjection(fam, 0, {-1.0, 0.0, 1.0}, {3}), std::invalid_argument);
  CHECK_THROWS_AS(MultiElementProjection(fam, 0, {-1.0, 0.0, 1.0}, {3, 3}, 3),
                  std::invalid_argument);
  const MultiElementProjection ok(fam, 0, {-1.0, 0.0, 1.0}, {2, 2});
  CHECK_THROWS_AS(ok.fit(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}
