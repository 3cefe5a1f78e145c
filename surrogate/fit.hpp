#pragma once
// Fitting a PCE from runs: pseudo-spectral projection on a quadrature rule,
// ordinary least squares by QR, and sparse regression (LARS, OMP) with model
// selection by the corrected leave-one-out error; degree and q-norm
// adaptivity on top. A Fitter is built once per design (basis values,
// factorisation) and then fits any number of output vectors cheaply; it is
// immutable, so fit() may be called from many threads at once.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "surrogate/basis.hpp"
#include "surrogate/chaos.hpp"
#include "surrogate/least_squares.hpp"
#include "surrogate/quadrature.hpp"
#include "surrogate/sparse_regression.hpp"

namespace gsashape::surrogate {

enum class FitMethod { kProjection, kOls, kLars, kOmp };
/// "projection", "ols", "lars", "omp".
std::string to_string(FitMethod method);
/// @throws std::invalid_argument naming "method" for another name.
FitMethod fit_method_from_string(const std::string& name);

struct FitOptions {
  FitMethod method = FitMethod::kOls;
  LeastSquaresOptions least_squares;  ///< OLS, and the final refit of LARS/OMP
  SparseOptions sparse;               ///< LARS/OMP only
  /// @throws std::invalid_argument as LeastSquaresOptions::validate and SparseOptions::validate.
  void validate() const;
};

/// One fitted output.
struct OutputFit {
  std::optional<ChaosExpansion> expansion;  ///< empty when the solve was refused (see report)
  /// Leave-one-out error relative to the output's empirical variance. OLS and
  /// LARS/OMP: the corrected LOO (hat-matrix residuals r_i / (1 - h_i), times
  /// Chapelle's factor N/(N-P) (1 + tr(C_emp^-1)/N)). Projection: the
  /// quadrature-weighted LOO of the equivalent weighted least squares, with
  /// h_i = w_i ||psi(x_i)||^2 (NaN when some weight is <= 0, e.g. Smolyak).
  double loo_error = 0.0;
  /// Relative training error: mean squared residual / empirical variance.
  double empirical_error = 0.0;
  LeastSquaresReport report;  ///< of the final solve (projection: rows = nodes, rank = cols)
  bool ok() const { return expansion.has_value(); }
};

class Fitter {
 public:
  /// Regression (OLS, LARS or OMP) on any design; `points` in germ
  /// coordinates, rows = runs. For OLS the QR factorisation is done here.
  /// @throws std::invalid_argument naming "method" for kProjection, "runs" for
  /// fewer runs than terms with OLS, or as PolynomialBasis::design_matrix.
  Fitter(PolynomialBasis basis, const Eigen::Ref<const Eigen::MatrixXd>& points,
         FitOptions options = {});
  /// Pseudo-spectral projection c = Psi^T W y on a quadrature rule; the
  /// values must be the model at rule.nodes.
  Fitter(PolynomialBasis basis, QuadratureRule rule);

  /// Fits each column of `values` (runs x outputs). Const and thread-safe.
  /// @throws std::invalid_argument naming "values" for a wrong row count or a non-finite value.
  std::vector<OutputFit> fit(const Eigen::Ref<const Eigen::MatrixXd>& values) const;
  OutputFit fit_one(const Eigen::Ref<const Eigen::VectorXd>& values) const;

  const PolynomialBasis& basis() const { return basis_; }
  FitMethod method() const { return options_.method; }
  Eigen::Index runs() const { return psi_.rows(); }
  /// The full-basis factorisation (OLS); a default report otherwise.
  const LeastSquaresReport& report() const;

 private:
  PolynomialBasis basis_;
  FitOptions options_;
  Eigen::MatrixXd psi_;
  Eigen::VectorXd weights_;  // projection only
  std::optional<LeastSquaresFactorization> ls_;
  std::optional<SparseDesign> sparse_;
  LeastSquaresReport default_report_;
  OutputFit finish_regression(const PolynomialBasis& basis, const LeastSquaresFactorization& ls,
                              const Eigen::Ref<const Eigen::MatrixXd>& psi,
                              const Eigen::Ref<const Eigen::VectorXd>& y) const;
};

/// Pseudo-spectral projection without storing the design matrix (memory O(terms)):
/// coefficients (terms x outputs) = sum_k w_k psi(x_k) values.row(k).
Eigen::MatrixXd project(const PolynomialBasis& basis, const QuadratureRule& rule,
                        const Eigen::Ref<const Eigen::MatrixXd>& values);

/// Degree (and q-norm) adaptivity for regression: for each q, degrees
/// min_degree.. max_degree are fitted in turn; each output keeps the basis with
/// the smallest corrected LOO; the degree loop stops once every output's LOO
/// has failed to improve `patience` times in a row, or OLS runs out of runs.
struct AdaptiveOptions {
  FitOptions fit;
  unsigned min_degree = 1;
  unsigned max_degree = 10;
  std::vector<double> qnorms = {1.0};
  unsigned patience = 2;
  /// @throws std::invalid_argument naming "degree" (min_degree > max_degree), "qnorms"
  /// (empty, or a q outside (0, 1]), "patience" (0), or as FitOptions::validate.
  void validate() const;
};
struct AdaptiveFit {
  std::vector<OutputFit> outputs;
  std::vector<unsigned> degree;  ///< per output, the chosen degree
  std::vector<double> qnorm;     ///< per output, the chosen q
};
/// @throws std::invalid_argument naming "degree" if min_degree > max_degree, or when no
/// candidate basis can be fitted with the runs given.
AdaptiveFit fit_adaptive(const std::vector<OrthonormalFamily>& families,
                         const Eigen::Ref<const Eigen::MatrixXd>& points,
                         const Eigen::Ref<const Eigen::MatrixXd>& values,
                         const AdaptiveOptions& options);

/// The three ways a command fits several outputs at once: projection on a
/// quadrature rule (values at rule.nodes), regression at a fixed degree, or
/// degree-adaptive regression. The basis is the hyperbolic set of `qnorm`.
struct FitRequest {
  const QuadratureRule* rule = nullptr;  ///< projection when set (not owned)
  int degree = -1;                       ///< total degree; < 0: adaptive (regression only)
  double qnorm = 1.0;
  FitOptions options;  ///< regression method and solver
};
struct MultiFit {
  std::vector<OutputFit> outputs;
  std::vector<unsigned> degree;  ///< per output
};
/// @throws std::invalid_argument naming "degree" for projection without a
/// degree, or as Fitter and fit_adaptive.
MultiFit fit_outputs(const std::vector<OrthonormalFamily>& families,
                     const Eigen::Ref<const Eigen::MatrixXd>& points,
                     const Eigen::Ref<const Eigen::MatrixXd>& values, const FitRequest& request);

/// Validation of an expansion against held-out runs (germ points, true values).
struct Validation {
  double relative_rmse = 0.0;  ///< sqrt(mean (y - yhat)^2) / std(y)
  double q2 = 0.0;             ///< 1 - sum (y - yhat)^2 / sum (y - mean y)^2
};
/// @throws std::invalid_argument naming "values" on a size mismatch or fewer than 2 runs.
Validation validate(const ChaosExpansion& expansion,
                    const Eigen::Ref<const Eigen::MatrixXd>& points,
                    const Eigen::Ref<const Eigen::VectorXd>& values);

}  // namespace gsashape::surrogate
