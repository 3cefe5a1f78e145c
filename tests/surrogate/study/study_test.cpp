#include "surrogate/study/study.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "surrogate/kinked_fixture.hpp"
#include "test_support.hpp"

using namespace gsashape;
using gsashape::test::kEps;

namespace {

using test::kinked::kKink;
using test::kinked::kMean;
using test::kinked::kVarX;
using test::kinked::kVarY;

uq::Model kinked_model() {
  return [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    Eigen::VectorXd y(1);
    y(0) = test::kinked::value(x(0), x(1));
    return y;
  };
}

uq::JointDistribution unit_square() { return test::kinked::square(); }

study::StudyOptions small_options() {
  study::StudyOptions o;
  o.tensor_points = {3, 6, 12};
  o.smolyak_max_level = 3;
  o.design_sizes = {16, 64};
  o.replications = 2;
  o.max_degree = 8;
  o.split_input = 0;
  o.split_at = {kKink};
  o.element_points = {4};
  o.adaptive_budgets = {40, 120};
  o.reference.breaks = {{kKink}, {}};
  o.reference.min_level = 1;
  o.reference.max_level = 3;
  o.reference.points_per_panel = 3;
  return o;
}

// Sums of O(1) terms over ~10^3 reference nodes: 10^4 eps covers their rounding.
constexpr double kExactTol = 1e4 * kEps;

const study::ErrorRow& row_of(const study::StudyResult& r, const std::string& method,
                                std::size_t runs) {
  for (const auto& row : r.rows) {
    if (row.method == method && row.runs == runs) return row;
  }
  FAIL("no row " << method << " at " << runs << " runs");
  return r.rows.front();
}

}  // namespace

TEST_CASE("the quadrature reference is exact on a kink at a panel break and stops refining") {
  const auto o = small_options();
  const auto ref = study::compute_reference(kinked_model(), unit_square(), o);
  REQUIRE(ref.ok());
  CHECK(ref.converged);
  CHECK(ref.history.size() == 2);  // the second level only confirms the first
  CHECK(ref.change <= o.reference.tolerance);
  const auto& s = ref.outputs[0];
  CHECK_NEAR(s.mean, kMean, kExactTol);
  CHECK_NEAR(s.std, std::sqrt(kVarX + kVarY), kExactTol);
  CHECK_NEAR(s.sobol_first[0], kVarX / (kVarX + kVarY), kExactTol);
  CHECK_NEAR(s.sobol_total[1], kVarY / (kVarX + kVarY), kExactTol);
  CHECK_NEAR(s.shapley[0] + s.shapley[1], 1.0, kExactTol);
  CHECK(ref.germ_points.rows() == ref.values.rows());
  CHECK_NEAR(ref.weights.sum(), 1.0, kExactTol);
}

TEST_CASE("a Monte Carlo reference covers the exact mean with its interval") {
  auto o = small_options();
  o.reference.kind = study::ReferenceKind::kMonteCarlo;
  o.reference.mc_runs = 4000;  // N = 1000: the 95% interval is ~0.02 wide here
  o.reference.mc_seed = 7;
  const auto ref = study::compute_reference(kinked_model(), unit_square(), o);
  REQUIRE(ref.ok());
  CHECK(ref.runs == 4000);
  const auto& s = ref.outputs[0];
  // Fails only with the interval's 5% chance for this fixed seed; checked once.
  REQUIRE(s.mean_ci);
  CHECK(s.mean_ci->contains(kMean));
  CHECK(s.mean_ci->width() > 0.0);
}

TEST_CASE("study: PCE error falls with grid size and the multi-element split beats it") {
  const auto o = small_options();
  const auto model = kinked_model();
  const auto inputs = unit_square();
  const auto r = study::run_study(model, inputs, o, study::compute_reference(model, inputs, o));
  const auto& t3 = row_of(r, "tensor", 9);
  const auto& t6 = row_of(r, "tensor", 36);
  const auto& t12 = row_of(r, "tensor", 144);
  // Algebraic convergence on the kink: each doubling must reduce the true error.
  CHECK(t6.true_error < t3.true_error);
  CHECK(t12.true_error < t6.true_error);
  CHECK(t12.mean_error < t3.mean_error);
  // The split at the kink leaves a polynomial in each element: exact with 2 x 4^2 = 32 runs,
  // where the global expansion with more runs (36) is not.
  const auto& me = row_of(r, "multi_element", 32);
  CHECK(me.mean_error <= kExactTol);
  CHECK(me.std_error <= kExactTol);
  CHECK(me.shapley_error <= kExactTol);
  CHECK(me.true_error <= kExactTol);
  CHECK(t6.mean_error > 100 * me.mean_error);
  CHECK(t6.true_error > 1e-6);
  // Every PCE row has Shapley effects summing to one; MC uses 4N runs.
  for (const auto& row : r.rows) {
    INFO(row.method << " " << row.design << " " << row.runs << " " << row.message);
    CHECK(row.message.empty());
    if (row.method != "mc") CHECK_NEAR(row.shapley_sum, 1.0, 1e-12);
    if (row.method == "mc") CHECK(row.runs % 4 == 0);
    if (row.method == "ols" || row.method == "tensor") CHECK(std::isfinite(row.loo_error));
  }
  // Smolyak levels 1..3 on nested Clenshaw-Curtis nodes: 5, 13, 29 runs.
  CHECK(row_of(r, "smolyak", 5).runs == 5);
  CHECK(row_of(r, "smolyak", 29).true_error < row_of(r, "smolyak", 5).true_error);
  // Both designs with both sizes and every regression, plus mc and the tensor/smolyak/me
  // rows and one adaptive row per budget.
  CHECK(r.rows.size() == 3 + 3 + 2 * 2 * 3 + 2 + 1 + 2);
  // The adaptive multi-element PCE finds the kink it was not told of: within its
  // budgets, more flights cut its error, and at 120 flights it beats the global
  // tensor expansion at 144.
  std::vector<const study::ErrorRow*> adaptive;
  for (const auto& row : r.rows) {
    if (row.method == "adaptive_multi_element") adaptive.push_back(&row);
  }
  REQUIRE(adaptive.size() == 2);
  CHECK(adaptive[0]->runs <= 40);
  CHECK(adaptive[1]->runs <= 120);
  CHECK(adaptive[1]->runs > adaptive[0]->runs);
  CHECK(adaptive[1]->true_error < adaptive[0]->true_error);
  CHECK(adaptive[1]->true_error < t12.true_error);
  CHECK(adaptive[1]->mean_error < t12.mean_error);

  // Tolerances far below any global-PCE error on the kink, far above the split's rounding.
  const study::TargetOptions tight{100, 1e-8, 1e-8, 1e-8};
  const auto checks = study::check_target(r.rows, 1, tight);
  bool me_met = false, t3_met = true;
  for (const auto& c : checks) {
    if (c.method == "multi_element") me_met = c.met;
    if (c.method == "tensor") {
      CHECK(c.runs == 36);  // the largest grid <= 100 runs
      t3_met = c.met;
    }
  }
  CHECK(me_met);
  CHECK_FALSE(t3_met);
}

TEST_CASE("detect_jumps finds where the time of an extremum jumps") {
  const std::vector<double> p{0.0, 1.0, 2.0, 3.0, 4.0};
  const std::vector<double> t{5.0, 5.1, 5.2, 7.0, 7.1};
  const auto j = study::detect_jumps(p, t, 1.0);
  REQUIRE(j.size() == 1);
  CHECK_NEAR(j[0], 2.5, kEps);
  CHECK_THROWS_AS(study::detect_jumps(p, {1.0}, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(study::detect_jumps(p, t, 0.0), std::invalid_argument);
}

TEST_CASE("study options are validated, naming the field") {
  auto o = small_options();
  o.reference.max_level = 0;
  CHECK_THROWS_WITH(study::compute_reference(kinked_model(), unit_square(), o),
                    Catch::Contains("reference.max_level"));
  o = small_options();
  o.replications = 0;
  CHECK_THROWS_WITH(study::compute_reference(kinked_model(), unit_square(), o),
                    Catch::Contains("replications"));
  o = small_options();
  o.split_input = 5;
  CHECK_THROWS_WITH(study::compute_reference(kinked_model(), unit_square(), o),
                    Catch::Contains("split_input"));
  CHECK_THROWS_WITH(study::parse_reference_kind("exact"), Catch::Contains("reference"));
  const uq::JointDistribution normal(
      {"x", "y"}, {uq::Distribution::normal(0, 1), uq::Distribution::uniform(-1, 1)});
  CHECK_THROWS_WITH(study::compute_reference(kinked_model(), normal, small_options()),
                    Catch::Contains("uniform"));
}

TEST_CASE("study options reject breaks outside their input or out of order") {
  auto o = small_options();
  o.split_at = {1.5};
  CHECK_THROWS_WITH(o.validate(unit_square()), Catch::Contains("split_at = 1.5"));
  o = small_options();
  o.reference.breaks = {{0.5, 0.2}, {}};
  CHECK_THROWS_WITH(o.validate(unit_square()), Catch::Contains("reference.breaks"));
  CHECK_NOTHROW(small_options().validate(unit_square()));
}

TEST_CASE("target options are validated, naming the field") {
  study::TargetOptions t;
  CHECK_NOTHROW(t.validate());
  t.max_runs = 0;
  CHECK_THROWS_WITH(t.validate(), Catch::Contains("max_runs"));
  t = {};
  t.shapley_tolerance = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(t.validate(), Catch::Contains("shapley_tolerance"));
  CHECK_THROWS_WITH(study::check_target({}, 1, t), Catch::Contains("shapley_tolerance"));
}

namespace {

// Outputs (x, the time of a "maximum" that jumps from 1 to 3 at x = kKink): a kink of
// output 0 there, seen through its extremum time in column 1.
uq::Model jumping_extremum() {
  return [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    Eigen::VectorXd y(2);
    y(0) = x(0);
    y(1) = x(0) < kKink ? 1.0 : 3.0;
    return y;
  };
}

}  // namespace

TEST_CASE("kink_sweep locates the jump of an extremum time between two sweep points") {
  study::SweepOptions o;
  o.input = 0;
  o.points = 21;  // step 0.1 over [-1, 1]: the jump lies in (0.2, 0.3]
  o.time_columns = {{1}};
  o.jump = 1.0;
  const study::Sweep s = study::kink_sweep(jumping_extremum(), unit_square(), o);
  REQUIRE(s.ok());
  CHECK(s.input == "x");
  CHECK(s.index == 0);
  CHECK_NEAR(s.centre(1), 0.0, kEps);
  REQUIRE(s.values.size() == 21);
  CHECK_NEAR(s.values(0), -1.0, kEps);
  CHECK_NEAR(s.values(20), 1.0, kEps);
  REQUIRE(s.kinks.size() == 1);
  REQUIRE(s.kinks[0].size() == 1);
  // The midpoint of the sweep interval holding the jump (0.2, 0.3), to the grid's rounding.
  CHECK_NEAR(s.kinks[0][0], 0.25, 8 * kEps);
}

TEST_CASE("kink_sweep reports a failed run and rejects bad options naming the field") {
  study::SweepOptions o;
  o.time_columns = {{1}};
  o.points = 5;
  const uq::Model failing = [](const Eigen::Ref<const Eigen::VectorXd>&) -> Eigen::VectorXd {
    throw std::runtime_error("no flight");
  };
  const study::Sweep s = study::kink_sweep(failing, unit_square(), o);
  CHECK_FALSE(s.ok());
  CHECK_THAT(s.message, Catch::Contains("no flight"));
  o.points = 1;
  CHECK_THROWS_WITH(study::kink_sweep(jumping_extremum(), unit_square(), o),
                    Catch::Contains("points"));
  o.points = 5;
  o.input = 2;
  CHECK_THROWS_WITH(study::kink_sweep(jumping_extremum(), unit_square(), o),
                    Catch::Contains("input"));
  o.input = 0;
  o.time_columns = {{7}};
  CHECK_THROWS_WITH(study::kink_sweep(jumping_extremum(), unit_square(), o),
                    Catch::Contains("time_columns"));
}

TEST_CASE("the quadrature reference stops before a level over max_runs, not converged") {
  auto o = small_options();
  o.reference.tolerance = 1e-300;  // never met: only the cap can stop it early
  // Level l: (3 points x 2^l panels x 2 sub-intervals) x (3 x 2^l) nodes: 72, 288, 1152.
  o.reference.max_runs = 300;
  const auto ref = study::compute_reference(kinked_model(), unit_square(), o);
  REQUIRE(ref.ok());
  CHECK_FALSE(ref.converged);
  REQUIRE(ref.history.size() == 2);
  CHECK(ref.level == 2);
  CHECK(ref.runs == 288);
  CHECK(ref.total_runs == 72 + 288);
  // Exact on the kink at a break at every level: the capped reference is still right.
  CHECK_NEAR(ref.outputs[0].mean, kMean, kExactTol);
  // A cap below the first level is refused up front, naming it.
  o.reference.max_runs = 50;
  CHECK_THROWS_WITH(study::compute_reference(kinked_model(), unit_square(), o),
                    Catch::Matchers::Contains("reference.max_runs = 50: expected at least 72"));
}
