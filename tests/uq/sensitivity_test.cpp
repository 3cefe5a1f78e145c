#include "uq/sensitivity.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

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

TEST_CASE("Ishigami indices fall inside their own intervals, which shrink like 1/sqrt(N)",
          "[sensitivity]") {
  // Exact values (a = 7, b = 0.1), to the 4 decimals of the literature; the
  // intervals are far wider than the rounding.
  const double first[] = {0.3139, 0.4424, 0.0};
  const double total[] = {0.5576, 0.4424, 0.2437};
  const double shapley[] = {0.4357, 0.4424, 0.1218};
  const std::size_t n = 4096;
  const auto r = estimate_sensitivity(ishigami, ishigami_inputs(),
                                      options(n, 20251214, DesignKind::kMonteCarlo));
  REQUIRE(r.ok());
  CHECK(r.model_runs == 8 * n);  // N 2^d with d = 3
  const auto& o = r.outputs.at(0);
  for (int i = 0; i < 3; ++i) {
    check_covers(o.first[i], first[i]);
    check_covers(o.total[i], total[i]);
    check_covers(o.shapley[i], shapley[i]);
  }
  // Efficiency: the Shapley effects sum to 1 by construction (telescoping).
  CHECK_NEAR(o.shapley[0].value + o.shapley[1].value + o.shapley[2].value, 1.0, 64 * kEps);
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
    check_covers(o4.first[i], first[i]);
    check_covers(o4.total[i], total[i]);
    check_covers(o4.shapley[i], shapley[i]);
  }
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

TEST_CASE("sensitivity results are bit-identical with 1 and 2 threads", "[sensitivity]") {
  auto one = options(512, 3, DesignKind::kSobol), two = one;
  one.batch.threads = 1;
  two.batch.threads = 2;
  const auto r1 = estimate_sensitivity(ishigami, ishigami_inputs(), one);
  const auto r2 = estimate_sensitivity(ishigami, ishigami_inputs(), two);
  REQUIRE(r1.ok());
  REQUIRE(r2.ok());
  const auto &o1 = r1.outputs[0], &o2 = r2.outputs[0];
  CHECK(o1.moments.mean == o2.moments.mean);
  CHECK(o1.moments.std == o2.moments.std);
  for (int i = 0; i < 3; ++i) {
    CHECK(o1.first[i].value == o2.first[i].value);
    CHECK(o1.first[i].std_error == o2.first[i].std_error);
    CHECK(o1.total[i].value == o2.total[i].value);
    CHECK(o1.shapley[i].value == o2.shapley[i].value);
    CHECK(o1.shapley[i].ci.lo == o2.shapley[i].ci.lo);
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
}
