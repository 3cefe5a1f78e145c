#pragma once
// Least-squares factorisation of a design matrix, built once and reused for
// any number of right-hand sides. Backends: Eigen's dense Householder QR
// (with or without column pivoting) and SuiteSparseQR (SPQR, rank-revealing,
// multifrontal). A rank-deficient or ill-conditioned design is a status with a
// message, never a silent garbage solve.
#include <Eigen/Core>
#include <string>

namespace gsashape::surrogate {

enum class QrBackend {
  kAuto,         ///< pick from size and density (see choose_backend)
  kHouseholder,  ///< Eigen::HouseholderQR: fastest dense, rank checked by the condition estimate
  kColPivHouseholder,  ///< Eigen::ColPivHouseholderQR: dense, rank-revealing
  kSuiteSparse         ///< SuiteSparseQR<double> on a cholmod_sparse copy, rank-revealing
};

enum class LeastSquaresStatus {
  kOk,
  kRankDeficient,   ///< numerical rank < number of columns
  kIllConditioned,  ///< full rank but condition estimate > max_condition
};

struct LeastSquaresOptions {
  QrBackend backend = QrBackend::kAuto;
  /// Designs with a larger 2-norm condition estimate are refused: a PCE
  /// design with orthonormal columns and enough runs has cond ~ 1-100, and
  /// beyond ~1e10 the coefficients carry fewer than ~6 correct digits.
  double max_condition = 1e10;
  /// kAuto uses SPQR only when the fraction of nonzeros is at most this AND the
  /// matrix has at least sparse_min_entries entries (rows x cols). bench_pce
  /// (docs/benchmarks.md) found dense Householder faster on every PCE design and
  /// on sparse matrices up to 2288 x 286 at 1% density, so SPQR is kept for very
  /// large, very sparse matrices, where a dense copy (8 bytes per entry) is the problem.
  double sparse_density = 0.01;
  double sparse_min_entries = 1e8;
  /// @throws std::invalid_argument naming "max_condition" (unless >= 1: every matrix has
  /// cond >= 1), "sparse_density" (outside [0, 1]) or "sparse_min_entries" (negative or NaN).
  void validate() const;
};

struct LeastSquaresReport {
  LeastSquaresStatus status = LeastSquaresStatus::kOk;
  std::string message;                          ///< empty when ok
  QrBackend backend = QrBackend::kHouseholder;  ///< the backend actually used
  Eigen::Index rows = 0, cols = 0, rank = 0;
  double condition = 0.0;  ///< 2-norm condition estimate of the design (power iteration on R)
  double density = 1.0;    ///< fraction of nonzero entries
  bool ok() const { return status == LeastSquaresStatus::kOk; }
};

/// "householder", "colpiv", "spqr", "auto".
std::string to_string(QrBackend backend);
/// @throws std::invalid_argument naming "solver" for another name.
QrBackend qr_backend_from_string(const std::string& name);
/// The backend kAuto resolves to for a rows x cols matrix with that density.
QrBackend choose_backend(const LeastSquaresOptions& options, Eigen::Index rows, Eigen::Index cols,
                         double density);

class LeastSquaresFactorization {
 public:
  /// Factorises A (rows >= cols). Immutable afterwards; solve() is const and thread-safe.
  /// @throws std::invalid_argument naming "runs" when rows < cols (too few runs for the
  /// basis) or "design" when A has a non-finite entry.
  LeastSquaresFactorization(const Eigen::Ref<const Eigen::MatrixXd>& a,
                            const LeastSquaresOptions& options = {});

  const LeastSquaresReport& report() const { return report_; }
  bool ok() const { return report_.ok(); }
  /// argmin ||A x - b|| for every column of b (rows x m) -> cols x m.
  /// @throws std::logic_error if !ok() (check report() first).
  Eigen::MatrixXd solve(const Eigen::Ref<const Eigen::MatrixXd>& b) const;
  /// Leverages h_i = diag(A (A^T A)^-1 A^T) = row norms^2 of the thin Q.
  const Eigen::VectorXd& leverage() const { return leverage_; }
  /// tr((A^T A)^-1) = ||R^-1||_F^2 (for the Chapelle LOO correction).
  double trace_inverse_gram() const { return trace_inverse_gram_; }

 private:
  LeastSquaresReport report_;
  Eigen::MatrixXd q_;      // rows x cols, orthonormal columns
  Eigen::MatrixXd r_inv_;  // cols x cols upper triangular
  Eigen::VectorXi perm_;   // x[perm_[k]] = (R^-1 Q^T b)[k]
  Eigen::VectorXd leverage_;
  double trace_inverse_gram_ = 0.0;
  void finish(const Eigen::Ref<const Eigen::MatrixXd>& r, const LeastSquaresOptions& options);
};

}  // namespace gsashape::surrogate
