#include "uq/batch.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "test_support.hpp"
#include "uq/design.hpp"

namespace {

using namespace gsashape::uq;
using Catch::Matchers::Contains;

// A model whose result depends on its input only, with enough floating-point
// work that a race or a reordering would show.
Eigen::VectorXd wiggle(const Eigen::Ref<const Eigen::VectorXd>& x) {
  double s = 0.0;
  for (int k = 1; k <= 200; ++k) s += std::sin(k * x(0)) * std::cos(x(1) / k);
  return Eigen::Vector2d(s, x.squaredNorm());
}

// An in-memory cache keyed by the exact input bits.
class MapCache : public BatchCache {
 public:
  std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd& x) const override {
    std::lock_guard lock(mutex_);
    const auto it = map_.find(key(x));
    if (it == map_.end()) return std::nullopt;
    return it->second;
  }
  void store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) override {
    std::lock_guard lock(mutex_);
    map_[key(x)] = y;
    ++stores;
  }
  std::size_t stores = 0;

 private:
  static std::vector<double> key(const Eigen::VectorXd& x) {
    return std::vector<double>(x.data(), x.data() + x.size());
  }
  mutable std::mutex mutex_;
  std::map<std::vector<double>, Eigen::VectorXd> map_;
};

TEST_CASE("results are bit-identical with 1 and 2 threads", "[batch]") {
  const Eigen::MatrixXd x = monte_carlo_design(500, 2, 3);
  BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BatchResult r1 = evaluate_batch(wiggle, x, one);
  const BatchResult r2 = evaluate_batch(wiggle, x, two);
  REQUIRE(r1.ok());
  REQUIRE(r2.ok());
  CHECK(r1.outputs.rows() == 500);
  CHECK(r1.outputs.cols() == 2);
  CHECK(r1.outputs == r2.outputs);  // exact equality on purpose
  CHECK(r1.evaluated == 500);
  CHECK(r1.outputs(7, 1) == x.row(7).squaredNorm());
}

TEST_CASE("a throwing or non-finite sample is a reported failure, not a dropped row", "[batch]") {
  const Eigen::MatrixXd x = Eigen::VectorXd::LinSpaced(20, 0.0, 19.0);
  const Model model = [](const Eigen::Ref<const Eigen::VectorXd>& v) -> Eigen::VectorXd {
    const int i = static_cast<int>(v(0));
    if (i % 7 == 3) throw std::runtime_error("integrator gave up at sample " + std::to_string(i));
    if (i == 5) return Eigen::VectorXd::Constant(1, std::nan(""));
    if (i == 6) return Eigen::VectorXd::Zero(2);
    return Eigen::VectorXd::Constant(1, 2.0 * i);
  };
  BatchOptions opt;
  opt.threads = 2;
  const BatchResult r = evaluate_batch(model, x, opt);
  CHECK_FALSE(r.ok());
  REQUIRE(r.failures.size() == 5);  // 3, 5, 6, 10, 17
  CHECK(r.failures[0].index == 3);
  CHECK_THAT(r.failures[0].message, Contains("sample 3"));
  CHECK(r.failures[1].index == 5);
  CHECK_THAT(r.failures[1].message, Contains("non-finite"));
  CHECK(r.failures[2].index == 6);
  CHECK_THAT(r.failures[2].message, Contains("2 outputs, expected 1"));
  CHECK(r.failures[3].index == 10);
  CHECK(r.failures[4].index == 17);
  CHECK(std::isnan(r.outputs(3, 0)));
  CHECK(r.outputs(4, 0) == 8.0);
  CHECK(r.evaluated == 20);
}

TEST_CASE("progress counts every sample exactly once, in increasing order", "[batch]") {
  const Eigen::MatrixXd x = monte_carlo_design(300, 2, 5);
  std::vector<std::size_t> seen;
  BatchOptions opt;
  opt.threads = 2;
  opt.progress = [&](std::size_t done, std::size_t total) {
    CHECK(total == 300);
    seen.push_back(done);
  };
  evaluate_batch(wiggle, x, opt);
  REQUIRE(seen.size() == 300);
  for (std::size_t i = 0; i < seen.size(); ++i) CHECK(seen[i] == i + 1);
}

TEST_CASE("a cache answers finished samples and gives identical outputs", "[batch]") {
  const Eigen::MatrixXd x = monte_carlo_design(200, 2, 9);
  MapCache cache;
  BatchOptions opt;
  opt.threads = 2;
  opt.cache = &cache;
  // First run: only half the design, as if the study had been interrupted.
  const BatchResult half = evaluate_batch(wiggle, x.topRows(100), opt);
  CHECK(half.evaluated == 100);
  CHECK(cache.stores == 100);
  const BatchResult full = evaluate_batch(wiggle, x, opt);
  CHECK(full.cached == 100);
  CHECK(full.evaluated == 100);
  const BatchResult fresh = evaluate_batch(wiggle, x, BatchOptions{});
  CHECK(full.outputs == fresh.outputs);
}

TEST_CASE("a failing cache stops the batch and is rethrown", "[batch]") {
  struct Broken : BatchCache {
    std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd&) const override {
      return std::nullopt;
    }
    void store(const Eigen::VectorXd&, const Eigen::VectorXd&) override {
      throw std::runtime_error("disk full");
    }
  } broken;
  BatchOptions opt;
  opt.cache = &broken;
  CHECK_THROWS_WITH(evaluate_batch(wiggle, monte_carlo_design(10, 2, 1), opt), "disk full");
}

TEST_CASE("an empty design throws naming the inputs", "[batch]") {
  CHECK_THROWS_WITH(evaluate_batch(wiggle, Eigen::MatrixXd(0, 2)), Contains("inputs"));
}

}  // namespace

TEST_CASE("BatchOptions::validate accepts every setting (0 threads = all cores, no cache)") {
  BatchOptions o;
  CHECK_NOTHROW(o.validate());
  o.threads = 3;
  CHECK_NOTHROW(o.validate());
}
