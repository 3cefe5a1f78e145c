#include "shaping/design/pipeline.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "shaping/design/flight_model.hpp"

using namespace gsashape;

namespace {
// A design small enough for a unit test: 3 impulses, a 3 x 3 PCE, 4-s flights,
// a handful of evaluations. It exercises the pipeline, not the optimum.
design::DesignSpec tiny_spec(double loop_tolerance) {
  design::DesignSpec spec;
  spec.scenario.options.duration = 4.0;
  spec.modes = {{0.5615, 0.0318}};
  spec.problem.impulses = 3;
  spec.problem.objective = {{{design::StatisticRef::Kind::kMean, 0, 0, 0.5}, 1.0},
                            {{design::StatisticRef::Kind::kMean, 1, 0, 0.5}, 1.0}};
  spec.estimator.kind = "pce";
  spec.estimator.nodes = 3;
  spec.optimizer.max_evaluations = 8;
  spec.check = "none";
  spec.comparison = false;
  spec.loop_tolerance = loop_tolerance;
  return spec;
}
}  // namespace

TEST_CASE("the loop flies at the loop tolerance and the result is restated at the scenario's") {
  // 1e-4 is loose enough to move R visibly, so the two estimates must differ
  // unless the result really was restated.
  const auto spec = tiny_spec(1e-4);
  const auto run = design::run_design(spec);
  REQUIRE(run.report);
  const auto& r = run.report->result;
  REQUIRE(r.estimate.ok());

  // The same PCE at the scenario's tolerance, on the result's shaper: the
  // reported statistics are exactly these.
  const auto model = design::shaped_flight_model(spec.scenario, spec.inputs.names());
  design::PceEstimatorOptions po;
  po.nodes = 3;
  const design::PceEstimator exact(model, spec.inputs, po);
  const auto e = exact.estimate(r.shaper);
  REQUIRE(e.ok());
  for (std::size_t k = 0; k < 2; ++k) CHECK(r.estimate.outputs[k].mean == e.outputs[k].mean);
  CHECK(r.objective == e.outputs[0].mean + e.outputs[1].mean);

  // And at the loop tolerance the same shaper's statistics differ: the loop
  // really flew looser.
  auto loose = spec.scenario;
  loose.options.integrator.rtol = loose.options.integrator.atol = 1e-4;
  const design::PceEstimator loop(design::shaped_flight_model(loose, spec.inputs.names()),
                                  spec.inputs, po);
  const auto l = loop.estimate(r.shaper);
  REQUIRE(l.ok());
  CHECK(std::abs(l.outputs[0].mean - e.outputs[0].mean) > 0.0);
}

TEST_CASE("loop tolerance 0 flies the loop at the scenario's tolerance") {
  const auto run = design::run_design(tiny_spec(0.0));
  REQUIRE(run.report);
  const auto& r = run.report->result;
  REQUIRE(r.estimate.ok());
  CHECK(std::isfinite(r.objective));
  // No restatement: flights are the loop's alone (evaluations x 9 nodes, plus none extra).
  CHECK(r.flights == static_cast<std::size_t>(r.evaluations) * 9);
}

TEST_CASE("three inputs: the PCE grid over the tensor limit becomes Sobol' regression, the "
          "quadrature check Monte Carlo, and both are reported") {
  auto spec = tiny_spec(0.0);
  spec.estimator.nodes = 8;  // 8^3 = 512 > kMaxTensorFlights = 500; 8^2 = 64 is not
  spec.inputs = uq::JointDistribution(
      {"mass", "length", "plant.uav_mass"},
      {uq::Distribution::uniform(0.2, 1.0), uq::Distribution::uniform(0.2, 1.8),
       uq::Distribution::uniform(2.7, 3.3)});
  spec.check = "quadrature";
  spec.check_flights = 64;
  spec.optimizer.max_evaluations = 2;
  const auto run = design::run_design(spec);
  INFO(run.failure);
  REQUIRE(run.report);
  const auto& rep = *run.report;
  REQUIRE(rep.choices.size() == 2);
  CHECK(rep.choices[0].find("regression on a Sobol' design of 150 flights") != std::string::npos);
  CHECK(rep.choices[1].find("check: mc") != std::string::npos);
  CHECK(rep.flights_per_evaluation == 150);  // 50 per input
  CHECK(rep.check_kind == "mc");
  // Two inputs under the same settings choose nothing.
  auto two = tiny_spec(0.0);
  two.estimator.nodes = 8;
  two.optimizer.max_evaluations = 2;
  const auto run2 = design::run_design(two);
  REQUIRE(run2.report);
  CHECK(run2.report->choices.empty());
  CHECK(run2.report->flights_per_evaluation == 64);
}

TEST_CASE("an input that moves the mission rules out the superposition model") {
  auto spec = tiny_spec(0.0);
  spec.inputs = uq::JointDistribution(
      {"mass", "length", "reference.scale"},
      {uq::Distribution::uniform(0.2, 1.0), uq::Distribution::uniform(0.2, 1.8),
       uq::Distribution::uniform(0.75, 1.25)});
  spec.estimator.nodes = 3;
  spec.optimizer.max_evaluations = 2;
  const auto run = design::run_design(spec);
  REQUIRE(run.report);
  // auto: the trust region on fixed nodes unless an input moves the reference.
  CHECK(run.report->result.algorithm != design::DesignAlgorithm::kTrustRegion);
  CHECK(run.report->cheap_flights == 0);
  spec.optimizer.algorithm = design::DesignAlgorithm::kTrustRegion;
  CHECK_THROWS_WITH(design::run_design(spec),
                    Catch::Matchers::Contains("cannot vary the mission's reference.* keys"));
}

TEST_CASE("the trust region's Jacobians: sensitivities for a step, differences otherwise, said") {
  auto spec = tiny_spec(0.0);
  spec.optimizer.max_evaluations = 30;  // past the multi-start: at least one Jacobian
  spec.optimizer.random_starts = 0;
  const auto step = design::run_design(spec);
  REQUIRE(step.report);
  CHECK(step.report->gradients == "sensitivity");
  CHECK(step.report->result.iterations >= 1);
  spec.gradients = "differences";
  const auto fd = design::run_design(spec);
  REQUIRE(fd.report);
  CHECK(fd.report->gradients == "differences");
  // A velocity pulse is not a shaped step: the design falls back and says so.
  spec.gradients = "sensitivity";
  spec.scenario.mission.kind = dynamics::Mission::Kind::kVelocityPulse;
  spec.nominal.mission.kind = dynamics::Mission::Kind::kVelocityPulse;
  const auto pulse = design::run_design(spec);
  REQUIRE(pulse.report);
  CHECK(pulse.report->gradients == "differences");
  bool said = false;
  for (const auto& c : pulse.report->choices) said = said || c.find("gradients: differences") == 0;
  CHECK(said);
  spec.gradients = "adjoint";
  CHECK_THROWS_WITH(design::run_design(spec), Catch::Contains("gradients = \"adjoint\""));
}
