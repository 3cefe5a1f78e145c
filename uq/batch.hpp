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

struct BatchOptions {
  /// Worker threads; 0 = std::thread::hardware_concurrency(). Never more than the samples.
  unsigned threads = 0;
  /// Called after each finished sample with (done, total), done strictly
  /// increasing; calls are serialised by the evaluator but come from worker threads.
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Not owned; may be null.
  BatchCache* cache = nullptr;
  /// Every value of these fields is valid (0 threads = all cores, no progress, no cache);
  /// validate() exists so that every Options of the library is checked the same way.
  void validate() const {}
};

struct BatchResult {
  /// Rows = samples, in input order; a failed sample's row is NaN. Zero
  /// columns if every sample failed.
  Eigen::MatrixXd outputs;
  /// Sorted by index.
  std::vector<SampleFailure> failures;
  std::size_t evaluated = 0;  ///< model calls made
  std::size_t cached = 0;     ///< samples answered by the cache
  bool ok() const { return failures.empty(); }
};

/// Runs `model` on every row of `inputs` (rows = samples).
/// A sample fails if the model throws, returns non-finite values, or returns
/// a different number of outputs than the first successful sample.
/// @throws std::invalid_argument naming "inputs" if there are no rows or columns.
/// @throws whatever the cache throws.
BatchResult evaluate_batch(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                           const BatchOptions& options = {});

}  // namespace gsashape::uq
