#pragma once
// A multivariate orthonormal basis: one univariate family per input (germ
// space) and a multi-index set; psi_alpha(z) = prod_i p^(i)_{alpha_i}(z_i).
#include <Eigen/Core>
#include <vector>

#include "surrogate/index_set.hpp"
#include "surrogate/polynomials.hpp"

namespace gsashape::surrogate {

class PolynomialBasis {
 public:
  /// @throws std::invalid_argument naming "families" when their number differs from
  /// indices.dimension(), or "indices" when a degree exceeds a family's max_degree().
  PolynomialBasis(std::vector<OrthonormalFamily> families, MultiIndexSet indices);

  std::size_t dimension() const { return families_.size(); }
  std::size_t size() const { return indices_.size(); }
  const std::vector<OrthonormalFamily>& families() const { return families_; }
  const MultiIndexSet& indices() const { return indices_; }

  /// psi_alpha(z) for every alpha, into out (size()).
  /// @throws std::invalid_argument naming "point" on a wrong length.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> out) const;
  Eigen::VectorXd evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const;
  /// The design matrix Psi(k, j) = psi_j(points.row(k)); points are germ coordinates, rows = runs.
  /// @throws std::invalid_argument naming "points" on a wrong column count.
  Eigen::MatrixXd design_matrix(const Eigen::Ref<const Eigen::MatrixXd>& points) const;
  /// The basis restricted to the terms at `positions` (same families).
  PolynomialBasis subset(const std::vector<std::size_t>& positions) const;

 private:
  std::vector<OrthonormalFamily> families_;
  MultiIndexSet indices_;
  std::vector<std::size_t> offsets_;  // start of input i's univariate values in scratch
  std::size_t scratch_size_ = 0;
  void fill_univariate(const Eigen::Ref<const Eigen::VectorXd>& z, std::vector<double>& s) const;
};

}  // namespace gsashape::surrogate
