#pragma once
// Multivariate quadrature designs in germ space: tensor Gauss grids and
// Smolyak sparse grids by the combination technique. Rules integrate against
// the product probability measure of the families (weights sum to 1).
#include <Eigen/Core>
#include <vector>

#include "surrogate/polynomials.hpp"

namespace gsashape::surrogate {

/// Nodes (rows = points, columns = inputs, germ coordinates) and weights.
/// Smolyak weights may be negative.
struct QuadratureRule {
  Eigen::MatrixXd nodes;
  Eigen::VectorXd weights;
};

/// Tensor product of the n_i-point Gauss rules of each family (exact for
/// every monomial with degree_i <= 2 n_i - 1). Node order: the last input varies fastest.
/// @throws std::invalid_argument naming "points" on a size mismatch or a zero count.
QuadratureRule tensor_gauss_grid(const std::vector<OrthonormalFamily>& families,
                                 const std::vector<unsigned>& points);

/// The n-point Clenshaw-Curtis rule for the uniform probability measure on
/// [-1, 1] (nodes cos(j pi / (n - 1)); n = 1 gives the midpoint). Exact to
/// degree n - 1 (n for odd n, by symmetry).
/// @throws std::invalid_argument naming "points" if n == 0.
Rule1D clenshaw_curtis(unsigned n);

/// The univariate rule sequence a Smolyak grid is built from.
enum class SparseRule {
  kClenshawCurtis,  ///< nested; level l has 1 (l = 0) or 2^l + 1 points; Legendre inputs only
  kGauss            ///< Gauss rule of each family with l + 1 points (not nested; any family)
};

/// Polynomial degree to which the level-l univariate rule is exact.
unsigned sparse_rule_exactness(SparseRule rule, unsigned level);
/// The level-l univariate rule for `family`.
/// @throws std::invalid_argument naming "rule" for Clenshaw-Curtis on a non-Legendre family.
Rule1D sparse_rule(SparseRule rule, const OrthonormalFamily& family, unsigned level);

/// Smolyak grid of level L (levels from 0):
///   A(L, d) = sum_{L-d+1 <= |l| <= L} (-1)^(L-|l|) C(d-1, L-|l|) Q_{l_1} x ... x Q_{l_d},
/// with coincident nodes merged (to 1e-13). It is exact on the span of the
/// tensor spaces P_{e(l_1)} x ... x P_{e(l_d)} over |l| = L, e = sparse_rule_exactness.
/// @throws std::invalid_argument naming "families" if empty, or as sparse_rule.
QuadratureRule smolyak_grid(const std::vector<OrthonormalFamily>& families, unsigned level,
                            SparseRule rule);

}  // namespace gsashape::surrogate
