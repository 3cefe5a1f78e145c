#include "uq/batch.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace gsashape::uq {

namespace {
std::atomic<BatchExecutor*> g_default_executor{nullptr};

// One sample: the cache first, then the model. Model failures are the
// sample's; cache failures propagate (they stop the batch).
SampleOutcome run_one(const Model& model, const Eigen::VectorXd& x, BatchCache* cache) {
  SampleOutcome o;
  if (cache != nullptr) {
    if (auto hit = cache->lookup(x)) {
      o.outputs = std::move(*hit);
      o.cached = true;
      return o;
    }
  }
  try {
    o.outputs = model(x);
    if (!o.outputs.allFinite()) o.error = "model returned a non-finite output";
  } catch (const std::exception& e) {
    o.error = e.what();
    if (o.error.empty()) o.error = "model threw an exception without a message";
  } catch (...) {
    o.error = "model threw a non-standard exception";
  }
  if (!o.error.empty()) {
    o.outputs.resize(0);
  } else if (cache != nullptr) {
    cache->store(x, o.outputs);
  }
  return o;
}
}  // namespace

void BatchOptions::validate() const {
  if (outputs < 0) {
    throw std::invalid_argument("outputs = " + std::to_string(outputs) +
                                ": expected 0 (as the first successful sample) or more");
  }
}

void set_default_executor(BatchExecutor* executor) { g_default_executor.store(executor); }
BatchExecutor* default_executor() { return g_default_executor.load(); }

std::vector<SampleOutcome> run_samples(
    const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
    const std::vector<std::size_t>& indices, unsigned threads, BatchCache* cache,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t n = indices.size();
  std::vector<SampleOutcome> results(n);
  if (n == 0) return results;
  if (threads == 0) threads = std::thread::hardware_concurrency();
  threads = std::max(1u, threads);
  if (threads > n) threads = static_cast<unsigned>(n);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> abort{false};
  std::mutex progress_mutex, error_mutex;
  std::size_t done = 0;
  std::exception_ptr fatal;

  // Each slot is written by exactly one worker and read after the join.
  auto worker = [&] {
    Eigen::VectorXd x(inputs.cols());
    for (;;) {
      if (abort.load(std::memory_order_relaxed)) return;
      const std::size_t k = next.fetch_add(1, std::memory_order_relaxed);
      if (k >= n) return;
      x = inputs.row(static_cast<Eigen::Index>(indices[k])).transpose();
      try {
        results[k] = run_one(model, x, cache);
      } catch (...) {  // from the cache: stop everything and rethrow after join
        std::lock_guard lock(error_mutex);
        if (!fatal) fatal = std::current_exception();
        abort.store(true);
        return;
      }
      if (progress) {
        std::lock_guard lock(progress_mutex);
        progress(++done, n);
      }
    }
  };

  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (fatal) std::rethrow_exception(fatal);
  return results;
}

BatchResult evaluate_batch(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                           const BatchOptions& options) {
  options.validate();
  const auto n = static_cast<std::size_t>(inputs.rows());
  if (n == 0 || inputs.cols() == 0) {
    throw std::invalid_argument("inputs: expected at least one row and one column, got " +
                                std::to_string(inputs.rows()) + " x " +
                                std::to_string(inputs.cols()));
  }
  BatchExecutor* executor = options.executor != nullptr ? options.executor : default_executor();
  std::vector<SampleOutcome> results;
  if (executor != nullptr) {
    results = executor->execute(model, inputs, options);
    if (results.size() != n) {
      throw std::logic_error("batch executor returned " + std::to_string(results.size()) +
                             " outcomes for " + std::to_string(n) + " samples");
    }
  } else {
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    results = run_samples(model, inputs, all, options.threads, options.cache, options.progress);
  }

  // Sequential assembly in sample order: the output width is the one asked
  // for, or that of the first successful sample.
  BatchResult out;
  Eigen::Index width = options.outputs > 0 ? options.outputs : -1;
  for (std::size_t i = 0; i < n && width < 0; ++i) {
    if (results[i].error.empty()) {
      width = results[i].outputs.size();
      break;
    }
  }
  out.outputs.setConstant(static_cast<Eigen::Index>(n), std::max<Eigen::Index>(width, 0),
                          std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    SampleOutcome& r = results[i];
    if (r.cached) {
      ++out.cached;
    } else {
      ++out.evaluated;
    }
    if (r.error.empty() && r.outputs.size() != width) {
      r.error = "model returned " + std::to_string(r.outputs.size()) + " outputs, expected " +
                std::to_string(width);
    }
    if (!r.error.empty()) {
      out.failures.push_back({i, std::move(r.error)});
      continue;
    }
    out.outputs.row(static_cast<Eigen::Index>(i)) = r.outputs.transpose();
  }
  return out;
}

}  // namespace gsashape::uq
