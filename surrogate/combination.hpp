#pragma once
// Smolyak sparse interpolation by the combination technique. Level L in d
// inputs combines the tensor interpolants on the grids Q_{l_1} x ... x Q_{l_d}
// (univariate rules of SparseRule, levels l_i >= 0) with |l| <= L:
//   I(L, d) f = sum_{L-d+1 <= |l| <= L} (-1)^(L-|l|) C(d-1, L-|l|) I_l f,
// where I_l f interpolates f at the n_1 x ... x n_d nodes of the tensor grid in
// the tensor basis of degrees n_i - 1 (a square Vandermonde system). The
// coefficients of the components add up to one expansion in the orthonormal
// basis of the families, so mean, variance, Sobol indices and Shapley effects
// follow from it analytically (ChaosExpansion).
//
// With nested rules (Clenshaw-Curtis) the result interpolates f at every
// unique node and reproduces exactly every polynomial in the sum of the tensor
// spaces P_{n(l_1)-1} x ... x P_{n(l_d)-1} over |l| = L. With Gauss rules (not
// nested) it reproduces exactly the polynomials common to every component.
#include <Eigen/Core>
#include <vector>

#include "surrogate/chaos.hpp"
#include "surrogate/polynomials.hpp"
#include "surrogate/quadrature.hpp"

namespace gsashape::surrogate {

class CombinationInterpolator {
 public:
  /// The components and their unique nodes for `level` (levels from 0).
  /// @throws std::invalid_argument naming "families" if empty, or as sparse_rule
  /// (Clenshaw-Curtis on a non-Legendre family).
  CombinationInterpolator(std::vector<OrthonormalFamily> families, unsigned level,
                          SparseRule rule);

  /// Clenshaw-Curtis when every family is Legendre (nested), Gauss otherwise.
  static SparseRule default_rule(const std::vector<OrthonormalFamily>& families);

  /// The unique nodes of every component grid, germ coordinates, rows = runs.
  /// Nodes of different components closer than 1e-12 (per coordinate) are one run.
  const Eigen::MatrixXd& nodes() const { return nodes_; }
  std::size_t dimension() const { return families_.size(); }
  unsigned level() const { return level_; }
  SparseRule rule() const { return rule_; }

  /// The interpolant of the values at nodes() (one entry per row of nodes()).
  /// @throws std::invalid_argument naming "values" on a wrong length or a non-finite value.
  ChaosExpansion expansion(const Eigen::Ref<const Eigen::VectorXd>& values) const;

 private:
  struct Component {
    double coefficient;             // the combination coefficient
    std::vector<unsigned> degrees;  // tensor degrees n_i - 1
    Eigen::MatrixXd nodes;          // the component's tensor grid
    std::vector<Eigen::Index> rows;  // row of nodes_ for each of its nodes
  };
  std::vector<OrthonormalFamily> families_;
  unsigned level_;
  SparseRule rule_;
  std::vector<Component> components_;
  Eigen::MatrixXd nodes_;
};

}  // namespace gsashape::surrogate
