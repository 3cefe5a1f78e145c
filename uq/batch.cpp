#include "uq/batch.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace gsashape::uq {

BatchResult evaluate_batch(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                           const BatchOptions& options) {
  options.validate();
  const auto n = static_cast<std::size_t>(inputs.rows());
  if (n == 0 || inputs.cols() == 0) {
    throw std::invalid_argument("inputs: expected at least one row and one column, got " +
                                std::to_string(inputs.rows()) + " x " +
                                std::to_string(inputs.cols()));
  }
  unsigned threads = options.threads != 0 ? options.threads : std::thread::hardware_concurrency();
  threads = std::max(1u, threads);
  if (threads > n) threads = static_cast<unsigned>(n);

  // Per-sample slots: each written by exactly one worker, read after join.
  std::vector<Eigen::VectorXd> results(n);
  std::vector<std::string> errors(n);
  std::vector<char> from_cache(n, 0);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> abort{false};
  std::mutex progress_mutex, error_mutex;
  std::size_t done = 0;
  std::exception_ptr fatal;

  auto worker = [&] {
    Eigen::VectorXd x(inputs.cols());
    for (;;) {
      if (abort.load(std::memory_order_relaxed)) return;
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      x = inputs.row(static_cast<Eigen::Index>(i)).transpose();
      try {
        std::optional<Eigen::VectorXd> hit;
        if (options.cache != nullptr) hit = options.cache->lookup(x);
        if (hit) {
          results[i] = std::move(*hit);
          from_cache[i] = 1;
        } else {
          try {
            results[i] = model(x);
            if (!results[i].allFinite()) {
              errors[i] = "model returned a non-finite output";
              results[i].resize(0);
            }
          } catch (const std::exception& e) {
            errors[i] = e.what();
            if (errors[i].empty()) errors[i] = "model threw an exception without a message";
          } catch (...) {
            errors[i] = "model threw a non-standard exception";
          }
          if (errors[i].empty() && options.cache != nullptr) options.cache->store(x, results[i]);
        }
      } catch (...) {  // from the cache: stop everything and rethrow after join
        std::lock_guard lock(error_mutex);
        if (!fatal) fatal = std::current_exception();
        abort.store(true);
        return;
      }
      if (options.progress) {
        std::lock_guard lock(progress_mutex);
        options.progress(++done, n);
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

  // Sequential assembly in sample order: the output width is that of the
  // first successful sample.
  BatchResult out;
  Eigen::Index width = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (errors[i].empty()) {
      width = results[i].size();
      break;
    }
  }
  out.outputs.setConstant(static_cast<Eigen::Index>(n), std::max<Eigen::Index>(width, 0),
                          std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    if (from_cache[i]) {
      ++out.cached;
    } else {
      ++out.evaluated;
    }
    if (errors[i].empty() && results[i].size() != width) {
      errors[i] = "model returned " + std::to_string(results[i].size()) + " outputs, expected " +
                  std::to_string(width);
    }
    if (!errors[i].empty()) {
      out.failures.push_back({i, std::move(errors[i])});
      continue;
    }
    out.outputs.row(static_cast<Eigen::Index>(i)) = results[i].transpose();
  }
  return out;
}

}  // namespace gsashape::uq
