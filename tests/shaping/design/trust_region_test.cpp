// The multi-fidelity trust region on a small real design problem: three
// impulses, 3 x 3 nodes, an 8-s flight, so that it runs in about a second.
#include "shaping/design/trust_region.hpp"

#include <cmath>

#include <catch2/catch.hpp>

#include "shaping/classic.hpp"
#include "shaping/design/flight_model.hpp"
#include "test_support.hpp"

namespace gs = gsashape::design;
namespace dyn = gsashape::dynamics;
namespace uq = gsashape::uq;
using K = gs::StatisticRef::Kind;

namespace {

struct Fixture {
  dyn::FlightScenario scenario;
  uq::JointDistribution inputs{{"mass", "length"},
                               {uq::Distribution::uniform(0.2, 1.0),
                                uq::Distribution::uniform(0.5, 1.8)}};
  gs::DesignProblem problem;
  dyn::Shaper start;
  Fixture() {
    scenario.options.duration = 8.0;
    problem.impulses = 3;
    const auto zv = gsashape::shaping::zv({0.56294, 0.033});
    std::vector<double> times = zv.times(), amplitudes = zv.amplitudes();
    times.insert(times.begin() + 1, 0.5 * times[1]);
    amplitudes.insert(amplitudes.begin() + 1, 0.0);
    start = dyn::Shaper(times, amplitudes);
    problem.duration = start.times().back();
    problem.objective = {{{K::kMean, 0}, 1.0}, {{K::kMean, 1}, 1.0}};
  }
};

// The 3 x 3 PCE on the fixture's flights, its superposition model, and trust-region
// options from the fixture's start.
struct Setup {
  explicit Setup(const Fixture& f)
      : estimator(gs::shaped_flight_model(f.scenario, f.inputs.names()), f.inputs, pce_options()),
        cheap(f.scenario, f.inputs.names(), estimator.design()) {
    options.algorithm = gs::DesignAlgorithm::kTrustRegion;
    options.cheap_model = &cheap;
    options.starts = {f.start};
  }
  static gs::PceEstimatorOptions pce_options() {
    gs::PceEstimatorOptions po;
    po.nodes = 3;
    return po;
  }
  const gs::PceEstimator estimator;
  const gs::SuperpositionModel cheap;
  gs::OptimizerOptions options;
};

}  // namespace

TEST_CASE("the trust region improves on its start within the budget", "[shaping][trust_region]") {
  Fixture f;
  gs::PceEstimatorOptions po;
  po.nodes = 3;
  const gs::PceEstimator estimator(gs::shaped_flight_model(f.scenario, f.inputs.names()), f.inputs, po);
  const gs::SuperpositionModel cheap(f.scenario, f.inputs.names(), estimator.design());
  gs::OptimizerOptions oo;
  oo.algorithm = gs::DesignAlgorithm::kTrustRegion;
  oo.cheap_model = &cheap;
  oo.starts = {f.start};
  oo.start_names = {"zv"};
  oo.max_evaluations = 40;
  int last = 0;
  oo.progress = [&](int k, double, double) {
    CHECK(k > last);  // strictly increasing, never beyond the budget
    CHECK(k <= oo.max_evaluations);
    last = k;
  };
  const auto r = gs::optimize_shaper(f.problem, estimator, oo);
  REQUIRE(r.estimate.ok());
  CHECK(r.algorithm == gs::DesignAlgorithm::kTrustRegion);
  CHECK(r.evaluations <= oo.max_evaluations);
  CHECK(r.flights == static_cast<std::size_t>(r.evaluations) * 9);
  REQUIRE(r.starts.size() == 1);
  CHECK(r.starts[0].name == "zv");
  // The first estimate is the start: its objective, by the same estimator.
  const auto e0 = estimator.estimate(f.start);
  REQUIRE(e0.ok());
  CHECK_NEAR(r.starts[0].start_objective, gs::objective_value(f.problem, e0), 1e-12);
  CHECK(r.objective < r.starts[0].start_objective);
  CHECK(r.iterations >= 1);
  CHECK_FALSE(r.status.empty());
  if (r.converged) CHECK(r.optimality <= r.kkt_threshold);
  if (!r.converged) CHECK(r.status.find("stopped") != std::string::npos);
}

TEST_CASE("multi-start progress counts every start's estimate once", "[shaping][trust_region]") {
  Fixture f;
  Setup setup(f);
  const auto& estimator = setup.estimator;
  auto& oo = setup.options;
  oo.random_starts = 2;  // three starts flown in one batch, then their three cheap steps
  oo.max_evaluations = 12;
  std::vector<int> seen;
  oo.progress = [&](int k, double, double) { seen.push_back(k); };
  const auto r = gs::optimize_shaper(f.problem, estimator, oo);
  REQUIRE(r.estimate.ok());
  REQUIRE(seen.size() >= 6);
  // The six multi-start estimates report 1..6, not the batch's total six times.
  for (std::size_t i = 0; i < 6; ++i) CHECK(seen[i] == static_cast<int>(i) + 1);
  for (std::size_t i = 1; i < seen.size(); ++i) CHECK(seen[i] > seen[i - 1]);
  CHECK(seen.back() <= oo.max_evaluations);
}

TEST_CASE("the trust region refuses an estimator off the cheap model's points", "[shaping][trust_region]") {
  Fixture f;
  gs::PceEstimatorOptions po;
  po.nodes = 3;
  const gs::PceEstimator estimator(gs::shaped_flight_model(f.scenario, f.inputs.names()), f.inputs, po);
  Eigen::MatrixXd other(2, 2);
  other << 0.5, 1.0, 0.6, 1.2;
  const gs::SuperpositionModel cheap(f.scenario, f.inputs.names(), other);
  gs::OptimizerOptions oo;
  oo.starts = {f.start};
  CHECK_THROWS_WITH(gs::optimize_trust_region(f.problem, estimator, cheap, oo),
                    Catch::Contains("cheap model"));
}
