// The MPI executor, run under mpirun at 1, 2 and 3 ranks (CTest launches it):
// every rank must leave each batch with exactly the outcomes of the threaded
// evaluator, bit for bit, cached samples and failures included.
#include "uq/mpi/executor.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>

namespace {
using namespace gsashape;

// A model whose cost varies by sample, so that chunks finish out of order,
// and which fails on every 37th sample.
Eigen::VectorXd uneven_model(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const int id = static_cast<int>(x(0));
  if (id % 37 == 5) throw std::runtime_error("sample " + std::to_string(id) + " refuses");
  double acc = x(1);
  for (int k = 0; k < 2000 * (1 + id % 3); ++k) acc = std::sin(acc) + 1e-3 * x(1);
  Eigen::VectorXd y(2);
  y << acc, std::exp(-x(1)) * id;
  return y;
}

Eigen::MatrixXd uneven_inputs(int n) {
  Eigen::MatrixXd x(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = i;
    x(i, 1) = 0.1 + 0.013 * i;
  }
  return x;
}

// An in-memory cache: thread-safe, as the interface requires.
class MemoryCache : public uq::BatchCache {
 public:
  std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd& x) const override {
    std::lock_guard lock(mutex_);
    const auto it = map_.find(x(0));
    if (it == map_.end()) return std::nullopt;
    return it->second;
  }
  void store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) override {
    std::lock_guard lock(mutex_);
    map_[x(0)] = y;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return map_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::map<double, Eigen::VectorXd> map_;
};

uq::mpi::Session& session() {
  static uq::mpi::Session s(nullptr, nullptr);
  return s;
}

bool bitwise_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// The threaded result with each failure's message as the MPI run tags it.
bool same_failures(const uq::BatchResult& threaded, const uq::BatchResult& spread) {
  if (threaded.failures.size() != spread.failures.size()) return false;
  for (std::size_t k = 0; k < threaded.failures.size(); ++k) {
    if (threaded.failures[k].index != spread.failures[k].index) return false;
    if (spread.failures[k].message.rfind(threaded.failures[k].message, 0) != 0) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("next_chunk shares out every sample in shrinking chunks within bounds", "[mpi]") {
  for (std::size_t n : {1u, 7u, 100u, 10000u}) {
    std::size_t remaining = n, previous = n, chunks = 0;
    while (remaining > 0) {
      const std::size_t c = uq::mpi::next_chunk(remaining, 3, 4, 512);
      REQUIRE(c >= 1);
      REQUIRE(c <= remaining);
      REQUIRE(c <= 512);
      REQUIRE((c >= 4 || c == remaining));
      REQUIRE(c <= previous);
      previous = c;
      remaining -= c;
      ++chunks;
    }
    CHECK(chunks <= n);
  }
  CHECK(uq::mpi::next_chunk(0, 2, 4, 512) == 0);
}

TEST_CASE("the launcher's announced world size is the session's", "[mpi]") {
  // CTest starts this binary under Open MPI's mpirun at 1, 2 and 3 ranks.
  REQUIRE(uq::mpi::launched_by_mpi());
  CHECK(uq::mpi::launched_world_size() == session().size());
}

TEST_CASE("every rank gets the threaded outcomes bit for bit", "[mpi]") {
  const auto& s = session();
  uq::mpi::Executor executor(s, 1);
  const Eigen::MatrixXd x = uneven_inputs(301);

  uq::BatchOptions threaded_options;
  threaded_options.threads = 2;
  const auto threaded = uq::evaluate_batch(uneven_model, x, threaded_options);
  REQUIRE(threaded.failures.size() == 8);  // ids 5, 42, ..., 264

  uq::BatchOptions spread_options;
  spread_options.executor = &executor;
  std::size_t last = 0, calls = 0;
  spread_options.progress = [&](std::size_t done, std::size_t total) {
    CHECK(done > last);
    CHECK(total == 301);
    last = done;
    ++calls;
  };
  const auto spread = uq::evaluate_batch(uneven_model, x, spread_options);
  CHECK(bitwise_equal(threaded.outputs.array().isNaN().select(0.0, threaded.outputs),
                      spread.outputs.array().isNaN().select(0.0, spread.outputs)));
  CHECK(same_failures(threaded, spread));
  CHECK(spread.evaluated == 301);
  if (s.size() > 1 && !spread.failures.empty()) {
    CHECK(spread.failures.front().message.find("[MPI rank ") != std::string::npos);
  }
  if (s.rank() == 0) {
    CHECK(last == 301);  // progress is rank 0's, and reaches the total
  } else {
    CHECK(calls == (s.size() > 1 ? 0u : calls));
  }
}

TEST_CASE("rank 0's cache answers for every rank and receives every flight", "[mpi]") {
  const auto& s = session();
  uq::mpi::Executor executor(s, 1);
  const Eigen::MatrixXd x = uneven_inputs(120);
  MemoryCache cache;
  uq::BatchOptions options;
  options.executor = &executor;
  options.cache = &cache;  // every rank passes one; the executor uses rank 0's alone
  const auto first = uq::evaluate_batch(uneven_model, x, options);
  CHECK(first.cached == 0);
  const std::size_t stored = cache.size();
  if (s.rank() == 0) {
    CHECK(stored == 120 - first.failures.size());
  } else if (s.size() > 1) {
    CHECK(stored == 0);
  }
  const auto second = uq::evaluate_batch(uneven_model, x, options);
  // Every rank learns which samples rank 0's cache answered.
  CHECK(second.cached == 120 - first.failures.size());
  CHECK(bitwise_equal(first.outputs.array().isNaN().select(0.0, first.outputs),
                      second.outputs.array().isNaN().select(0.0, second.outputs)));
}
