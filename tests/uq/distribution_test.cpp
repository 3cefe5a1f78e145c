#include "uq/distribution.hpp"

#include <cmath>
#include <vector>

#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::kEps;
using gsashape::uq::Distribution;
using gsashape::uq::GermFamily;
using gsashape::uq::JointDistribution;

// Composite Simpson rule of f on [a, b] with n (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 == 1 ? 4.0 : 2.0);
  return s * h / 3.0;
}

std::vector<Distribution> all_kinds() {
  return {Distribution::uniform(0.2, 1.0),
          Distribution::normal(1.5, 0.3),
          Distribution::truncated_normal(0.0, 1.0, -1.0, 1.0),
          Distribution::truncated_normal(1.0, 2.0, 0.0, 5.0),
          Distribution::truncated_normal(0.0, 1.0, 3.0, 5.0),  // upper tail: mirrored internally
          Distribution::lognormal(0.0, 0.5),
          Distribution::beta(2.0, 3.0, 0.0, 1.0),
          Distribution::beta(2.5, 4.0, 0.2, 1.8),  // t^1.5 at 0: Simpson still O(h^2.5)
          Distribution::gamma(2.0, 3.0)};
}

TEST_CASE("quantile inverts cdf for every kind", "[distribution]") {
  // The inverse of a Boost.Math cdf is accurate to a few hundred eps of the
  // larger of p and 1-p (Boost's documented quantile accuracy).
  const double tol = 512 * kEps;
  for (const auto& d : all_kinds()) {
    INFO(d.describe());
    for (double p : {1e-6, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 1 - 1e-6}) {
      CHECK_NEAR(d.cdf(d.quantile(p)), p, tol);
    }
    CHECK(d.cdf(d.lower()) == 0.0);
    CHECK(d.cdf(d.upper()) == 1.0);
    CHECK(d.quantile(0.0) == d.lower());
    CHECK(d.quantile(1.0) == d.upper());
  }
}

TEST_CASE("pdf integrates to the cdf, and the moments match", "[distribution]") {
  // Integrate over [Q(1e-12), Q(1 - 1e-12)]: the mass outside is 2e-12. With
  // 20000 Simpson intervals the quadrature error on these smooth densities is
  // below 1e-10 relative; kTol covers both.
  const double kTol = 1e-8;
  for (const auto& d : all_kinds()) {
    INFO(d.describe());
    const double a = d.quantile(1e-12), b = d.quantile(1 - 1e-12);
    const int n = 20000;
    const double mass = simpson([&](double x) { return d.pdf(x); }, a, b, n);
    CHECK_NEAR(mass, 1.0, kTol);
    const double mid = d.quantile(0.3);
    CHECK_NEAR(simpson([&](double x) { return d.pdf(x); }, a, mid, n), d.cdf(mid) - d.cdf(a), kTol);
    const double mean = simpson([&](double x) { return x * d.pdf(x); }, a, b, n);
    const double m2 =
        simpson([&](double x) { return (x - mean) * (x - mean) * d.pdf(x); }, a, b, n);
    CHECK_NEAR(d.mean(), mean, kTol * std::max(1.0, std::abs(mean)));
    CHECK_NEAR(d.stddev(), std::sqrt(m2), kTol * std::max(1.0, std::sqrt(m2)));
  }
}

TEST_CASE("closed-form moments of the standard cases", "[distribution]") {
  const double tol = 16 * kEps;
  CHECK_NEAR(Distribution::uniform(0.2, 1.0).mean(), 0.6, tol);
  CHECK_NEAR(Distribution::uniform(0.2, 1.0).stddev(), 0.8 / std::sqrt(12.0), tol);
  CHECK_NEAR(Distribution::beta(2, 3, 0, 1).mean(), 0.4, tol);
  CHECK_NEAR(Distribution::beta(2, 3, 0, 1).stddev(), 0.2, tol);
  CHECK_NEAR(Distribution::gamma(2, 3).mean(), 6.0, tol);
  CHECK_NEAR(Distribution::lognormal(0, 0.5).mean(), std::exp(0.125), tol);
  // Symmetric truncation of N(0,1) to [-1,1]: var = 1 - 2 phi(1) / (2 Phi(1) - 1).
  const double phi1 = std::exp(-0.5) / std::sqrt(2 * M_PI);
  const double mass = std::erf(1 / std::sqrt(2.0));
  CHECK_NEAR(Distribution::truncated_normal(0, 1, -1, 1).mean(), 0.0, tol);
  CHECK_NEAR(Distribution::truncated_normal(0, 1, -1, 1).stddev(), std::sqrt(1 - 2 * phi1 / mass),
             tol);
}

TEST_CASE("germ maps round-trip and carry the law to the germ's", "[distribution]") {
  // The germ map is exact: F_germ(to_germ(x)) = F(x) is the test that the
  // family and its exponents (e.g. Jacobi alpha = b-1 on the (1-z) side) are right.
  const double tol = 1024 * kEps;
  for (const auto& d : all_kinds()) {
    INFO(d.describe());
    const auto gd = gsashape::uq::germ_distribution(d.germ());
    for (double p : {0.01, 0.2, 0.5, 0.8, 0.99}) {
      const double x = d.quantile(p);
      const double z = d.to_germ(x);
      CHECK_NEAR(d.from_germ(z), x, tol * std::max(1.0, std::abs(x)));
      CHECK_NEAR(gd.cdf(z), p, tol);
    }
  }
  CHECK(Distribution::uniform(0, 1).germ().family == GermFamily::kLegendre);
  CHECK(Distribution::normal(0, 1).germ().family == GermFamily::kHermite);
  CHECK(Distribution::lognormal(0, 1).germ().family == GermFamily::kHermite);
  CHECK(Distribution::truncated_normal(0, 1, 0, 1).germ().family == GermFamily::kLegendre);
  CHECK(Distribution::gamma(3, 1).germ().family == GermFamily::kLaguerre);
  CHECK(Distribution::gamma(3, 1).germ().alpha == 2.0);
  const auto jb = Distribution::beta(2, 5, 0, 1).germ();
  CHECK(jb.family == GermFamily::kJacobi);
  CHECK(jb.alpha == 4.0);
  CHECK(jb.beta == 1.0);
}

TEST_CASE("describe gives the spec", "[distribution]") {
  CHECK(Distribution::uniform(0.2, 1).describe() == "uniform:0.2:1");
  CHECK(Distribution::truncated_normal(1, 0.5, 0, 2).describe() == "truncnormal:1:0.5:0:2");
  CHECK(Distribution::beta(2, 3, 0.2, 1.8).describe() == "beta:2:3:0.2:1.8");
}

TEST_CASE("bad parameters throw naming the field", "[distribution]") {
  CHECK_THROWS_WITH(Distribution::uniform(1.0, 0.2), Contains("hi"));
  CHECK_THROWS_WITH(Distribution::uniform(1.0, 1.0), Contains("hi"));
  CHECK_THROWS_WITH(Distribution::uniform(NAN, 1.0), Contains("lo"));
  CHECK_THROWS_WITH(Distribution::normal(0.0, 0.0), Contains("sigma"));
  CHECK_THROWS_WITH(Distribution::normal(0.0, -1.0), Contains("sigma"));
  CHECK_THROWS_WITH(Distribution::lognormal(0.0, -1.0), Contains("sigma"));
  CHECK_THROWS_WITH(Distribution::truncated_normal(0.0, 1.0, 2.0, 1.0), Contains("hi"));
  CHECK_THROWS_WITH(Distribution::truncated_normal(0.0, 0.0, 0.0, 1.0), Contains("sigma"));
  CHECK_THROWS_WITH(Distribution::beta(0.0, 1.0, 0.0, 1.0), Contains("a"));
  CHECK_THROWS_WITH(Distribution::beta(1.0, -1.0, 0.0, 1.0), Contains("b ="));
  CHECK_THROWS_WITH(Distribution::gamma(1.0, 0.0), Contains("scale"));
  CHECK_THROWS_WITH(Distribution::uniform(0, 1).quantile(1.5), Contains("p ="));
}

TEST_CASE("joint distribution maps the unit cube by marginal quantiles", "[distribution]") {
  const JointDistribution j({"mass", "length"},
                            {Distribution::uniform(0.2, 1.0), Distribution::uniform(0.2, 1.8)});
  CHECK(j.dimension() == 2);
  CHECK(j.index("length") == 1);
  const Eigen::Vector2d x = j.from_unit(Eigen::Vector2d(0.5, 0.25));
  CHECK_NEAR(x(0), 0.6, 4 * kEps);
  CHECK_NEAR(x(1), 0.6, 4 * kEps);
  const Eigen::Vector2d z = j.to_germ(x);
  CHECK_NEAR(z(0), 0.0, 8 * kEps);
  CHECK_NEAR(z(1), -0.5, 8 * kEps);
  CHECK_THROWS_WITH(j.from_unit(Eigen::Vector3d(0.1, 0.2, 0.3)), Contains("u"));
  CHECK_THROWS_WITH(JointDistribution({"m"}, {}), Contains("names"));
  CHECK_THROWS_WITH(
      JointDistribution({"m", "m"}, {Distribution::uniform(0, 1), Distribution::uniform(0, 1)}),
      Contains("names"));
  CHECK_THROWS_WITH(j.index("speed"), Contains("name"));
}

}  // namespace
