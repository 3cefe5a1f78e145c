#include "uq/design.hpp"

#include <bit>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace gsashape::uq {
namespace {

constexpr std::size_t kMaxSobolDimension = 3667;  // boost's default Joe–Kuo table

void check(std::size_t n, std::size_t dim) {
  if (n == 0) throw std::invalid_argument("samples = 0: expected a positive integer");
  if (dim == 0) throw std::invalid_argument("dimension = 0: expected a positive integer");
}

// 53 random bits -> the open interval (0, 1): the centre of one of 2^53 cells.
double unit_open(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }

// Uniform integer in [0, bound) by rejection: portable, unlike std::uniform_int_distribution.
std::uint64_t below(std::mt19937_64& rng, std::uint64_t bound) {
  const std::uint64_t limit =
      std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % bound;
  std::uint64_t r;
  do {
    r = rng();
  } while (r >= limit);
  return r % bound;
}

}  // namespace

Eigen::MatrixXd monte_carlo_design(std::size_t n, std::size_t dim, std::uint64_t seed) {
  check(n, dim);
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd u(n, dim);
  // Row by row, so a point's draws do not depend on n.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < dim; ++j) u(i, j) = unit_open(rng());
  }
  return u;
}

Eigen::MatrixXd latin_hypercube_design(std::size_t n, std::size_t dim, std::uint64_t seed) {
  check(n, dim);
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd u(n, dim);
  std::vector<std::size_t> perm(n);
  for (std::size_t j = 0; j < dim; ++j) {
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    for (std::size_t k = n - 1; k > 0; --k)
      std::swap(perm[k], perm[below(rng, k + 1)]);  // Fisher–Yates
    for (std::size_t i = 0; i < n; ++i) {
      u(i, j) = (static_cast<double>(perm[i]) + unit_open(rng())) / static_cast<double>(n);
      // Rounding may land exactly on the upper stratum edge; keep it inside.
      if (u(i, j) >= (static_cast<double>(perm[i]) + 1.0) / static_cast<double>(n)) {
        u(i, j) =
            std::nextafter((static_cast<double>(perm[i]) + 1.0) / static_cast<double>(n), 0.0);
      }
    }
  }
  return u;
}

Eigen::MatrixXd sobol_design(std::size_t n, std::size_t dim, std::uint64_t seed) {
  check(n, dim);
  if (dim > kMaxSobolDimension) {
    throw std::invalid_argument("dimension = " + std::to_string(dim) + ": expected at most " +
                                std::to_string(kMaxSobolDimension) + " for the Sobol' design");
  }
  // Per column: rows of the scrambling matrix (bit 63 = most significant
  // digit). Output digit k (counted from the top) is digit k of the input
  // XOR a random combination of the digits above it, then XOR the shift.
  std::mt19937_64 rng(seed);
  std::vector<std::uint64_t> rows(dim * 64), shift(dim);
  for (std::size_t j = 0; j < dim; ++j) {
    for (int k = 0; k < 64; ++k) {
      const std::uint64_t own = std::uint64_t{1} << (63 - k);
      const std::uint64_t above = k == 0 ? 0 : ~((std::uint64_t{1} << (64 - k)) - 1);
      rows[j * 64 + k] = own | (rng() & above);
    }
    shift[j] = rng();
  }
  boost::random::sobol engine(dim);
  Eigen::MatrixXd u(n, dim);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < dim; ++j) {
      // boost skips the sequence's first point, the origin; put it back so the
      // first 2^m points form a (t, m, s)-net.
      const std::uint64_t x = i == 0 ? 0 : static_cast<std::uint64_t>(engine());
      std::uint64_t y = 0;
      for (int k = 0; k < 64; ++k) {
        y |= static_cast<std::uint64_t>(std::popcount(x & rows[j * 64 + k]) & 1) << (63 - k);
      }
      u(i, j) = unit_open(y ^ shift[j]);
    }
  }
  return u;
}

DesignKind parse_design_kind(std::string_view text) {
  if (text == "mc") return DesignKind::kMonteCarlo;
  if (text == "lhs") return DesignKind::kLatinHypercube;
  if (text == "sobol") return DesignKind::kSobol;
  throw std::invalid_argument("design = \"" + std::string(text) +
                              "\": expected one of mc, lhs, sobol");
}

std::string to_string(DesignKind kind) {
  switch (kind) {
    case DesignKind::kMonteCarlo:
      return "mc";
    case DesignKind::kLatinHypercube:
      return "lhs";
    case DesignKind::kSobol:
      return "sobol";
  }
  return "mc";
}

Eigen::MatrixXd make_design(DesignKind kind, std::size_t n, std::size_t dim, std::uint64_t seed) {
  switch (kind) {
    case DesignKind::kMonteCarlo:
      return monte_carlo_design(n, dim, seed);
    case DesignKind::kLatinHypercube:
      return latin_hypercube_design(n, dim, seed);
    case DesignKind::kSobol:
      return sobol_design(n, dim, seed);
  }
  return monte_carlo_design(n, dim, seed);
}

}  // namespace gsashape::uq
