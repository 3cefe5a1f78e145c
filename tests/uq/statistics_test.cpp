#include "uq/statistics.hpp"

#include <algorithm>
#include <cmath>

#include "test_support.hpp"
#include "uq/design.hpp"
#include "uq/distribution.hpp"

namespace {

using namespace gsashape::uq;
using Catch::Matchers::Contains;
using gsashape::test::kEps;

TEST_CASE("moments of 1..n are exact", "[statistics]") {
  const int n = 1001;
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(n, 1.0, n);
  const MomentEstimate m = estimate_moments(y);
  CHECK_NEAR(m.mean, (n + 1) / 2.0, 64 * kEps * n);
  CHECK_NEAR(m.std, std::sqrt(n * (n + 1) / 12.0), 64 * kEps * n);
  CHECK(m.mean_ci.contains(m.mean));
  CHECK(m.std_ci.contains(m.std));
  const QuantileEstimate q = estimate_quantile(y, 0.5);
  CHECK(q.value == 501.0);
  CHECK(q.ci.contains(501.0));
  CHECK(estimate_quantile(y, 0.0).value == 1.0);
  CHECK(estimate_quantile(y, 1.0).value == n);
}

TEST_CASE("central moments merged part by part are those of the whole sample",
          "[statistics][stream]") {
  // Integers 1..n shifted by 1e6: the raw sums would lose the spread to the
  // offset; the pairwise merge keeps it. Exact moments of 1..n about the mean:
  // M2 = n (n^2 - 1) / 12, M3 = 0 (symmetric), M4 = n (n^2 - 1) (3 n^2 - 7) / 240.
  const int n = 1001;
  const double offset = 1e6;
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(n, 1.0, n).array() + offset;
  CentralMoments merged;
  for (int start = 0, len = 1; start < n; start += len, len = 2 * len + 3) {
    const int m = std::min(len, n - start);
    merged.merge(CentralMoments::of(y.segment(start, m)));
  }
  const double nn = n, m2 = nn * (nn * nn - 1) / 12,
               m4 = nn * (nn * nn - 1) * (3 * nn * nn - 7) / 240;
  CHECK(merged.n == static_cast<std::size_t>(n));
  // Each merge moves the mean by rounding of |mean| (1e6) at most: n eps |mean| bounds all.
  CHECK_NEAR(merged.mean, offset + (nn + 1) / 2, nn * kEps * offset);
  CHECK_NEAR(merged.m2, m2, 64 * kEps * nn * m2);
  CHECK_NEAR(merged.m3, 0.0, 64 * kEps * nn * std::pow(m2, 1.5));
  CHECK_NEAR(merged.m4, m4, 64 * kEps * nn * m4);
  const MomentEstimate whole = estimate_moments(y), parts = estimate_moments(merged);
  CHECK_NEAR(parts.std, whole.std, 64 * kEps * nn * whole.std);
  CHECK_NEAR(parts.std_ci.hi, whole.std_ci.hi, 64 * kEps * nn * whole.std_ci.hi);
  // An empty part changes nothing; merging into an empty summary copies.
  CentralMoments copy;
  copy.merge(merged);
  copy.merge(CentralMoments{});
  CHECK(copy.m4 == merged.m4);
  CHECK_THROWS_WITH(estimate_moments(CentralMoments::of(y.head(1))), Contains("samples = 1"));
}

// Coverage over R independent replicates: the count of hits is Binomial(R, c),
// sd sqrt(R c (1-c)). kBand = 4 sd around the nominal, plus for the
// asymptotic std interval an allowance for its O(1/n) undercoverage.
TEST_CASE("the intervals cover at their nominal rate", "[statistics]") {
  const int reps = 400, n = 200;
  const double c = 0.95;
  const double band = 4 * std::sqrt(c * (1 - c) / reps);  // 0.044
  // Skewed data (gamma, shape 4) so the CLT and the distribution-free std interval are tested.
  const Distribution law = Distribution::gamma(4.0, 1.0);
  const Eigen::MatrixXd u =
      monte_carlo_design(static_cast<std::size_t>(n), static_cast<std::size_t>(reps), 77);
  const double median = law.quantile(0.5);
  int mean_hits = 0, std_hits = 0, q_hits = 0;
  for (int r = 0; r < reps; ++r) {
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) y(i) = law.quantile(u(i, r));
    const MomentEstimate m = estimate_moments(y, c);
    mean_hits += m.mean_ci.contains(law.mean());
    std_hits += m.std_ci.contains(law.stddev());
    q_hits += estimate_quantile(y, 0.5, c).ci.contains(median);
  }
  CHECK(std::abs(mean_hits / double(reps) - c) < band);
  CHECK(std::abs(std_hits / double(reps) - c) < band + 0.02);
  // The order-statistic interval is conservative: coverage >= c up to noise.
  CHECK(q_hits / double(reps) > c - band);
}

TEST_CASE("bad statistics input throws naming the field", "[statistics]") {
  CHECK_THROWS_WITH(estimate_moments(Eigen::VectorXd::Ones(1)), Contains("samples"));
  CHECK_THROWS_WITH(estimate_moments(Eigen::VectorXd::Ones(5), 1.5), Contains("confidence"));
  CHECK_THROWS_WITH(estimate_quantile(Eigen::VectorXd::Ones(5), 2.0), Contains("p ="));
  Eigen::VectorXd bad = Eigen::VectorXd::Ones(5);
  bad(2) = std::nan("");
  CHECK_THROWS_WITH(estimate_moments(bad), Contains("samples"));
}

}  // namespace
