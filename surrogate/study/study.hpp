#pragma once
// The surrogate accuracy study: how many model runs (flights) each estimator
// of mean, standard deviation, Sobol indices and Shapley effects needs, against
// a reference that is far more accurate than any of them.
//
// The model is any uq::Model of independent uniform inputs (the flight model
// x = (m, L) -> (R_alpha, R_beta) in apps/). Estimators compared, each at a
// sequence of run counts:
//   - "tensor":   PCE by pseudo-spectral projection on n x ... x n Gauss grids
//                 (total degree n - 1);
//   - "smolyak":  sparse interpolation on nested Clenshaw-Curtis Smolyak grids
//                 by the combination technique (surrogate::CombinationInterpolator);
//   - "ols", "lars", "omp": regression PCE on LHS and Sobol' designs, with
//                 degree adaptivity by the corrected LOO (surrogate::fit_adaptive);
//   - "mc":       pick-freeze Monte Carlo with the same total runs (N = runs / 2^d);
//   - "multi_element": the remedy for kinks, a multi-element PCE split in one
//                 input (surrogate::MultiElementProjection), statistics exact
//                 from the local coefficients;
//   - "adaptive_multi_element": the same without a hand-placed split
//                 (surrogate::adapt_multi_element: splits where the element
//                 error indicators say), one run per flight budget.
// Reference ("quadrature"): a tensor product of composite Gauss-Legendre rules,
// the panels refined (doubled in every input) until mean, std and every closed
// Sobol variance change by less than a relative tolerance; its Sobol indices
// and Shapley effects come from the same rule (TensorRule::closed_variances).
// Reference ("mc"): pick-freeze Monte Carlo with many runs, with intervals.
//
// True error of a surrogate: the relative mean-square error
//   sum_k w_k (f(x_k) - f_hat(x_k))^2 / V  on the reference nodes (weights w_k),
// i.e. on held-out runs, on the same scale as the fits' relative LOO errors.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "surrogate/adaptive_multi_element.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/multi_element.hpp"
#include "uq/batch.hpp"
#include "uq/design.hpp"
#include "uq/distribution.hpp"
#include "uq/sensitivity.hpp"
#include "uq/statistics.hpp"

namespace gsashape::study {

enum class ReferenceKind { kQuadrature, kMonteCarlo };
/// "quadrature" or "mc". @throws std::invalid_argument naming "reference".
ReferenceKind parse_reference_kind(const std::string& text);
std::string to_string(ReferenceKind kind);

struct ReferenceOptions {
  ReferenceKind kind = ReferenceKind::kQuadrature;
  /// Quadrature: interior panel breaks per input in physical units (e.g. L = 0.5 m,
  /// where the short-cable region begins); each sub-interval gets the same number
  /// of panels, so a short sub-interval is resolved more finely. Empty = none.
  std::vector<std::vector<double>> breaks;
  unsigned points_per_panel = 4;  ///< Gauss-Legendre points per panel and input
  unsigned min_level = 1;         ///< level l: 2^l panels per sub-interval
  unsigned max_level = 5;
  /// Refinement stops when every |change| <= tolerance * scale (mean, std: their own
  /// magnitude; closed variances: the variance).
  double tolerance = 1e-4;
  std::size_t mc_runs = 100000;  ///< "mc": total runs (base size N = runs / 2^d)
  /// Quadrature: the refinement stops, not converged, before a level with more
  /// nodes than this (0 = no limit): a tensor rule grows like 2^(l d), so with
  /// more than two inputs the finest levels are out of reach.
  std::size_t max_runs = 0;
  std::uint64_t mc_seed = 20251214;
  /// @throws std::invalid_argument naming the field.
  void validate(std::size_t dimension) const;
};

/// One output's statistics (reference or estimate): the shared type, whose
/// intervals only "mc" gives (its 95% confidence intervals).
using StatisticsRecord = uq::OutputStatistics;

/// One refinement level of the quadrature reference.
struct ReferenceLevel {
  unsigned level = 0;
  std::size_t runs = 0;
  std::vector<StatisticsRecord> outputs;
  /// Largest relative change from the previous level (mean, std, closed variances); NaN
  /// for the first level.
  double change = std::numeric_limits<double>::quiet_NaN();
};

struct Reference {
  ReferenceKind kind = ReferenceKind::kQuadrature;
  std::vector<StatisticsRecord> outputs;
  std::size_t runs = 0;        ///< runs of the accepted level (mc: all)
  std::size_t total_runs = 0;  ///< every level together
  unsigned level = 0;
  bool converged = false;  ///< quadrature: the last change met the tolerance
  double change = std::numeric_limits<double>::quiet_NaN();  ///< the last level's change
  std::vector<ReferenceLevel> history;
  /// Held-out points for the true error: germ coordinates, weights (sum 1), outputs.
  Eigen::MatrixXd germ_points;
  Eigen::VectorXd weights;
  Eigen::MatrixXd values;
  std::string message;  ///< why the reference is unusable (failed runs), empty if ok
  bool ok() const { return message.empty() && !outputs.empty(); }
};

struct StudyOptions {
  std::vector<unsigned> tensor_points = {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  unsigned smolyak_max_level = 5;                                  ///< levels 1..this (0 skips)
  std::vector<std::size_t> design_sizes = {16, 32, 64, 128, 256};  ///< regression and MC
  std::vector<uq::DesignKind> designs = {uq::DesignKind::kLatinHypercube, uq::DesignKind::kSobol};
  std::vector<surrogate::FitMethod> regressions = {
      surrogate::FitMethod::kOls, surrogate::FitMethod::kLars, surrogate::FitMethod::kOmp};
  unsigned max_degree = 14;  ///< regression degree adaptivity 1..max_degree
  /// Random designs (regression, MC) are repeated with seeds seed, seed+1, ...; errors are
  /// root mean squares over the repetitions.
  unsigned replications = 5;
  std::uint64_t seed = 1;
  bool monte_carlo = true;
  /// Multi-element remedy: split input and interior breaks in physical units (empty: skip),
  /// and Gauss points per input per element.
  std::size_t split_input = 1;
  std::vector<double> split_at;
  std::vector<unsigned> element_points = {2, 3, 4, 5, 6, 7, 8};
  /// Adaptive multi-element PCE (surrogate::adapt_multi_element, no hand-placed
  /// split): one run per flight budget, each from one element; empty skips.
  std::vector<std::size_t> adaptive_budgets = {40, 60, 80, 100, 140, 200};
  /// The adaptation's other settings (max_flights is replaced by each budget).
  surrogate::AdaptiveMultiElementOptions adaptive;
  ReferenceOptions reference;
  uq::BatchOptions batch;  ///< threads, cache; its progress is replaced per stage
  /// Progress: (stage, done, total) runs of the current batch; may be empty.
  std::function<void(const std::string& stage, std::size_t done, std::size_t total)> progress;
  /// @throws std::invalid_argument naming the field, its value and what was expected.
  void validate(std::size_t dimension) const;
  /// validate(dimension), and the breaks (split_at of split_input, reference.breaks of
  /// each input) increasing and strictly inside the support of their input.
  /// @throws std::invalid_argument naming the field, its value and what was expected.
  void validate(const uq::JointDistribution& inputs) const;
};

/// One estimator at one run count, for one output.
struct ErrorRow {
  std::string method;  ///< tensor, smolyak, ols, lars, omp, mc, multi_element, adaptive_multi_element
  std::string design;  ///< gauss, cc, lhs, sobol, mc, gauss:K (K elements)
  std::size_t runs = 0;
  std::size_t output = 0;
  unsigned replications = 1;
  StatisticsRecord estimate;  ///< of the first replication
  // Errors against the reference (RMS over replications):
  double mean_error = 0.0;     ///< |mu_hat - mu| / |mu|
  double std_error = 0.0;      ///< |sigma_hat - sigma| / sigma
  double first_error = 0.0;    ///< max_i |S_i hat - S_i|
  double total_error = 0.0;    ///< max_i |S_Ti hat - S_Ti|
  double shapley_error = 0.0;  ///< max_i |Sh_i hat - Sh_i|
  /// Relative LOO error of the fit (NaN where the method has none: mc, smolyak).
  double loo_error = std::numeric_limits<double>::quiet_NaN();
  /// Relative mean-square error on the reference's held-out points (NaN for mc).
  double true_error = std::numeric_limits<double>::quiet_NaN();
  double shapley_min = 0.0;  ///< smallest Shapley effect (first replication)
  double shapley_sum = 0.0;  ///< their sum (first replication)
  unsigned degree = 0;       ///< total degree of the (chosen) basis; 0 for mc
  std::size_t terms = 0;
  std::string message;  ///< non-empty if this row failed (runs failed, fit refused)
};

struct StudyResult {
  Reference reference;
  std::vector<ErrorRow> rows;
  std::size_t runs = 0;  ///< model runs requested by the whole study (reference included)
  std::size_t evaluated = 0, cached = 0, failed = 0;
};

/// The reference alone. @throws std::invalid_argument as the options, or for a
/// non-uniform input (the composite rules are Gauss-Legendre).
Reference compute_reference(const uq::Model& model, const uq::JointDistribution& inputs,
                            const StudyOptions& options);

/// Every estimator of the options against `reference` (usually compute_reference's).
/// @throws std::invalid_argument as the options, or if the reference is not ok().
StudyResult run_study(const uq::Model& model, const uq::JointDistribution& inputs,
                      const StudyOptions& options, Reference reference);

/// Whether the target is met by one method/design at <= max_runs:
/// the largest run count <= max_runs, errors maximised over the outputs.
struct TargetCheck {
  std::string method, design;
  std::size_t runs = 0;
  double mean_error = 0.0, std_error = 0.0, shapley_error = 0.0;  ///< worst output
  double shapley_min = 0.0, shapley_sum_deviation = 0.0;          ///< min Sh, max |sum Sh - 1|
  bool met = false;
};
struct TargetOptions {
  std::size_t max_runs = 100;
  double mean_tolerance = 0.01;     ///< relative
  double std_tolerance = 0.01;      ///< relative
  double shapley_tolerance = 0.02;  ///< absolute
  /// @throws std::invalid_argument naming "max_runs" (0) or a tolerance unless > 0.
  void validate() const;
};
/// One check per (method, design), in the order of first appearance in `rows`.
std::vector<TargetCheck> check_target(const std::vector<ErrorRow>& rows, std::size_t outputs,
                                      const TargetOptions& options = {});

/// Kinks of a one-dimensional sweep: where the time of an extremum jumps by more
/// than `jump` between consecutive sweep points (the extreme moved to another peak).
/// Returns the midpoints of those sweep intervals.
/// @throws std::invalid_argument naming "times" on a size mismatch or "jump" unless > 0.
std::vector<double> detect_jumps(const std::vector<double>& parameter,
                                 const std::vector<double>& times, double jump);

/// A one-dimensional sweep of a model that also returns the times of the
/// extrema behind each output, to locate the kinks of the outputs.
struct SweepOptions {
  std::size_t input = 0;  ///< the swept input (the others stay at their midpoints)
  unsigned points = 161;  ///< sweep points from the lower to the upper bound
  /// Per output: the model's output columns holding the times of its extrema
  /// (e.g. of the max and of the min); a jump of any of them is a kink of the output.
  std::vector<std::vector<Eigen::Index>> time_columns;
  double jump = 0.2;       ///< [time units] a larger change between points is a kink
  uq::BatchOptions batch;  ///< threads (cache, progress as the caller likes)
  /// @throws std::invalid_argument naming "input", "points" (< 2), "time_columns"
  /// (none, or a negative column) or "jump" (unless > 0).
  void validate(std::size_t dimension) const;
};
struct Sweep {
  std::string input;       ///< name of the swept input
  std::size_t index = 0;   ///< its position among the inputs
  Eigen::VectorXd centre;  ///< the point swept through (midpoints of the bounds)
  Eigen::VectorXd values;  ///< the swept input's values
  Eigen::MatrixXd outputs;  ///< model outputs, rows = sweep points
  /// Per output (as time_columns): sorted midpoints of the sweep intervals where
  /// an extremum time jumps (the max and the min jumping together count once).
  std::vector<std::vector<double>> kinks;
  std::string message;  ///< why the sweep failed (a run failed); empty if ok
  bool ok() const { return message.empty(); }
};
/// Runs the sweep and detects its kinks (detect_jumps on each time column).
/// @throws std::invalid_argument as SweepOptions::validate, for an unbounded
/// input, or when a time column is beyond the model's outputs.
Sweep kink_sweep(const uq::Model& model, const uq::JointDistribution& inputs,
                 const SweepOptions& options);

}  // namespace gsashape::study
