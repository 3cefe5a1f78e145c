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

TEST_CASE("a design streamed in blocks is the whole design, bit for bit", "[design][stream]") {
  for (auto kind : {DesignKind::kMonteCarlo, DesignKind::kLatinHypercube, DesignKind::kSobol}) {
    for (std::size_t n : {1u, 7u, 1000u}) {
      INFO(to_string(kind) << ", n = " << n);
      const Eigen::MatrixXd whole = make_design(kind, n, 5, 42);
      DesignStream stream(kind, n, 5, 42);
      Eigen::MatrixXd parts(whole.rows(), whole.cols());
      // Uneven blocks (1, 4, 13, ...): every block boundary lands somewhere new.
      for (std::size_t r = 0, step = 1; r < n; step = 3 * step + 1) {
        const std::size_t m = std::min(step, n - r);
        parts.middleRows(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(m)) =
            stream.next(m);
        r += m;
        CHECK(stream.position() == r);
      }
      CHECK(parts == whole);
      CHECK_THROWS_WITH(stream.next(1), Contains("rows = 1"));
    }
  }
  CHECK(DesignStream::held_bytes(DesignKind::kLatinHypercube, 1000, 4) == 8.0 * 1000 * 4);
  CHECK(DesignStream::held_bytes(DesignKind::kMonteCarlo, 1000, 4) == 0.0);
}

TEST_CASE("the designs are those of the original whole-matrix generators", "[design][stream]") {
  // Points of the 100 x 4 designs at seed 20251214 as the generators wrote
  // them before they were streamed (hex floats: exact), so results recorded
  // before then (docs, caches keyed by inputs) still reproduce.
  const Eigen::MatrixXd mc = make_design(DesignKind::kMonteCarlo, 100, 4, 20251214);
  const Eigen::MatrixXd lhs = make_design(DesignKind::kLatinHypercube, 100, 4, 20251214);
  const Eigen::MatrixXd sobol = make_design(DesignKind::kSobol, 100, 4, 20251214);
  CHECK(mc(0, 0) == 0x1.1b0cd9b8a4eecp-4);
  CHECK(mc(57, 2) == 0x1.c81ce89d19b66p-1);
  CHECK(mc(99, 3) == 0x1.6f8388dde75ccp-4);
  CHECK(lhs(0, 0) == 0x1.5d17628dccc7dp-1);
  CHECK(lhs(57, 2) == 0x1.a6bc758443feep-1);
  CHECK(lhs(99, 3) == 0x1.1fb611329b5acp-3);
  CHECK(sobol(0, 0) == 0x1.e7cc286ece44fp-2);
  CHECK(sobol(57, 2) == 0x1.caff2f3b03f2p-1);
  CHECK(sobol(99, 3) == 0x1.86355cb2cd8f4p-1);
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
