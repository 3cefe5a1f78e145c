#pragma once
// Batch evaluation of any model over a design, on every core. Each sample's
// result depends only on its own input row, and nothing is reduced here, so
// the outputs are bit-identical whatever the thread count. A throwing model
// is a per-sample failure, recorded with its message; nothing is dropped.
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gsashape::uq {

/// A model: inputs in, outputs out. It must be callable from several threads
/// at once (no shared mutable state). It may throw: a throw is a failure of
/// that sample. Non-finite outputs are failures too.
using Model = std::function<Eigen::VectorXd(const Eigen::Ref<const Eigen::VectorXd>& x)>;

struct SampleFailure {
  std::size_t index;    ///< row of the inputs
  std::string message;  ///< the exception's what(), or why the output was rejected
};

/// An optional store of finished samples, so an interrupted study resumes
/// without rerunning them. lookup() and store() are called from worker
/// threads concurrently: both must be thread-safe.
class BatchCache {
 public:
  virtual ~BatchCache() = default;
  /// The outputs stored for exactly these inputs (bitwise), if any.
  virtual std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd& x) const = 0;
  /// Records a finished sample. May throw (e.g. a full disk): the batch then
  /// stops and rethrows.
  virtual void store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) = 0;
};

struct BatchOptions;

/// One sample's outcome as an executor hands it back: the outputs, or why the
/// sample failed (then `outputs` is empty), and whether the cache answered it.
struct SampleOutcome {
  Eigen::VectorXd outputs;
  std::string error;  ///< empty = success
  bool cached = false;
};

/// Where a batch's samples run. The default runs them on this process's
/// threads; an MPI executor (uq/mpi) spreads them over ranks. Whatever the
/// executor, every sample is evaluated by run_samples() below, so its result
/// depends only on its input row, and every process that calls execute()
/// gets back all n outcomes, in sample order.
class BatchExecutor {
 public:
  virtual ~BatchExecutor() = default;
  /// Evaluates every row of `inputs` and returns one outcome per row, in order.
  /// Progress and cache are the options' (an executor may call them on one
  /// process only). @throws whatever the cache throws.
  virtual std::vector<SampleOutcome> execute(const Model& model,
                                             const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                             const BatchOptions& options) = 0;
};

/// Installs the executor evaluate_batch() uses when BatchOptions::executor is
/// null (process-wide, so the library code that builds its own BatchOptions
/// follows it too). Not owned; null restores the threads of this process.
/// Set it once at start-up, before any batch runs.
void set_default_executor(BatchExecutor* executor);
/// The executor installed by set_default_executor(), or null.
BatchExecutor* default_executor();

struct BatchOptions {
  /// Worker threads; 0 = std::thread::hardware_concurrency(). Never more than the samples.
  unsigned threads = 0;
  /// Called after each finished sample with (done, total), done strictly
  /// increasing; calls are serialised by the evaluator but come from worker threads.
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Not owned; may be null.
  BatchCache* cache = nullptr;
  /// Not owned; null = default_executor(), and if that is null too, the
  /// threads of this process.
  BatchExecutor* executor = nullptr;
  /// Outputs every sample must return; 0 = as many as the first successful
  /// sample. A study run in several batches sets it from the first, so every
  /// batch judges its samples alike.
  Eigen::Index outputs = 0;
  /// @throws std::invalid_argument naming "outputs" if negative. Every other value is
  /// valid (0 threads = all cores, no progress, no cache).
  void validate() const;
};

struct BatchResult {
  /// Rows = samples, in input order; a failed sample's row is NaN. Zero
  /// columns if every sample failed (BatchOptions::outputs columns if set).
  Eigen::MatrixXd outputs;
  /// Sorted by index.
  std::vector<SampleFailure> failures;
  std::size_t evaluated = 0;  ///< model calls made
  std::size_t cached = 0;     ///< samples answered by the cache
  bool ok() const { return failures.empty(); }
};

/// Evaluates rows `indices` of `inputs` on `threads` threads of this process
/// (0 = all cores) and returns their outcomes in the order of `indices`.
/// Cache and progress as in BatchOptions (progress counts up to indices.size()).
/// The building block of every executor. @throws whatever the cache throws.
std::vector<SampleOutcome> run_samples(const Model& model,
                                       const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                       const std::vector<std::size_t>& indices, unsigned threads,
                                       BatchCache* cache,
                                       const std::function<void(std::size_t, std::size_t)>& progress);

/// Runs `model` on every row of `inputs` (rows = samples).
/// A sample fails if the model throws, returns non-finite values, or returns
/// a different number of outputs than BatchOptions::outputs (when 0, than the
/// first successful sample).
/// @throws std::invalid_argument naming "inputs" if there are no rows or columns.
/// @throws whatever the cache throws.
BatchResult evaluate_batch(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                           const BatchOptions& options = {});

}  // namespace gsashape::uq
