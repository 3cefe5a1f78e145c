#pragma once
// Sampling designs: n points in the open unit cube (0,1)^dim, rows = samples,
// each from an explicit seed. Map them to physical inputs with
// JointDistribution::from_unit_design. Every random draw uses std::mt19937_64
// with our own integer-to-real and bounded-integer conversions (not the
// standard library's distributions, whose output is implementation-defined),
// so a seed gives the same design on every platform.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace gsashape::uq {

/// Independent uniform points. @throws std::invalid_argument naming "samples" or "dimension" if 0.
Eigen::MatrixXd monte_carlo_design(std::size_t n, std::size_t dim, std::uint64_t seed);

/// Latin hypercube: in every column, exactly one point in each of the n
/// strata [k/n, (k+1)/n), at a uniform position inside it; the strata are
/// paired by independent random permutations.
/// @throws std::invalid_argument naming "samples" or "dimension" if 0.
Eigen::MatrixXd latin_hypercube_design(std::size_t n, std::size_t dim, std::uint64_t seed);

/// Scrambled Sobol' points: the first n points of the Joe–Kuo Sobol' sequence
/// (boost::random::sobol, 64-bit, with the origin restored as point 0), each
/// coordinate randomised by a random linear scramble (Matoušek: a random
/// lower-triangular binary matrix with unit diagonal) followed by a random
/// digital shift. Each point is uniform on the cube and the net properties of
/// the sequence are kept: for n a power of two every column has exactly one
/// point in each interval [k/n, (k+1)/n). Use powers of two.
/// @throws std::invalid_argument naming "samples" or "dimension" (0, or > 3667).
Eigen::MatrixXd sobol_design(std::size_t n, std::size_t dim, std::uint64_t seed);

enum class DesignKind { kMonteCarlo, kLatinHypercube, kSobol };

/// "mc", "lhs" or "sobol". @throws std::invalid_argument naming "design".
DesignKind parse_design_kind(std::string_view text);
/// The inverse of parse_design_kind.
std::string to_string(DesignKind kind);

/// Dispatches to the design of `kind`.
Eigen::MatrixXd make_design(DesignKind kind, std::size_t n, std::size_t dim, std::uint64_t seed);

/// The rows of make_design(kind, n, dim, seed), in order, a block at a time:
/// the concatenation of next() calls is bit-identical to make_design whatever
/// the block sizes, and row i depends only on the seed and i (and n for the
/// Latin hypercube, whose strata are 1/n wide). Lets a study of any n hold
/// one block of its design. Monte Carlo and Sobol' keep a few kB of generator
/// state; the Latin hypercube keeps its dim permutations of n strata,
/// held_bytes() = 8 n dim bytes (a point's stratum in one column depends on
/// the whole permutation).
class DesignStream {
 public:
  /// @throws std::invalid_argument as make_design.
  DesignStream(DesignKind kind, std::size_t n, std::size_t dim, std::uint64_t seed);
  ~DesignStream();
  DesignStream(DesignStream&&) noexcept;
  DesignStream& operator=(DesignStream&&) noexcept;

  /// The next `rows` rows (rows x dim).
  /// @throws std::invalid_argument naming "rows" if fewer than `rows` remain.
  Eigen::MatrixXd next(std::size_t rows);
  /// Rows already returned.
  std::size_t position() const;
  /// Memory the stream itself holds for a design of this kind and size [bytes]:
  /// 8 n dim for the Latin hypercube (its permutations), 0 for the others
  /// (their few kB of generator state are not counted).
  static double held_bytes(DesignKind kind, std::size_t n, std::size_t dim);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace gsashape::uq
