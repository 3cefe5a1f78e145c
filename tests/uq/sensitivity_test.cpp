#include "uq/sensitivity.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "test_support.hpp"

namespace {

using namespace gsashape::uq;
using Catch::Matchers::Contains;
using gsashape::test::kEps;

constexpr double kPi = std::numbers::pi;

// Nine (or more) indices are checked against their intervals at one seed;
// Bonferroni: each at 1 - 0.05 / 10 keeps the joint level at 95 %.
constexpr double kJointConfidence = 0.995;

Eigen::VectorXd ishigami(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const double a = 7.0, b = 0.1;
  return Eigen::VectorXd::Constant(
      1, std::sin(x(0)) + a * std::pow(std::sin(x(1)), 2) + b * std::pow(x(2), 4) * std::sin(x(0)));
}

JointDistribution ishigami_inputs() {
  const auto u = Distribution::uniform(-kPi, kPi);
  return JointDistribution({"x1", "x2", "x3"}, {u, u, u});
}

SensitivityOptions options(std::size_t n, std::uint64_t seed, DesignKind design) {
  SensitivityOptions o;
  o.samples = n;
  o.seed = seed;
  o.design = design;
  o.confidence = kJointConfidence;
  o.batch.threads = 2;
  return o;
}

void check_covers(const IndexEstimate& e, double exact) {
  INFO("estimate " << e.value << " +- " << e.std_error << ", interval [" << e.ci.lo << ", "
                   << e.ci.hi << "], exact " << exact);
  CHECK(e.ci.contains(exact));
}

// Exact Ishigami indices (a = 7, b = 0.1), to the 4 decimals of the
// literature; the intervals are far wider than the rounding.
constexpr double kIshigamiFirst[] = {0.3139, 0.4424, 0.0};
constexpr double kIshigamiTotal[] = {0.5576, 0.4424, 0.2437};
constexpr double kIshigamiShapley[] = {0.4357, 0.4424, 0.1218};

void check_ishigami(const OutputSensitivity& o) {
  for (int i = 0; i < 3; ++i) {
    check_covers(o.first[i], kIshigamiFirst[i]);
    check_covers(o.total[i], kIshigamiTotal[i]);
    check_covers(o.shapley[i], kIshigamiShapley[i]);
  }
  // Efficiency: the Shapley effects sum to 1 by construction (telescoping).
  CHECK_NEAR(o.shapley[0].value + o.shapley[1].value + o.shapley[2].value, 1.0, 64 * kEps);
}

TEST_CASE("Ishigami indices fall inside their own intervals, which shrink like 1/sqrt(N)",
          "[sensitivity]") {
  const std::size_t n = 4096;
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(),
                                      options(n, 20251214, DesignKind::kMonteCarlo));
  REQUIRE(r.ok());
  CHECK(r.model_runs == 8 * n);  // N 2^d with d = 3
  const auto& o = r.outputs.at(0);
  check_ishigami(o);
  // Ishigami variance: a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2.
  const double var = 49.0 / 8 + 0.1 * std::pow(kPi, 4) / 5 + 0.01 * std::pow(kPi, 8) / 18 + 0.5;
  CHECK(o.moments.std_ci.contains(std::sqrt(var)));
  CHECK(o.moments.mean_ci.contains(3.5));  // E = a / 2

  // 4N: every interval narrows by sqrt(4) = 2. The delta-method standard
  // error is itself an estimate: its relative error is about
  // sqrt((kurtosis - 1) / (4 N)) of the per-row terms, ~3.5 % at N = 4096 for
  // the heavy-tailed Jansen terms (kurtosis ~ 20), so the ratio of the two
  // widths has a relative sd ~ 4 %; the band 2 +- 0.25 is 3 sd.
  const auto r4 = estimate_sensitivity(ishigami, ishigami_inputs(),
                                       options(4 * n, 20251215, DesignKind::kMonteCarlo));
  REQUIRE(r4.ok());
  const auto& o4 = r4.outputs.at(0);
  for (int i = 0; i < 3; ++i) {
    for (auto [w, w4] : {std::pair{o.first[i].ci.width(), o4.first[i].ci.width()},
                         std::pair{o.total[i].ci.width(), o4.total[i].ci.width()},
                         std::pair{o.shapley[i].ci.width(), o4.shapley[i].ci.width()}}) {
      INFO("input " << i << ": widths " << w << " and " << w4);
      CHECK(w / w4 > 1.75);
      CHECK(w / w4 < 2.25);
    }
  }
  check_ishigami(o4);
}

TEST_CASE("linear model: Shapley, first and total indices are the variance shares",
          "[sensitivity]") {
  // Y = sum beta_j X_j, independent: Sh_j = S_j = S_Tj = beta_j^2 s_j^2 / sum.
  const Eigen::Vector3d beta(1.0, 2.0, 3.0);
  const JointDistribution in({"a", "b", "c"},
                             {Distribution::normal(0.0, 1.0), Distribution::uniform(-1.0, 1.0),
                              Distribution::normal(2.0, 0.5)});
  const Eigen::Vector3d s2(1.0, 1.0 / 3.0, 0.25);
  const Eigen::Vector3d share =
      beta.cwiseProduct(beta).cwiseProduct(s2) / beta.cwiseProduct(beta).cwiseProduct(s2).sum();
  const Model model = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return Eigen::VectorXd::Constant(1, beta.dot(x));
  };
  const auto r = estimate_sensitivity(model, in, options(4096, 5, DesignKind::kLatinHypercube));
  REQUIRE(r.ok());
  const auto& o = r.outputs.at(0);
  for (int j = 0; j < 3; ++j) {
    check_covers(o.first[j], share(j));
    check_covers(o.total[j], share(j));
    check_covers(o.shapley[j], share(j));
    // Additive model: the Jansen total is exact row by row only up to noise,
    // but S_j <= Sh_j <= S_Tj holds within the intervals.
    CHECK(o.first[j].ci.lo <= o.shapley[j].ci.hi);
    CHECK(o.shapley[j].ci.lo <= o.total[j].ci.hi);
  }
  CHECK(o.moments.mean_ci.contains(beta(2) * 2.0));
  // Y is symmetric about its mean 6, so the median is 6.
  REQUIRE(o.quantiles.size() == 3);
  CHECK(o.quantiles[1].p == 0.5);
  CHECK(o.quantiles[1].ci.contains(6.0));
  CHECK(o.quantiles[0].value < o.quantiles[1].value);
  CHECK(o.quantiles[1].value < o.quantiles[2].value);
}

TEST_CASE("Sobol g-function a = (0, 1, 4.5, 9) with a Sobol' design", "[sensitivity]") {
  const Eigen::Vector4d a(0.0, 1.0, 4.5, 9.0);
  const Model g = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    double p = 1.0;
    for (int i = 0; i < 4; ++i) p *= (std::abs(4.0 * x(i) - 2.0) + a(i)) / (1.0 + a(i));
    return Eigen::VectorXd::Constant(1, p);
  };
  const auto u = Distribution::uniform(0.0, 1.0);
  const JointDistribution in({"x1", "x2", "x3", "x4"}, {u, u, u, u});
  // Analytic: V_i = 1 / (3 (1 + a_i)^2); closed V_u = prod_{i in u} (1 + V_i) - 1.
  Eigen::Vector4d vi;
  for (int i = 0; i < 4; ++i) vi(i) = 1.0 / (3.0 * (1.0 + a(i)) * (1.0 + a(i)));
  auto closed = [&](unsigned mask) {
    double p = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (mask & (1u << i)) p *= 1.0 + vi(i);
    }
    return p - 1.0;
  };
  const double v = closed(15u);
  const double fact[] = {1, 1, 2, 6, 24};
  const auto r = estimate_sensitivity(g, in, options(4096, 99, DesignKind::kSobol));
  REQUIRE(r.ok());
  CHECK(r.model_runs == 16 * 4096);
  const auto& o = r.outputs.at(0);
  CHECK(o.moments.mean_ci.contains(1.0));
  for (int i = 0; i < 4; ++i) {
    double sh = 0.0;  // exact Shapley effect from the analytic closed variances
    for (unsigned mask = 0; mask < 16; ++mask) {
      if (mask & (1u << i)) continue;
      const int k = __builtin_popcount(mask);
      sh += fact[k] * fact[3 - k] / fact[4] * (closed(mask | (1u << i)) - closed(mask));
    }
    check_covers(o.first[i], vi(i) / v);
    check_covers(o.total[i], vi(i) * (1.0 + v) / (1.0 + vi(i)) / v);
    check_covers(o.shapley[i], sh / v);
  }
}

void check_bit_identical(const IndexEstimate& a, const IndexEstimate& b) {
  CHECK(a.value == b.value);
  CHECK(a.std_error == b.std_error);
  CHECK(a.ci.lo == b.ci.lo);
  CHECK(a.ci.hi == b.ci.hi);
}

TEST_CASE("sensitivity results are bit-identical with 1 and 2 threads, in memory and streamed",
          "[sensitivity][stream]") {
  for (std::size_t chunk : {1000u, 96u}) {  // one chunk; 11 chunks, the last of 40
    INFO("chunk_rows = " << chunk);
    auto one = options(1000, 3, DesignKind::kSobol), two = one;
    one.chunk_rows = two.chunk_rows = chunk;
    one.batch.threads = 1;
    two.batch.threads = 2;
    const auto r1 = estimate_sensitivity(ishigami, ishigami_inputs(), one);
    const auto r2 = estimate_sensitivity(ishigami, ishigami_inputs(), two);
    REQUIRE(r1.ok());
    REQUIRE(r2.ok());
    CHECK(r1.chunks == (chunk == 96 ? 11 : 1));
    const auto &o1 = r1.outputs[0], &o2 = r2.outputs[0];
    CHECK(o1.moments.mean == o2.moments.mean);
    CHECK(o1.moments.std == o2.moments.std);
    CHECK(o1.moments.std_ci.lo == o2.moments.std_ci.lo);
    CHECK(o1.variance == o2.variance);
    for (std::size_t k = 0; k < o1.quantiles.size(); ++k) {
      CHECK(o1.quantiles[k].value == o2.quantiles[k].value);
    }
    for (int i = 0; i < 3; ++i) {
      check_bit_identical(o1.first[i], o2.first[i]);
      check_bit_identical(o1.total[i], o2.total[i]);
      check_bit_identical(o1.shapley[i], o2.shapley[i]);
    }
  }
}

TEST_CASE("without Shapley the cost is N (d + 2) runs", "[sensitivity]") {
  auto o = options(64, 1, DesignKind::kMonteCarlo);
  o.shapley = false;
  CHECK(model_runs(64, 3, false) == 64 * 5);
  CHECK(model_runs(64, 3, true) == 64 * 8);
  CHECK(model_runs(64, 2, true) == 64 * 4);
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  CHECK(r.model_runs == 64 * 5);
  CHECK(r.outputs.at(0).shapley.empty());
  CHECK(r.outputs.at(0).total.size() == 3);
}

TEST_CASE("failed runs are reported and drop their design row", "[sensitivity]") {
  const Model flaky = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (x(0) > 3.0) throw std::runtime_error("diverged");
    return ishigami(x);
  };
  const auto r =
      estimate_sensitivity(flaky, ishigami_inputs(), options(256, 8, DesignKind::kMonteCarlo));
  CHECK_FALSE(r.ok());
  CHECK_FALSE(r.failures.empty());
  CHECK(r.rows_used < 256);
  CHECK(r.rows_used > 100);
  CHECK(r.failures[0].message == "diverged");
  CHECK(r.outputs.size() == 1);
}

// ---- Streamed runs (samples > chunk_rows) ----

// Rounding bounds for a streamed run against the same run in memory. With u =
// eps / 2, a mean of n terms bounded by P is computed by either path within
// n u P (recursive summation, Higham's gamma_n), so each index R = mean(p) /
// mean(q) of the two paths differs by at most 2 n u P (1 + |R|) / mean(q).
// Every Ishigami term (p, q, a Jansen term, a Shapley combination, whose
// weights sum to at most 2) is bounded by P = 2 (2 ymax)^2 with |y| <= ymax =
// 1 + a + b pi^4.
constexpr double kUnitRoundoff = kEps / 2;
const double kIshigamiMax = 1.0 + 7.0 + 0.1 * std::pow(kPi, 4);
const double kIshigamiTerm = 2.0 * 4.0 * kIshigamiMax * kIshigamiMax;

double index_tolerance(std::size_t n, double r, double variance) {
  return 2.0 * static_cast<double>(n) * kUnitRoundoff * kIshigamiTerm * (1.0 + std::abs(r)) /
         variance;
}

// se^2 = ss / (n (n - 1) V^2) with ss = sum (p - R q)^2. In memory ss is a sum
// of n squares of terms below 2P; streamed it is w' C w over F features with
// |w_k| <= 3 (1, R and the shift's share) and co-moments of terms below 2P:
// each within n u F^2 9 (2P)^2 of the exact sum, so se differs by at most
// 2 n u 36 F^2 P^2 / (2 se n (n - 1) V^2) = 36 u F^2 P^2 / (se (n - 1) V^2).
double se_tolerance(std::size_t n, std::size_t features, double se, double variance) {
  const double f = static_cast<double>(features);
  return 36.0 * kUnitRoundoff * f * f * kIshigamiTerm * kIshigamiTerm /
         (se * (static_cast<double>(n) - 1.0) * variance * variance);
}

void check_same_to_rounding(const SensitivityResult& held, const SensitivityResult& streamed) {
  REQUIRE(held.ok());
  REQUIRE(streamed.ok());
  CHECK(held.rows_used == streamed.rows_used);
  CHECK(held.model_runs == streamed.model_runs);
  const std::size_t n = held.rows_used;
  const auto &h = held.outputs.at(0), &s = streamed.outputs.at(0);
  const double v = h.variance;
  // The mean and the pooled variance are means of terms below ymax and P.
  CHECK_NEAR(s.moments.mean, h.moments.mean, 4.0 * n * kUnitRoundoff * kIshigamiMax);
  CHECK_NEAR(s.variance, v, 4.0 * n * kUnitRoundoff * kIshigamiTerm);
  CHECK_NEAR(s.moments.std, h.moments.std, 4.0 * n * kUnitRoundoff * kIshigamiTerm / h.moments.std);
  const std::size_t d = h.first.size();
  // Features: 3 + 2 per first-order and Shapley index + 1 per total index.
  const std::size_t features = 3 + 2 * (h.first.size() + h.shapley.size()) + d;
  auto same = [&](const IndexEstimate& a, const IndexEstimate& b) {
    CHECK_NEAR(b.value, a.value, index_tolerance(n, a.value, v));
    CHECK_NEAR(b.std_error, a.std_error, se_tolerance(n, features, a.std_error, v));
  };
  REQUIRE(s.first.size() == d);
  REQUIRE(s.total.size() == d);
  REQUIRE(s.shapley.size() == h.shapley.size());
  for (std::size_t i = 0; i < d; ++i) {
    same(h.first[i], s.first[i]);
    same(h.total[i], s.total[i]);
    if (!h.shapley.empty()) same(h.shapley[i], s.shapley[i]);
  }
}

TEST_CASE("a run streamed in chunks equals the run held in memory, to rounding",
          "[sensitivity][stream]") {
  for (auto design : {DesignKind::kMonteCarlo, DesignKind::kLatinHypercube, DesignKind::kSobol}) {
    for (bool shapley : {true, false}) {
      INFO(to_string(design) << (shapley ? " with" : " without") << " Shapley");
      // 3000 rows: 11 full chunks of 256 and a last one of 184.
      auto held = options(3000, 17, design);
      held.shapley = shapley;
      held.quantile_rows = 0;  // every row: the quantiles must then be identical
      auto streamed = held;
      streamed.chunk_rows = 256;
      held.chunk_rows = 3000;
      const auto a = estimate_sensitivity(ishigami, ishigami_inputs(), held);
      const auto b = estimate_sensitivity(ishigami, ishigami_inputs(), streamed);
      CHECK(a.chunks == 1);
      CHECK(b.chunks == 12);
      check_same_to_rounding(a, b);
      CHECK(b.quantile_rows == 3000);
      for (std::size_t k = 0; k < a.outputs[0].quantiles.size(); ++k) {
        CHECK(a.outputs[0].quantiles[k].value == b.outputs[0].quantiles[k].value);
        CHECK(a.outputs[0].quantiles[k].ci.lo == b.outputs[0].quantiles[k].ci.lo);
      }
    }
  }
}

TEST_CASE("a run of one chunk is the in-memory estimate, bit for bit", "[sensitivity][stream]") {
  // At samples <= chunk_rows nothing streams: estimate_sensitivity is the
  // stacked design, one batch and sensitivity_from_outputs.
  auto o = options(500, 4, DesignKind::kMonteCarlo);
  o.chunk_rows = 500;
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  const Eigen::MatrixXd x = pick_freeze_inputs(ishigami_inputs(), o);
  const auto y = evaluate_batch(ishigami, x, o.batch).outputs;
  const auto direct = sensitivity_from_outputs(y, 3, o);
  REQUIRE(r.ok());
  CHECK(r.chunks == 1);
  const auto &a = r.outputs[0], &b = direct.outputs[0];
  CHECK(a.moments.std == b.moments.std);
  for (int i = 0; i < 3; ++i) {
    CHECK(a.first[i].value == b.first[i].value);
    CHECK(a.total[i].std_error == b.total[i].std_error);
    CHECK(a.shapley[i].ci.hi == b.shapley[i].ci.hi);
  }
}

TEST_CASE("streamed Ishigami and linear indices still cover the exact values",
          "[sensitivity][stream]") {
  auto o = options(4096, 20251214, DesignKind::kMonteCarlo);
  o.chunk_rows = 1000;  // 4 full chunks and one of 96
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  REQUIRE(r.ok());
  CHECK(r.chunks == 5);
  check_ishigami(r.outputs.at(0));  // efficiency too: the Shapley numerators telescope to q

  // Y = 2 X1 + X2 with X uniform(0, 1): S = ST = Sh = (0.8, 0.2), and the
  // median is the mean 1.5 (symmetric), from the quantile rows kept.
  const JointDistribution in({"a", "b"},
                             {Distribution::uniform(0.0, 1.0), Distribution::uniform(0.0, 1.0)});
  const Model linear = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return Eigen::VectorXd::Constant(1, 2.0 * x(0) + x(1));
  };
  auto lo = options(5000, 9, DesignKind::kLatinHypercube);
  lo.chunk_rows = 700;
  lo.quantile_rows = 1000;
  const auto l = estimate_sensitivity(linear, in, lo);
  REQUIRE(l.ok());
  CHECK(l.quantile_rows == 1000);
  const auto& lin = l.outputs.at(0);
  for (int j = 0; j < 2; ++j) {
    const double share = j == 0 ? 0.8 : 0.2;
    check_covers(lin.first[j], share);
    check_covers(lin.total[j], share);
    check_covers(lin.shapley[j], share);
  }
  CHECK(lin.moments.mean_ci.contains(1.5));
  CHECK(lin.quantiles.at(1).ci.contains(1.5));
}

TEST_CASE("a streamed run takes its quantiles from the first quantile_rows complete rows",
          "[sensitivity][stream]") {
  auto o = options(900, 21, DesignKind::kMonteCarlo);
  o.chunk_rows = 128;
  o.quantile_rows = 300;  // spans three chunks
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  REQUIRE(r.ok());
  CHECK(r.quantile_rows == 300);
  // The same values from the whole design: rows 0..299 of A and of B.
  auto whole = o;
  whole.chunk_rows = 900;
  const Eigen::MatrixXd x = pick_freeze_inputs(ishigami_inputs(), whole);
  const Eigen::MatrixXd y = evaluate_batch(ishigami, x, whole.batch).outputs;
  Eigen::VectorXd pooled(600);
  pooled << y.col(0).segment(0, 300), y.col(0).segment(900, 300);
  for (std::size_t k = 0; k < o.quantile_levels.size(); ++k) {
    const auto q = estimate_quantile(pooled, o.quantile_levels[k], o.confidence);
    CHECK(r.outputs[0].quantiles[k].value == q.value);
    CHECK(r.outputs[0].quantiles[k].ci.lo == q.ci.lo);
    CHECK(r.outputs[0].quantiles[k].ci.hi == q.ci.hi);
  }
}

// Runs every batch on this process's threads, recording the largest batch
// and how many there were: what a streamed run holds at once.
class RecordingExecutor : public BatchExecutor {
 public:
  std::vector<SampleOutcome> execute(const Model& model,
                                     const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                     const BatchOptions& options) override {
    largest = std::max(largest, static_cast<std::size_t>(inputs.rows()));
    ++batches;
    std::vector<std::size_t> all(static_cast<std::size_t>(inputs.rows()));
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return run_samples(model, inputs, all, options.threads, options.cache, options.progress);
  }
  std::size_t largest = 0, batches = 0;
};

TEST_CASE("the chunk size bounds every batch the model sees, and progress spans the run",
          "[sensitivity][stream][bounded]") {
  RecordingExecutor executor;
  auto o = options(2000, 6, DesignKind::kMonteCarlo);
  o.chunk_rows = 300;
  o.batch.executor = &executor;
  std::size_t last = 0, calls = 0, total_seen = 0;
  bool increasing = true;
  o.batch.progress = [&](std::size_t done, std::size_t total) {
    increasing = increasing && done > last && done <= total;
    last = done;
    total_seen = total;
    ++calls;
  };
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  REQUIRE(r.ok());
  const std::size_t blocks = 8;  // 2^3 with Shapley
  CHECK(executor.largest == 300 * blocks);
  CHECK(executor.batches == 7);  // ceil(2000 / 300)
  CHECK(r.chunks == 7);
  CHECK(increasing);
  CHECK(total_seen == 2000 * blocks);
  CHECK(last == 2000 * blocks);  // 100 % at the end, never above
  CHECK(calls == 2000 * blocks);
  CHECK(r.evaluated == 2000 * blocks);
}

TEST_CASE("streamed failures drop their design row and keep the stacked index",
          "[sensitivity][stream]") {
  const Model flaky = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (x(0) > 3.0) throw std::runtime_error("diverged");
    return ishigami(x);
  };
  auto held = options(700, 8, DesignKind::kMonteCarlo), streamed = held;
  held.chunk_rows = 700;
  streamed.chunk_rows = 100;
  const auto a = estimate_sensitivity(flaky, ishigami_inputs(), held);
  const auto b = estimate_sensitivity(flaky, ishigami_inputs(), streamed);
  REQUIRE_FALSE(a.failures.empty());
  CHECK(a.failed == a.failures.size());
  CHECK(b.failed == a.failed);
  CHECK(b.rows_used == a.rows_used);
  REQUIRE(b.failures.size() == a.failures.size());
  for (std::size_t k = 0; k < a.failures.size(); ++k) {
    CHECK(b.failures[k].index == a.failures[k].index);
    CHECK(b.failures[k].message == "diverged");
  }
  REQUIRE(b.outputs.size() == 1);
  CHECK_NEAR(b.outputs[0].moments.mean, a.outputs[0].moments.mean,
             4.0 * a.rows_used * kUnitRoundoff * kIshigamiMax);

  // Only failure_records are kept, the first found; `failed` counts them all.
  streamed.failure_records = 3;
  const auto c = estimate_sensitivity(flaky, ishigami_inputs(), streamed);
  CHECK(c.failed == a.failed);
  REQUIRE(c.failures.size() == 3);
  CHECK(std::is_sorted(c.failures.begin(), c.failures.end(),
                       [](const auto& x, const auto& y) { return x.index < y.index; }));
}

TEST_CASE("a later chunk is judged by the first chunk's output width", "[sensitivity][stream]") {
  // With one thread the calls come in run order: call 801 is the first run
  // of the second chunk (100 rows x 8 blocks per chunk). It returns two
  // outputs; a batch judging by its own first success would reject the
  // other 799 runs of that chunk instead.
  std::atomic<std::size_t> calls{0};
  const Model odd = [&calls](const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (++calls == 801) return Eigen::VectorXd::Zero(2).eval();
    return ishigami(x);
  };
  auto o = options(300, 2, DesignKind::kMonteCarlo);
  o.chunk_rows = 100;
  o.batch.threads = 1;
  const auto r = estimate_sensitivity(odd, ishigami_inputs(), o);
  REQUIRE(r.failures.size() == 1);
  CHECK(r.failures[0].index == 100);  // block 0, row 100
  CHECK_THAT(r.failures[0].message, Contains("2 outputs, expected 1"));
  CHECK(r.rows_used == 299);
}

// An in-memory cache keyed by the exact input bits.
class MapCache : public BatchCache {
 public:
  std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd& x) const override {
    std::lock_guard lock(mutex_);
    const auto it = map_.find(std::vector<double>(x.data(), x.data() + x.size()));
    if (it == map_.end()) return std::nullopt;
    return it->second;
  }
  void store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) override {
    std::lock_guard lock(mutex_);
    map_[std::vector<double>(x.data(), x.data() + x.size())] = y;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::vector<double>, Eigen::VectorXd> map_;
};

TEST_CASE("a streamed run fills and reuses the cache point by point", "[sensitivity][stream]") {
  MapCache cache;
  auto o = options(400, 12, DesignKind::kSobol);
  o.chunk_rows = 64;
  o.batch.cache = &cache;
  const auto first = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  const auto again = estimate_sensitivity(ishigami, ishigami_inputs(), o);
  REQUIRE(first.ok());
  REQUIRE(again.ok());
  CHECK(first.cached == 0);
  CHECK(again.cached == 400 * 8);
  CHECK(again.evaluated == 0);
  CHECK(again.outputs[0].first[1].value == first.outputs[0].first[1].value);
  CHECK(again.outputs[0].shapley[2].std_error == first.outputs[0].shapley[2].std_error);
}

TEST_CASE("bad sensitivity options throw naming the field", "[sensitivity]") {
  CHECK_THROWS_WITH(
      estimate_sensitivity(ishigami, ishigami_inputs(), options(0, 1, DesignKind::kMonteCarlo)),
      Contains("samples"));
  auto o = options(16, 1, DesignKind::kMonteCarlo);
  o.confidence = 1.0;
  CHECK_THROWS_WITH(estimate_sensitivity(ishigami, ishigami_inputs(), o), Contains("confidence"));
}

}  // namespace

TEST_CASE("SensitivityOptions::validate names the field, its value and the expectation") {
  SensitivityOptions o;
  CHECK_NOTHROW(o.validate(2));
  CHECK_THROWS_WITH(o.validate(0), Contains("dimension"));
  CHECK_THROWS_WITH(o.validate(21), Contains("shapley"));
  o.samples = 1;
  CHECK_THROWS_WITH(o.validate(2), Contains("samples = 1"));
  o = {};
  o.confidence = 1.5;
  CHECK_THROWS_WITH(o.validate(2), Contains("confidence"));
  o = {};
  o.quantile_levels = {0.5, 1.2};
  CHECK_THROWS_WITH(o.validate(2), Contains("quantile_levels"));
  o.quantile_levels = {std::numeric_limits<double>::quiet_NaN()};
  CHECK_THROWS_WITH(o.validate(2), Contains("quantile_levels"));
  o = {};
  o.chunk_rows = 0;
  CHECK_THROWS_WITH(o.validate(2), Contains("chunk_rows = 0"));
}
