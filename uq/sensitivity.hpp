#pragma once
// Monte Carlo variance-based sensitivity of any model: Sobol first-order and
// total indices by pick-freeze, and Shapley effects by the exact Shapley
// combination of closed-index variances, for independent inputs.
//
// Design (Saltelli 2010 notation): two independent N x d designs A and B (one
// 2d-dimensional design split in halves, so LHS and Sobol' keep their
// structure), and for each subset u of inputs the matrix A_B^u: A with the
// columns in u taken from B. With y centred by the pooled mean of f(A), f(B):
//   V      = mean((f(A)^2 + f(B)^2) / 2)                     (pooled variance)
//   V_u    = mean(f(B) (f(A_B^u) - f(A)))    closed variance Var(E[Y | X_u]) (Saltelli 2010)
//   S_i    = V_{i} / V                                      first order
//   S_Ti   = mean((f(A) - f(A_B^{i}))^2 / 2) / V            total (Jansen 1999)
//   Sh_i   = sum_{u not containing i} |u|! (d-|u|-1)! / d! (V_{u+i} - V_u) / V
// with V_{} = 0 and V_{all} = V, so the Shapley effects sum to exactly 1.
//
// Cost: first and total indices need N (d + 2) model runs; Shapley effects
// need every proper subset, N 2^d runs (the same 4N for d = 2).
//
// Confidence intervals: every index is a ratio of two sample means over the N
// rows, mean(p) / mean(q); its standard error comes from the delta method,
// se^2 = Var(p - R q) / (N mean(q)^2), and the interval is R +- z se (normal
// quantile). Deterministic (no resampling seed). The rows are treated as
// independent: exact asymptotically for Monte Carlo, typically conservative
// for LHS and Sobol' designs.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "uq/batch.hpp"
#include "uq/design.hpp"
#include "uq/distribution.hpp"
#include "uq/statistics.hpp"

namespace gsashape::uq {

struct IndexEstimate {
  double value = 0.0;
  double std_error = 0.0;  ///< delta-method standard error
  Interval ci;             ///< value +- z std_error
};

/// One output's results.
struct OutputSensitivity {
  /// Mean and standard deviation from the 2N independent rows of A and B.
  MomentEstimate moments;
  double variance = 0.0;  ///< the pooled V used as the denominator of every index
  /// At SensitivityOptions::quantile_levels, from the same 2N rows.
  std::vector<QuantileEstimate> quantiles;
  std::vector<IndexEstimate> first;    ///< per input
  std::vector<IndexEstimate> total;    ///< per input
  std::vector<IndexEstimate> shapley;  ///< per input; empty unless requested
};

struct SensitivityOptions {
  std::size_t samples = 10000;  ///< base sample size N (rows of A); model runs: see model_runs()
  std::uint64_t seed = 0;       ///< seeds the design
  DesignKind design = DesignKind::kMonteCarlo;
  double confidence = 0.95;  ///< of every interval
  bool shapley = true;       ///< also estimate Shapley effects (N 2^d runs instead of N (d+2))
  std::vector<double> quantile_levels{0.05, 0.5, 0.95};  ///< quantiles of each output to report
  BatchOptions batch;                                    ///< threads, progress, cache
  /// @throws std::invalid_argument naming "samples" (< 2), "dimension" (0), "shapley"
  /// (more than 20 inputs), "confidence" (outside (0, 1)) or "quantile_levels"
  /// (outside [0, 1]), with the value and what was expected.
  void validate(std::size_t dimension) const;
};

struct SensitivityResult {
  std::vector<OutputSensitivity> outputs;  ///< empty if fewer than 2 complete rows
  std::size_t base_samples = 0;            ///< N
  std::size_t model_runs = 0;              ///< N * blocks: the flights of a flight model
  std::size_t rows_used = 0;               ///< rows of the design where every block succeeded
  std::size_t evaluated = 0, cached = 0;
  /// Failed runs; index is the run number in the stacked design (block * N + row).
  std::vector<SampleFailure> failures;
  std::uint64_t seed = 0;
  DesignKind design = DesignKind::kMonteCarlo;
  bool ok() const { return failures.empty() && !outputs.empty(); }
};

/// The subsets (bit masks over inputs) that get their own block after A and
/// B: every singleton, or every proper non-empty subset when `shapley`.
std::vector<std::uint32_t> pick_freeze_subsets(std::size_t dimension, bool shapley);

/// Model runs for base size n: n (2 + subsets).
std::size_t model_runs(std::size_t n, std::size_t dimension, bool shapley);

/// The stacked physical design [A; B; A_B^u for u in pick_freeze_subsets],
/// model_runs() rows. @throws std::invalid_argument naming "samples" (0),
/// "shapley" (more than 20 inputs) or "confidence".
Eigen::MatrixXd pick_freeze_inputs(const JointDistribution& inputs,
                                   const SensitivityOptions& options);

/// The estimators applied to outputs of the stacked design (rows as in
/// pick_freeze_inputs; NaN rows are failed runs and drop their whole design
/// row). Fills outputs and rows_used only.
SensitivityResult sensitivity_from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                                           std::size_t dimension,
                                           const SensitivityOptions& options);

/// Builds the design, evaluates the model on it (evaluate_batch) and
/// estimates everything. @throws as pick_freeze_inputs and the cache.
SensitivityResult estimate_sensitivity(const Model& model, const JointDistribution& inputs,
                                       const SensitivityOptions& options);

}  // namespace gsashape::uq
