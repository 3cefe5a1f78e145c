#include "surrogate/polynomials.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "test_support.hpp"

using gsashape::surrogate::OrthonormalFamily;
using gsashape::test::kEps;

namespace {

struct Case {
  OrthonormalFamily family;
  // E[g(x)^k] under the family's measure, closed form, and the map g that makes it simple.
  double (*moment)(const OrthonormalFamily&, unsigned k);
  double (*g)(double);
};

double legendre_moment(const OrthonormalFamily&, unsigned k) { return k % 2 ? 0.0 : 1.0 / (k + 1); }
double hermite_moment(const OrthonormalFamily&, unsigned k) {
  if (k % 2) return 0.0;
  double m = 1.0;
  for (unsigned j = k - 1; j >= 1 && j < k; j -= 2) m *= j;  // (k-1)!!
  return m;
}
double laguerre_moment(const OrthonormalFamily& f, unsigned k) {
  double m = 1.0;  // Gamma(alpha + 1 + k) / Gamma(alpha + 1)
  for (unsigned j = 0; j < k; ++j) m *= f.alpha() + 1.0 + j;
  return m;
}
// t = (z + 1) / 2 ~ Beta(beta + 1, alpha + 1) for the Jacobi weight (1-z)^alpha (1+z)^beta.
double jacobi_moment(const OrthonormalFamily& f, unsigned k) {
  double m = 1.0;
  for (unsigned j = 0; j < k; ++j) m *= (f.beta() + 1.0 + j) / (f.alpha() + f.beta() + 2.0 + j);
  return m;
}
double identity(double x) { return x; }
double half_shift(double z) { return 0.5 * (z + 1.0); }

std::vector<Case> cases() {
  return {{OrthonormalFamily::legendre(), legendre_moment, identity},
          {OrthonormalFamily::hermite(), hermite_moment, identity},
          {OrthonormalFamily::laguerre(0.0), laguerre_moment, identity},
          {OrthonormalFamily::laguerre(1.5), laguerre_moment, identity},
          {OrthonormalFamily::jacobi(0.5, 2.0), jacobi_moment, half_shift},
          {OrthonormalFamily::jacobi(-0.5, -0.5), jacobi_moment, half_shift},
          {OrthonormalFamily::jacobi(-0.3, -0.7), jacobi_moment, half_shift}};
}

}  // namespace

TEST_CASE("an n-point Gauss rule is exact to degree 2n-1 for every family") {
  for (const auto& c : cases()) {
    for (unsigned n = 1; n <= 10; ++n) {
      const auto rule = c.family.gauss(n);
      CHECK_NEAR(rule.weights.sum(), 1.0, 16 * kEps * n);
      for (unsigned k = 0; k <= 2 * n - 1; ++k) {
        double q = 0.0, scale = 0.0;  // scale: sum |w x^k|, the size of the rounding
        for (Eigen::Index j = 0; j < rule.nodes.size(); ++j) {
          q += rule.weights[j] * std::pow(c.g(rule.nodes[j]), k);
          scale += rule.weights[j] * std::pow(std::abs(c.g(rule.nodes[j])), k);
        }
        const double exact = c.moment(c.family, k);
        INFO(c.family.describe() << " n = " << n << " k = " << k);
        // Rounding relative to sum |w x^k| (moments grow like k! for Laguerre): node
        // errors ~ n eps amplified by the monomial's condition ~ k.
        CHECK_NEAR(q, exact, 64 * kEps * n * (k + 1) * scale);
      }
    }
  }
}

TEST_CASE("families are orthonormal to degree 25 under a 30-point Gauss rule") {
  constexpr unsigned kDegree = 25, kPoints = 30;  // products up to degree 50 <= 2*30-1
  for (const auto& c : cases()) {
    const auto rule = c.family.gauss(kPoints);
    Eigen::MatrixXd p(kPoints, kDegree + 1);
    for (unsigned k = 0; k < kPoints; ++k) p.row(k) = c.family.evaluate(rule.nodes[k], kDegree);
    const Eigen::MatrixXd gram = p.transpose() * rule.weights.asDiagonal() * p;
    INFO(c.family.describe());
    // Newton-polished nodes and Christoffel weights are accurate to a few eps
    // each; a Gram entry sums 30 products: 64 eps per point.
    const double tol = 64 * kEps * kPoints;
    CHECK((gram - Eigen::MatrixXd::Identity(kDegree + 1, kDegree + 1)).cwiseAbs().maxCoeff() <=
          tol);
  }
}

TEST_CASE("orthonormal polynomials match their closed forms") {
  const double x = 0.37;
  const auto h = OrthonormalFamily::hermite().evaluate(x, 3);
  CHECK_NEAR(h[3], (x * x * x - 3 * x) / std::sqrt(6.0), 8 * kEps);
  const auto l = OrthonormalFamily::legendre().evaluate(x, 2);
  CHECK_NEAR(l[1], std::sqrt(3.0) * x, 8 * kEps);
  CHECK_NEAR(l[2], std::sqrt(5.0) * (3 * x * x - 1) / 2, 8 * kEps);
  // Laguerre alpha = 0: orthonormal = monic / norm, L_1 = x - 1 (norm 1), leading coefficient > 0.
  const auto g = OrthonormalFamily::laguerre(0.0).evaluate(x, 2);
  CHECK_NEAR(g[1], x - 1.0, 8 * kEps);
  CHECK_NEAR(g[2], (x * x - 4 * x + 2) / 2, 8 * kEps);
  CHECK_NEAR(OrthonormalFamily::legendre().leading_coefficient(2), 1.5 * std::sqrt(5.0), 16 * kEps);
}

TEST_CASE("derivatives from the differentiated recurrence match central differences") {
  for (const auto& c : cases()) {
    constexpr unsigned kDeg = 12;
    const double x = c.family.kind() == OrthonormalFamily::Kind::kLaguerre ? 1.3 : 0.41;
    std::vector<double> v(kDeg + 1), d(kDeg + 1);
    c.family.evaluate_with_derivative(x, kDeg, v, d);
    // Step h = 1e-5: truncation ~ h^2 |p'''| and rounding ~ eps |p| / h; both ~1e-9 relative.
    const double h = 1e-5;
    const auto up = c.family.evaluate(x + h, kDeg), dn = c.family.evaluate(x - h, kDeg);
    for (unsigned k = 0; k <= kDeg; ++k) {
      const double fd = (up[k] - dn[k]) / (2 * h);
      CHECK_NEAR(d[k], fd, 1e-6 * std::max(1.0, std::abs(fd)));
    }
  }
}

TEST_CASE("discretised Stieltjes recovers Legendre and builds an arbitrary measure's family") {
  const auto fine = OrthonormalFamily::legendre().gauss(200);
  const auto s = OrthonormalFamily::stieltjes(fine.nodes, fine.weights, 30);
  const auto leg = OrthonormalFamily::legendre();
  for (unsigned n = 0; n <= 30; ++n) {
    CHECK_NEAR(s.a(n), leg.a(n), 1e3 * kEps);
    CHECK_NEAR(s.b(n), leg.b(n), 1e3 * kEps);
  }
  // Density (3/2) x^2 on [-1, 1], discretised by 300 Gauss-Legendre points;
  // orthonormality checked under a different (400-point) discretisation.
  auto measure = [](unsigned m) {
    auto r = OrthonormalFamily::legendre().gauss(m);
    r.weights = (r.weights.array() * 3.0 * r.nodes.array().square()).matrix();
    return r;
  };
  const auto m300 = measure(300), m400 = measure(400);
  constexpr unsigned kDeg = 20;
  const auto f = OrthonormalFamily::stieltjes(m300.nodes, m300.weights, kDeg);
  Eigen::MatrixXd p(400, kDeg + 1);
  for (int k = 0; k < 400; ++k) p.row(k) = f.evaluate(m400.nodes[k], kDeg);
  const Eigen::MatrixXd gram = p.transpose() * m400.weights.asDiagonal() * p;
  CHECK((gram - Eigen::MatrixXd::Identity(kDeg + 1, kDeg + 1)).cwiseAbs().maxCoeff() <= 1e4 * kEps);
  // Its Gauss rule is exact for the measure's moments: E[x^2] = 3/5, E[x^4] = 3/7.
  const auto g = f.gauss(5);
  CHECK_NEAR(g.weights.dot(g.nodes.array().square().matrix()), 0.6, 1e3 * kEps);
  CHECK_NEAR(g.weights.dot(g.nodes.array().pow(4).matrix()), 3.0 / 7.0, 1e3 * kEps);
}

TEST_CASE("bad family parameters and degrees are rejected") {
  CHECK_THROWS_AS(OrthonormalFamily::laguerre(-1.0), std::invalid_argument);
  CHECK_THROWS_AS(OrthonormalFamily::jacobi(0.0, std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(OrthonormalFamily::legendre().gauss(0), std::invalid_argument);
  const auto t = OrthonormalFamily::tabulated({0.0, 0.0}, {1.0, 0.5});
  CHECK_THROWS_AS(t.evaluate(0.1, 2), std::invalid_argument);
  CHECK_THROWS_AS(OrthonormalFamily::tabulated({0.0, 0.0}, {1.0, -0.5}), std::invalid_argument);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(3, -1, 1), w = Eigen::VectorXd::Ones(3);
  CHECK_THROWS_AS(OrthonormalFamily::stieltjes(x, w, 3), std::invalid_argument);
}

TEST_CASE("families come from uq germs") {
  using gsashape::uq::Germ;
  using gsashape::uq::GermFamily;
  CHECK(OrthonormalFamily::from_germ(Germ{GermFamily::kHermite}).kind() ==
        OrthonormalFamily::Kind::kHermite);
  const auto j = OrthonormalFamily::from_germ(Germ{GermFamily::kJacobi, 1.0, 2.0});
  CHECK(j.alpha() == 1.0);
  CHECK(j.beta() == 2.0);
}
