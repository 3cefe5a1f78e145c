#pragma once
// Piecewise (multi-element) polynomial chaos and composite tensor quadrature,
// for models that are smooth only piecewise (kinks, sharp regions).
//
// A multi-element expansion splits ONE input, whose germ is Legendre (uniform
// on [-1, 1]), at edges -1 = e_0 < e_1 < ... < e_K = 1. On element k the
// input is again uniform, so the element is mapped affinely onto [-1, 1] and
// carries its own orthonormal expansion f_k (Wan and Karniadakis, "Multi-
// element generalized polynomial chaos", SIAM J. Sci. Comput. 28, 2006). The
// other inputs keep their global germ and family in every element. With the
// element probabilities p_k = (e_{k+1} - e_k) / 2 and local coefficients
// c^k_alpha, the global statistics are exact functions of the coefficients:
//   mean  mu = sum_k p_k c^k_0
//   closed variance of a subset u (Var E[Y | X_u]):
//     u contains the split input:  V_u = sum_k p_k sum_{supp alpha in u} (c^k_alpha)^2 - mu^2
//       (given X_u the element is known, and E_k[Y | X_u] is the part of f_k on u);
//     u does not:  V_u = sum_{alpha != 0, supp alpha in u} (sum_k p_k c^k_alpha)^2
//       (E[Y | X_u] = sum_k p_k E_k[Y | X_u], and the non-split inputs share one basis).
// Sobol indices and Shapley effects follow from the closed variances exactly
// (sensitivity_from_closed_variances): no sampling, no quadrature of the
// surrogate, so Shapley effects are non-negative up to rounding only when the
// closed variances are monotone in u, which they are for these formulas.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "surrogate/chaos.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/polynomials.hpp"
#include "surrogate/quadrature.hpp"

namespace gsashape::surrogate {

/// Mean, variance and variance-based indices of one output.
struct SensitivitySummary {
  double mean = 0.0;
  double variance = 0.0;
  Eigen::VectorXd first, total, shapley;  ///< per input; all 0 when the variance is 0
};

/// Indices from the closed variances V_u = Var(E[Y | X_u]) of every subset,
/// indexed by bit mask u (size 2^d; closed[0] is ignored and taken as 0,
/// closed[2^d - 1] is the variance):
///   S_i = V_{i} / V,  S_Ti = 1 - V_{~i} / V,
///   Sh_i = sum_{u not containing i} |u|! (d - |u| - 1)! / d! (V_{u+i} - V_u) / V,
/// so the Shapley effects sum to 1 exactly (for d = 2, Sh_i = (S_i + S_Ti) / 2).
/// @throws std::invalid_argument naming "closed" unless its size is 2^d, 1 <= d <= 20.
SensitivitySummary sensitivity_from_closed_variances(double mean,
                                                     const std::vector<double>& closed);

/// Composite Gauss-Legendre rule for the uniform probability measure on
/// [-1, 1]: the `points`-point Gauss rule on each panel [edges[k], edges[k+1]],
/// weights scaled to the panel's probability (sum 1). Exact for piecewise
/// polynomials of degree <= 2 points - 1 whose breaks are among the edges.
/// @throws std::invalid_argument naming "edges" unless they rise strictly from -1 to 1,
/// or "points" if 0.
Rule1D composite_gauss_legendre(const std::vector<double>& edges, unsigned points);

/// A tensor product of one-dimensional probability rules (any rules, e.g.
/// composite ones). Node order: the last input varies fastest (as tensor_gauss_grid).
class TensorRule {
 public:
  /// @throws std::invalid_argument naming "axes" if empty or an axis has no nodes or
  /// nodes and weights of different lengths.
  explicit TensorRule(std::vector<Rule1D> axes);
  std::size_t dimension() const { return axes_.size(); }
  /// Number of nodes (product of the axes' sizes).
  std::size_t size() const { return size_; }
  const std::vector<Rule1D>& axes() const { return axes_; }
  /// All nodes, rows = points.
  Eigen::MatrixXd nodes() const;
  /// The product weights, in node order.
  Eigen::VectorXd weights() const;
  /// Closed variances of every subset (bit mask u, size 2^d) of a function
  /// known at the nodes: E[Y | X_u] is the weighted sum over the other axes
  /// (exact for the tensor rule), then V_u = sum_u-nodes w_u E[Y | X_u]^2 - mu^2.
  /// @throws std::invalid_argument naming "values" on a wrong length or a non-finite value.
  std::vector<double> closed_variances(const Eigen::Ref<const Eigen::VectorXd>& values) const;
  /// Mean, variance and indices of the function at the nodes.
  SensitivitySummary statistics(const Eigen::Ref<const Eigen::VectorXd>& values) const;

 private:
  std::vector<Rule1D> axes_;
  std::size_t size_ = 0;
};

/// A piecewise expansion split along one Legendre input (see the file comment).
class MultiElementExpansion {
 public:
  /// `edges`: element boundaries in the split input's germ coordinate, strictly
  /// increasing from -1 to 1; `elements[k]` lives on element k's local germ.
  /// @throws std::invalid_argument naming "edges" (as composite_gauss_legendre, or
  /// not one more than the elements), "split_input" (out of range, or not Legendre
  /// in some element) or "elements" (empty, or differing dimension or families).
  MultiElementExpansion(std::size_t split_input, std::vector<double> edges,
                        std::vector<ChaosExpansion> elements);

  std::size_t dimension() const { return elements_.front().dimension(); }
  std::size_t split_input() const { return split_; }
  const std::vector<double>& edges() const { return edges_; }
  const std::vector<ChaosExpansion>& elements() const { return elements_; }
  /// Probability p_k of element k.
  double probability(std::size_t element) const;
  /// The element holding germ coordinate z of the split input (an edge belongs to the right
  /// element; 1 to the last).
  std::size_t element_of(double z) const;

  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const;
  Eigen::VectorXd evaluate_rows(const Eigen::Ref<const Eigen::MatrixXd>& points) const;

  double mean() const;
  double variance() const;
  /// Var(E[Y | X_u]) for the subset bit mask u (u < 2^d), exact (file comment).
  /// @throws std::invalid_argument naming "mask" if out of range.
  double closed_variance(std::uint32_t mask) const;
  SensitivitySummary sensitivity() const;

 private:
  std::size_t split_;
  std::vector<double> edges_;
  std::vector<ChaosExpansion> elements_;
};

/// Maps a point of element [lo, hi] (split input's global germ coordinate) to
/// the element's local germ coordinate 2 (z - lo) / (hi - lo) - 1, and back.
double to_local_germ(double z, double lo, double hi);
double from_local_germ(double zeta, double lo, double hi);

/// Pseudo-spectral projection on a tensor Gauss grid in every element (the
/// same `points` per input in each), with a total-degree basis of degree
/// `degree` (0 = min(points) - 1) on each element.
class MultiElementProjection {
 public:
  /// @throws std::invalid_argument naming "split_input", "edges", "points" or "degree".
  MultiElementProjection(std::vector<OrthonormalFamily> families, std::size_t split_input,
                         std::vector<double> edges, std::vector<unsigned> points,
                         unsigned degree = 0);
  /// Every node, in global germ coordinates, element by element (rows = runs).
  const Eigen::MatrixXd& nodes() const { return nodes_; }
  std::size_t elements() const { return fitters_.size(); }

  struct Result {
    MultiElementExpansion expansion;
    /// sum_k p_k e_k v_k / V, the elements' quadrature LOO errors e_k (relative to their
    /// own variance v_k) recombined relative to the global variance V; NaN if any is NaN.
    double loo_error;
  };
  /// Fits one output known at nodes(). @throws std::invalid_argument naming "values"
  /// on a wrong length or a non-finite value.
  Result fit(const Eigen::Ref<const Eigen::VectorXd>& values) const;

 private:
  std::size_t split_;
  std::vector<double> edges_;
  std::vector<Fitter> fitters_;
  Eigen::MatrixXd nodes_;
};

}  // namespace gsashape::surrogate
