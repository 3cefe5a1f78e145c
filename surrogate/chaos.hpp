#pragma once
// A fitted polynomial chaos expansion f(z) ~ sum_alpha c_alpha psi_alpha(z) and
// everything that follows from its coefficients for independent inputs:
//   mean = c_0,  variance V = sum_{alpha != 0} c_alpha^2,
//   Sobol first order S_i   = sum_{supp alpha = {i}} c^2 / V,
//   Sobol total       ST_i  = sum_{alpha_i > 0} c^2 / V,
//   Shapley           Sh_i  = sum_{alpha_i > 0} c^2 / |supp alpha| / V   (O(terms x inputs)),
// the last because the Shapley value of input i is sum_{u containing i} S_u / |u|.
#include <Eigen/Core>
#include <vector>

#include "surrogate/basis.hpp"

namespace gsashape::surrogate {

class ChaosExpansion {
 public:
  /// @throws std::invalid_argument naming "coefficients" if their number differs from the
  /// basis size, or "basis" if the basis lacks the constant term.
  ChaosExpansion(PolynomialBasis basis, Eigen::VectorXd coefficients);

  const PolynomialBasis& basis() const { return basis_; }
  const Eigen::VectorXd& coefficients() const { return coefficients_; }
  std::size_t dimension() const { return basis_.dimension(); }

  /// The expansion at germ point z.
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const;
  /// At every row of `points` (germ coordinates).
  Eigen::VectorXd evaluate_rows(const Eigen::Ref<const Eigen::MatrixXd>& points) const;

  double mean() const;
  double variance() const;
  /// Sobol indices; all are 0 when the variance is 0. @throws std::invalid_argument
  /// naming "input"/"mask" on an index or length out of range.
  double sobol_first(std::size_t input) const;
  double sobol_total(std::size_t input) const;
  /// Closed index of the subset `mask` (terms with supp alpha within the subset).
  double sobol_closed(const std::vector<bool>& mask) const;
  /// Total index of the subset (terms touching the subset).
  double sobol_total(const std::vector<bool>& mask) const;
  /// Pure interaction index S_u (terms with supp alpha exactly the subset).
  double sobol_interaction(const std::vector<bool>& mask) const;
  /// Shapley effect of `input`.
  double shapley(std::size_t input) const;
  /// Per-input vectors of the above.
  Eigen::VectorXd sobol_first() const;
  Eigen::VectorXd sobol_total() const;
  Eigen::VectorXd shapley() const;

 private:
  PolynomialBasis basis_;
  Eigen::VectorXd coefficients_;
  std::size_t constant_ = 0;
  void check_input(std::size_t input) const;
  void check_mask(const std::vector<bool>& mask) const;
  // sum of c^2 over non-constant terms with weight(alpha).
  template <class W>
  double weighted_sum(W&& weight) const;
};

}  // namespace gsashape::surrogate
