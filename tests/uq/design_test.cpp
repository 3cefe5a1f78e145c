#include "uq/design.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "test_support.hpp"

namespace {

using namespace gsashape::uq;
using Catch::Matchers::Contains;

bool inside_open_cube(const Eigen::MatrixXd& u) {
  return u.allFinite() && (u.array() > 0.0).all() && (u.array() < 1.0).all();
}

// True if column j has exactly one point in each of the n strata [k/n, (k+1)/n).
bool one_per_stratum(const Eigen::MatrixXd& u, Eigen::Index j) {
  const auto n = u.rows();
  std::vector<int> count(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(std::floor(u(i, j) * static_cast<double>(n)));
    if (k < 0 || k >= n) return false;
    ++count[static_cast<std::size_t>(k)];
  }
  return std::all_of(count.begin(), count.end(), [](int c) { return c == 1; });
}

TEST_CASE("every design is reproducible from its seed and lies in the open cube", "[design]") {
  for (auto kind : {DesignKind::kMonteCarlo, DesignKind::kLatinHypercube, DesignKind::kSobol}) {
    INFO(to_string(kind));
    const Eigen::MatrixXd a = make_design(kind, 64, 5, 42);
    const Eigen::MatrixXd b = make_design(kind, 64, 5, 42);
    const Eigen::MatrixXd c = make_design(kind, 64, 5, 43);
    CHECK(a.rows() == 64);
    CHECK(a.cols() == 5);
    CHECK(inside_open_cube(a));
    CHECK(a == b);
    CHECK((a - c).cwiseAbs().maxCoeff() > 0.01);
  }
}

TEST_CASE("Latin hypercube has exactly one point per stratum per dimension", "[design]") {
  for (std::size_t n : {1u, 7u, 100u, 1000u}) {
    const Eigen::MatrixXd u = latin_hypercube_design(n, 4, 7);
    for (Eigen::Index j = 0; j < 4; ++j) CHECK(one_per_stratum(u, j));
  }
}

TEST_CASE("scrambled Sobol' keeps the net property of its first two dimensions", "[design]") {
  // The first two Sobol' coordinates form a (0, m, 2)-net in base 2: every
  // elementary box [k/2^a, (k+1)/2^a) x [l/2^b, (l+1)/2^b) with a + b = m
  // holds exactly one of the first 2^m points. The linear scramble and the
  // digital shift preserve this.
  const int m = 10;
  const std::size_t n = std::size_t{1} << m;
  const Eigen::MatrixXd u = sobol_design(n, 3, 2025);
  CHECK(inside_open_cube(u));
  for (int a = 0; a <= m; ++a) {
    const int b = m - a;
    std::vector<int> count(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(std::floor(u(i, 0) * std::ldexp(1.0, a)));
      const auto l = static_cast<std::size_t>(std::floor(u(i, 1) * std::ldexp(1.0, b)));
      ++count[(k << b) | l];
    }
    INFO("a = " << a);
    CHECK(std::all_of(count.begin(), count.end(), [](int c) { return c == 1; }));
  }
  for (Eigen::Index j = 0; j < 3; ++j) CHECK(one_per_stratum(u, j));
}

TEST_CASE("scrambled Sobol' integrates a smooth function far better than Monte Carlo", "[design]") {
  // f = prod_j (1 + (u_j - 1/2)) on [0,1]^4 has integral 1 and variance
  // (1 + 1/12)^4 - 1 = 0.377, so Monte Carlo with n = 4096 errs by about
  // sqrt(0.377 / 4096) = 0.0096. Randomised QMC on a smooth integrand errs by
  // O(n^-1.5 log n): below 1e-3 is a factor 10 margin on the MC error.
  const std::size_t n = 4096;
  auto integrate = [&](const Eigen::MatrixXd& u) {
    double s = 0;
    for (Eigen::Index i = 0; i < u.rows(); ++i) s += (u.row(i).array() + 0.5).prod();
    return s / static_cast<double>(u.rows());
  };
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    CHECK(std::abs(integrate(sobol_design(n, 4, seed)) - 1.0) < 1e-3);
  }
  // Uniform marginals: the mean and variance of each column match U(0,1).
  const Eigen::MatrixXd u = sobol_design(n, 4, 9);
  for (Eigen::Index j = 0; j < 4; ++j) {
    CHECK(std::abs(u.col(j).mean() - 0.5) < 1e-3);
    CHECK(std::abs((u.col(j).array() - 0.5).square().mean() - 1.0 / 12.0) < 1e-3);
  }
}

TEST_CASE("Monte Carlo design has uniform marginals", "[design]") {
  // Mean of n = 10000 U(0,1) draws has sd 1/sqrt(12 n) = 0.0029: 5 sd = 0.0145.
  const Eigen::MatrixXd u = monte_carlo_design(10000, 3, 11);
  for (Eigen::Index j = 0; j < 3; ++j) CHECK(std::abs(u.col(j).mean() - 0.5) < 0.0145);
}

TEST_CASE("design names parse and bad sizes throw naming the field", "[design]") {
  CHECK(parse_design_kind("mc") == DesignKind::kMonteCarlo);
  CHECK(parse_design_kind("lhs") == DesignKind::kLatinHypercube);
  CHECK(parse_design_kind("sobol") == DesignKind::kSobol);
  CHECK_THROWS_WITH(parse_design_kind("halton"), Contains("design"));
  CHECK_THROWS_WITH(monte_carlo_design(0, 2, 1), Contains("samples"));
  CHECK_THROWS_WITH(latin_hypercube_design(0, 2, 1), Contains("samples"));
  CHECK_THROWS_WITH(sobol_design(4, 0, 1), Contains("dimension"));
}

}  // namespace
