#pragma once
// Sparse regression paths for a PCE design: LARS (least angle regression,
// Efron et al. 2004) in the LARS-OLS hybrid of Blatman & Sudret (2011), and
// orthogonal matching pursuit. Along the path each active set is refitted by
// ordinary least squares and scored by the corrected leave-one-out error; the
// set with the smallest score wins. Both share one incremental Cholesky
// factor of the active Gram matrix, so a path of k steps costs O(N p k + N k^2).
#include <Eigen/Core>
#include <vector>

namespace gsashape::surrogate {

enum class SparseMethod { kLars, kOmp };

struct SparseOptions {
  /// Largest active set (non-constant terms); 0 means min(p - 1, N - 2).
  std::size_t max_terms = 0;
  /// Stop the path after this many steps without a smaller corrected LOO
  /// (Blatman & Sudret run the whole path; the LOO rarely recovers after a long rise).
  std::size_t stall_steps = 20;
  /// @throws std::invalid_argument naming "stall_steps" if 0 (the path would stop at once).
  void validate() const;
};

/// Columns of a design standardised once (centred, scaled to ||x||^2 = N), reusable
/// for many right-hand sides.
class SparseDesign {
 public:
  /// `constant` is the column of the constant term (excluded from selection).
  /// @throws std::invalid_argument naming "runs" with fewer than 3 runs.
  SparseDesign(const Eigen::Ref<const Eigen::MatrixXd>& psi, Eigen::Index constant);
  Eigen::Index runs() const { return x_.rows(); }
  Eigen::Index columns() const { return x_.cols() + 1; }
  /// Column positions (in psi) of the chosen terms, constant first, and the
  /// corrected relative LOO error of the chosen set. Const and thread-safe.
  struct Selection {
    std::vector<Eigen::Index> columns;
    double loo_error = 0.0;
    std::vector<double> path_loo;  ///< per step (active-set size 1, 2, ...)
  };
  /// @throws std::invalid_argument naming "values" for a wrong length or non-finite entry.
  Selection select(const Eigen::Ref<const Eigen::VectorXd>& y, SparseMethod method,
                   const SparseOptions& options = {}) const;

 private:
  Eigen::MatrixXd x_;              // standardised non-constant columns
  std::vector<Eigen::Index> map_;  // x_ column -> psi column
  Eigen::Index constant_;
  std::vector<bool> degenerate_;  // zero-variance columns (never selected)
};

}  // namespace gsashape::surrogate
