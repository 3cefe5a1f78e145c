// The multi-fidelity trust region on a small real design problem: three
// impulses, 3 x 3 nodes, an 8-s flight, so that it runs in about a second.
#include "shaping/design/trust_region.hpp"

#include <cmath>
#include <functional>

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

namespace {

// A range with a kink of known place: R = max(s, -s) - 0 = |s| for both outputs,
// s = T_1 - c (the middle impulse's time against a constant), as a flight's
// swing would give it with two peaks of values s and -s (at t = 1 and 2 s) and
// its start (t = 0, value 0) as the min. Stationary in Clarke's sense at s = 0,
// where the one-sided gradient is +-grad s and never vanishes.
struct Kink {
  double c = 0.0;
  Eigen::VectorXd plain(const dyn::Shaper& sh) const {
    const double s = sh.times()[1] - c;
    return Eigen::Vector2d(std::abs(s), std::abs(s));
  }
  Eigen::VectorXd peaks(const dyn::Shaper& sh) const {
    constexpr auto K = static_cast<Eigen::Index>(gs::kPeakCandidates);
    const double s = sh.times()[1] - c;
    Eigen::VectorXd y = Eigen::VectorXd::Zero(2 + 8 * K);
    for (Eigen::Index i = 2; i < y.size(); i += 2) y(i) = gs::kNoPeak;
    y.head<2>() = plain(sh);
    for (Eigen::Index o = 0; o < 2; ++o) {
      const Eigen::Index at = 2 + o * 4 * K;
      const bool up = s >= 0.0;
      y.segment<4>(at) << (up ? 1.0 : 2.0), std::abs(s), (up ? 2.0 : 1.0), -std::abs(s);
      y.segment<2>(at + 2 * K) << 0.0, 0.0;
    }
    return y;
  }
  gs::ShapedModel plain_model() const {
    return [this](const dyn::Shaper& sh, const auto&) { return plain(sh); };
  }
  gs::ShapedModel peaks_model() const {
    return [this](const dyn::Shaper& sh, const auto&) { return peaks(sh); };
  }
  // peaks() with its exact derivatives along `d` (2N x k), in the layout of
  // shaped_peaks_sensitivity_model: the peak at t = 1 s has value s, the one at
  // 2 s has -s, the min (t = 0) is 0; ds/d(T, A) is the unit vector of T_1.
  Eigen::VectorXd sensitivities(const dyn::Shaper& sh, const Eigen::MatrixXd& d) const {
    constexpr auto K = static_cast<Eigen::Index>(gs::kPeakCandidates);
    constexpr auto C = static_cast<Eigen::Index>(gs::kPeakColumns);
    const Eigen::Index k = d.cols();
    const double sign = sh.times()[1] - c >= 0.0 ? 1.0 : -1.0;
    const Eigen::VectorXd g = d.row(1).transpose();
    Eigen::VectorXd y = Eigen::VectorXd::Zero(C + (2 + 4 * K) * k);
    y.head(C) = peaks(sh);
    for (Eigen::Index o = 0; o < 2; ++o) {
      y.segment(C + o * k, k) = sign * g;  // R = |s|
      const Eigen::Index slot = o * 2 * K;  // the max side's first two candidates
      y.segment(C + 2 * k + slot * k, k) = sign * g;
      y.segment(C + 2 * k + (slot + 1) * k, k) = -sign * g;
    }
    return y;
  }
  std::function<gs::ShapedModel(const Eigen::MatrixXd&)> sensitivity_model() const {
    return [this](const Eigen::MatrixXd& d) -> gs::ShapedModel {
      return [this, d](const dyn::Shaper& sh, const auto&) { return sensitivities(sh, d); };
    };
  }
  // The 2 x 2 PCE on the kinked outputs, exact for them: they do not depend
  // on the inputs (the kink is in the shaper). The models refer to *this.
  gs::PceEstimator estimator(const Fixture& f) const {
    gs::PceEstimatorOptions po;
    po.nodes = 2;
    return gs::PceEstimator(plain_model(), f.inputs, po);
  }
};

}  // namespace

TEST_CASE("stationarity: the peaks find Clarke stationarity at a kink, and agree off it",
          "[shaping][trust_region]") {
  Fixture f;
  Kink kink;
  kink.c = f.start.times()[1];
  const gs::ShapedModel peaks = kink.peaks_model();
  const gs::PceEstimator estimator = kink.estimator(f);
  gs::OptimizerOptions oo;
  // At the kink: the forward differences see one side's slope, 2 |dT_1/dx| per output
  // pair; the hull of the two peaks' gradients holds 0, up to the rounding of
  // s = T_1 - c through the parameterisation (~1e-16 s over a 1e-4 step).
  const auto at = gs::stationarity_at(f.problem, estimator, peaks, f.start, oo);
  const double kRounding = 1e-9;
  CHECK(at.kkt_residual > 1.0);
  CHECK(at.kkt_residual > at.threshold);
  CHECK(at.peak_measure <= kRounding);
  CHECK(at.estimates == gs::ShaperParameterization(f.problem).size() + 2);
  // Off the kink (s = 0.1 s) one peak alone is active (the other is 0.2 deg away,
  // farther than it can close within the radius), so both measures are the slope.
  std::vector<double> moved = f.start.times();
  moved[1] += 0.1;
  const dyn::Shaper off(moved, f.start.amplitudes());
  const auto away = gs::stationarity_at(f.problem, estimator, peaks, off, oo);
  CHECK(away.kkt_residual > 1.0);
  CHECK(std::abs(away.peak_measure - away.kkt_residual) <= 1e-9 * away.kkt_residual);
  // Exact Jacobians (the sensitivity path) measure the same: R is linear in
  // T_1 on each side of the kink, so the forward differences were exact too,
  // up to the rounding of s over the 1e-4 step.
  gs::OptimizerOptions os = oo;
  os.peaks_sensitivity_model = kink.sensitivity_model();
  for (const dyn::Shaper* shaper : {static_cast<const dyn::Shaper*>(&f.start), &off}) {
    const auto fd = gs::stationarity_at(f.problem, estimator, peaks, *shaper, oo);
    const auto exact = gs::stationarity_at(f.problem, estimator, peaks, *shaper, os);
    CHECK(exact.estimates == fd.estimates);  // counted as the n + 1 flights they replace
    CHECK(std::abs(exact.kkt_residual - fd.kkt_residual) <= kRounding * (1.0 + fd.kkt_residual));
    CHECK(std::abs(exact.peak_measure - fd.peak_measure) <= kRounding * (1.0 + fd.peak_measure));
  }
  // Without a peaks model only the forward differences are measured.
  const auto none = gs::stationarity_at(f.problem, estimator, {}, f.start, oo);
  CHECK(std::isnan(none.peak_measure));
  CHECK(none.kkt_residual == at.kkt_residual);
}

TEST_CASE("peak steps: the minimax programme lands on a kink and converges there",
          "[shaping][trust_region]") {
  // R = |s| is piecewise linear, so the peaks' linear programme is exact: from
  // s = 0.05 s the trust region must reach s = 0 (objective 0) and declare
  // convergence by the peak measure, which the forward differences alone never
  // could (their residual stays 2 |dT_1/dx| > 1 at the kink).
  Fixture f;
  Kink kink;
  kink.c = f.start.times()[1] - 0.05;
  const gs::ShapedModel peaks = kink.peaks_model();
  const gs::PceEstimator estimator = kink.estimator(f);
  const gs::SuperpositionModel cheap(f.scenario, f.inputs.names(), estimator.design());
  gs::OptimizerOptions oo;
  oo.algorithm = gs::DesignAlgorithm::kTrustRegion;
  oo.cheap_model = &cheap;
  oo.peaks_model = peaks;
  oo.starts = {f.start};
  oo.max_evaluations = 120;
  const auto r = gs::optimize_shaper(f.problem, estimator, oo);
  REQUIRE(r.estimate.ok());
  // The objective is 2 |s| (two outputs); the programme is solved to the
  // simplex's feasibility tolerance (~1e-9) in box units, ~1e-8 s in T_1.
  const double kSolverTolerance = 1e-6;
  CHECK(r.peak_steps >= 1);
  CHECK(r.objective <= kSolverTolerance);
  CHECK(std::abs(r.shaper.times()[1] - kink.c) <= kSolverTolerance);
  CHECK(r.converged);
  CHECK(r.optimality <= r.kkt_threshold);
  CHECK(r.status.find("converged") != std::string::npos);
  // The same with exact Jacobians: the same landing and verdict.
  oo.peaks_sensitivity_model = kink.sensitivity_model();
  const auto e = gs::optimize_shaper(f.problem, estimator, oo);
  REQUIRE(e.estimate.ok());
  CHECK(e.objective <= kSolverTolerance);
  CHECK(std::abs(e.shaper.times()[1] - kink.c) <= kSolverTolerance);
  CHECK(e.converged);
}

TEST_CASE("curved steps on real flights: taken, converged, no worse than the programme alone",
          "[shaping][trust_region]") {
  // Both runs pass the KKT test on this small problem; they stop at
  // different kinks, the curved run's the lower (measured 27.3773 against
  // 27.3777).
  Fixture f;
  Setup s(f);
  s.options.peaks_model = gs::shaped_peaks_model(f.scenario, f.inputs.names());
  s.options.peaks_sensitivity_model = [&f](const Eigen::MatrixXd& d) {
    return gs::shaped_peaks_sensitivity_model(f.scenario, f.inputs.names(), d);
  };
  s.options.max_evaluations = 150;
  const auto curved = gs::optimize_shaper(f.problem, s.estimator, s.options);
  s.options.curved_steps = false;
  const auto plain = gs::optimize_shaper(f.problem, s.estimator, s.options);
  REQUIRE(curved.estimate.ok());
  REQUIRE(plain.estimate.ok());
  CHECK(plain.curved_steps == 0);
  CHECK(curved.curved_steps >= 1);
  CHECK(curved.converged);
  CHECK(curved.optimality <= curved.kkt_threshold);
  CHECK(curved.evaluations <= s.options.max_evaluations);
  CHECK(curved.objective <= plain.objective);
}
