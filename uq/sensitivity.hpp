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
//
// Streaming: estimate_sensitivity holds the whole stacked design and its
// outputs only when samples <= chunk_rows (the in-memory path, the one
// sensitivity_from_outputs applies). A larger N runs in chunks of base rows
// [r0, r1): the chunk's rows of A and B come from a DesignStream (bit-identical
// to the whole design), all its blocks are stacked and evaluated as one batch,
// reduced into running summaries, and dropped. Every ratio's numerator p and
// denominator q is a linear combination, with coefficients known only once the
// pooled mean mu is, of per-row features of y shifted by a provisional centre
// s (each output's pooled mean over the first chunk's complete rows; it keeps
// the squares well scaled, mu - s is small): y_A - s, y_B - s,
// ((y_A - s)^2 + (y_B - s)^2) / 2, and per index (y_B - s) E and E with E a
// combination of the block differences y_{A_B^u} - y_A, or (y_A - y_{A_B^i})^2
// / 2 for a total index. The running summary is the features' count, their
// sums (Neumaier-compensated, in sample order) and their centred co-moment
// matrix, each chunk's computed in two passes and merged by the pairwise
// update of Chan, Golub and LeVeque (1979); the moments of y merge the same
// way (Pebay 2008). At the end mean(p), mean(q) and Var(p - R q) = w' C w
// follow exactly from them, so the streamed estimates equal the in-memory
// ones up to rounding (not bit for bit), and, like them, do not depend on the
// thread count, the MPI ranks or the scheduling: chunks are reduced in order.
// Quantiles need the values: a streamed run keeps the A and B outputs of its
// first quantile_rows complete rows and takes the quantiles from those.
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
  /// At SensitivityOptions::quantile_levels, from the same 2N rows (in a
  /// streamed run, from the 2 SensitivityResult::quantile_rows rows kept).
  std::vector<QuantileEstimate> quantiles;
  std::vector<IndexEstimate> first;    ///< per input
  std::vector<IndexEstimate> total;    ///< per input
  std::vector<IndexEstimate> shapley;  ///< per input; empty unless requested
};

/// Default SensitivityOptions::chunk_rows and quantile_rows: 2^16 base rows. A
/// chunk then holds 2^16 blocks (d + outputs) doubles of inputs and outputs
/// plus the batch's per-run bookkeeping: ~20 MB for two inputs and outputs
/// with Shapley effects (4 blocks), ~0.5 GB for six inputs (64 blocks).
inline constexpr std::size_t kDefaultChunkRows = std::size_t{1} << 16;

struct SensitivityOptions {
  std::size_t samples = 10000;  ///< base sample size N (rows of A); model runs: see model_runs()
  std::uint64_t seed = 0;       ///< seeds the design
  DesignKind design = DesignKind::kMonteCarlo;
  double confidence = 0.95;  ///< of every interval
  bool shapley = true;       ///< also estimate Shapley effects (N 2^d runs instead of N (d+2))
  std::vector<double> quantile_levels{0.05, 0.5, 0.95};  ///< quantiles of each output to report
  BatchOptions batch;                                    ///< threads, progress, cache
  /// Base rows per chunk: estimate_sensitivity streams a run of more samples
  /// (memory bounded by one chunk, see kDefaultChunkRows) and holds a run of
  /// at most this many whole, exactly as sensitivity_from_outputs.
  std::size_t chunk_rows = kDefaultChunkRows;
  /// Streamed runs: the quantiles come from the first quantile_rows complete
  /// rows (their 2 quantile_rows A and B outputs are kept, 16 B per row and
  /// output); 0 = every row (memory then grows with N).
  std::size_t quantile_rows = kDefaultChunkRows;
  /// Streamed runs: failures kept in SensitivityResult::failures (the first
  /// found, chunk by chunk; SensitivityResult::failed counts them all).
  std::size_t failure_records = 10000;
  /// @throws std::invalid_argument naming "samples" (< 2), "dimension" (0), "shapley"
  /// (more than 20 inputs), "confidence" (outside (0, 1)), "quantile_levels"
  /// (outside [0, 1]) or "chunk_rows" (0), with the value and what was expected.
  void validate(std::size_t dimension) const;
};

struct SensitivityResult {
  std::vector<OutputSensitivity> outputs;  ///< empty if fewer than 2 complete rows
  std::size_t base_samples = 0;            ///< N
  std::size_t model_runs = 0;              ///< N * blocks: the flights of a flight model
  std::size_t rows_used = 0;               ///< rows of the design where every block succeeded
  std::size_t evaluated = 0, cached = 0;
  /// Failed runs, sorted by index, the run number in the stacked design (block
  /// * N + row): every one in memory, at most failure_records when streamed.
  std::vector<SampleFailure> failures;
  std::size_t failed = 0;         ///< failed runs, all of them
  std::size_t chunks = 1;         ///< batches the run was evaluated in (1: in memory)
  std::size_t quantile_rows = 0;  ///< complete rows the quantiles come from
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
/// row). Fills outputs, rows_used and quantile_rows only.
SensitivityResult sensitivity_from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                                           std::size_t dimension,
                                           const SensitivityOptions& options);

/// Builds the design, evaluates the model on it (evaluate_batch) and
/// estimates everything: whole if samples <= chunk_rows, otherwise streamed
/// chunk by chunk (see the top of this header), with the progress callback
/// counting over the whole run. @throws as pick_freeze_inputs and the cache.
SensitivityResult estimate_sensitivity(const Model& model, const JointDistribution& inputs,
                                       const SensitivityOptions& options);

}  // namespace gsashape::uq
