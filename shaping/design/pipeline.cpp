#include "shaping/design/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "dynamics/format.hpp"
#include "dynamics/scenario.hpp"
#include "shaping/design/flight_model.hpp"
#include "shaping/identify.hpp"

namespace gsashape::design {
namespace {

using dynamics::detail::fmt;

std::vector<double> quantiles_of(const DesignProblem& problem) {
  std::vector<double> q;
  for (const auto& t : problem.objective) {
    if (t.statistic.kind == StatisticRef::Kind::kQuantile) q.push_back(t.statistic.p);
  }
  for (const auto& k : problem.constraints) {
    if (k.statistic.kind == StatisticRef::Kind::kQuantile) q.push_back(k.statistic.p);
  }
  return q;
}

// Flights of a tensor rule of `per_input` points per input in d inputs.
double tensor_flights(double per_input, std::size_t d) {
  return std::pow(per_input, static_cast<double>(d));
}

std::string tensor_text(double per_input, std::size_t d) {
  return dynamics::detail::fmt(per_input) + "^" + std::to_string(d) + " = " +
         dynamics::detail::fmt(tensor_flights(per_input, d)) + " flights";
}

std::unique_ptr<Estimator> make_estimator(const DesignSpec& spec, const ShapedModel& model,
                                          const std::vector<double>& quantiles,
                                          const dynamics::Shaper& start,
                                          std::vector<std::string>* choices = nullptr) {
  const auto& e = spec.estimator;
  const std::size_t d = spec.inputs.dimension();
  const double quadrature_per_input = static_cast<double>(e.quadrature.panels * e.quadrature.points);
  if (e.kind == "auto") {
    // Measured on the paper's problem (docs/benchmarks.md): the 10 x 10 PCE is
    // the better estimator of means, but its Shapley effects are off by
    // 0.02-0.07 at optimised shapers, so a design constrained on an index met
    // it by the surrogate and missed it by the check; the composite rule's
    // indices hold. Indices in the problem: the quadrature estimator.
    bool indices = false;
    for (const auto& c : spec.problem.constraints) {
      indices = indices || c.statistic.kind == StatisticRef::Kind::kShapley ||
                c.statistic.kind == StatisticRef::Kind::kSobolFirst ||
                c.statistic.kind == StatisticRef::Kind::kSobolTotal;
    }
    DesignSpec resolved = spec;
    const bool rule_affordable = tensor_flights(quadrature_per_input, d) <= kMaxTensorFlights;
    resolved.estimator.kind = indices && quantiles.empty() && rule_affordable ? "quadrature" : "pce";
    if (indices && quantiles.empty() && !rule_affordable && choices != nullptr) {
      choices->push_back("estimator: pce, not quadrature (its rule has " +
                         tensor_text(quadrature_per_input, d) + ")");
    }
    return make_estimator(resolved, model, quantiles, start, choices);
  }
  if (e.kind == "multi-element") {
    if (!quantiles.empty()) {
      throw std::invalid_argument("estimator = multi-element: quantile statistics need "
                                  "--estimator pce or mc");
    }
    surrogate::AdaptiveMultiElementOptions mo;
    mo.max_flights = e.max_flights;
    uq::BatchOptions batch;
    batch.threads = spec.threads;
    return std::make_unique<MultiElementEstimator>(model, spec.inputs, start, mo, batch);
  }
  if (e.kind == "quadrature") {
    if (!quantiles.empty()) {
      throw std::invalid_argument("estimator = quadrature: quantile statistics need "
                                  "--estimator pce or mc");
    }
    if (tensor_flights(quadrature_per_input, d) > kMaxTensorFlights) {
      throw std::invalid_argument("estimator = quadrature: its rule has " +
                                  tensor_text(quadrature_per_input, d) + " per estimate for " +
                                  std::to_string(d) + " inputs: expected pce, multi-element or mc");
    }
    QuadratureOptions qo = e.quadrature;
    qo.batch.threads = spec.threads;
    return std::make_unique<QuadratureEstimator>(model, spec.inputs, qo);
  }
  if (e.kind == "pce") {
    PceEstimatorOptions po;
    po.nodes = e.nodes;
    if (tensor_flights(e.nodes, d) > kMaxTensorFlights) {
      po.nodes = 0;
      po.samples = e.regression_runs_per_input * d;
      if (choices != nullptr) {
        choices->push_back("estimator: pce by regression on a Sobol' design of " +
                           std::to_string(po.samples) + " flights (the grid has " +
                           tensor_text(e.nodes, d) + ")");
      }
    }
    po.degree = e.degree;
    po.seed = e.seed;
    po.quantiles = quantiles;
    po.batch.threads = spec.threads;
    return std::make_unique<PceEstimator>(model, spec.inputs, po);
  }
  uq::SensitivityOptions so;
  so.samples = e.mc_samples;
  so.seed = e.seed;
  so.batch.threads = spec.threads;
  return std::make_unique<McEstimator>(model, spec.inputs, so, quantiles);
}

void report_stage(const DesignSpec& spec, const std::string& stage, long done, long total) {
  if (spec.progress) spec.progress(stage, done, total);
}

// The scenario of the optimisation loop's flights (DesignSpec::loop_tolerance).
dynamics::FlightScenario loop_flights(const DesignSpec& spec) {
  dynamics::FlightScenario s = spec.scenario;
  const std::string kind = spec.estimator.kind;
  if (spec.loop_tolerance <= 0.0 || kind == "multi-element") return s;
  auto& i = s.options.integrator;
  i.rtol = std::max(i.rtol, spec.loop_tolerance);
  i.atol = std::max(i.atol, spec.loop_tolerance);
  return s;
}

// The result's statistics, objective and constraints again by `estimator`
// (the scenario's tolerances), its flights counted.
void restate(const DesignProblem& problem, const Estimator& estimator, double constraint_tolerance,
             DesignResult& result) {
  result.estimate = estimator.estimate(result.shaper);
  result.flights += result.estimate.flights;
  if (!result.estimate.ok()) return;
  result.objective = objective_value(problem, result.estimate);
  result.constraint_values = constraint_values(problem, result.estimate);
  result.feasible = max_violation(problem, result.constraint_values) <= constraint_tolerance;
}

// The independent check of rep.result, and the constraint bias correction it
// may call for (see below). Returns why the check failed, or "" on success.
std::string check_design(const DesignSpec& spec, const ShapedModel& model,
                         const std::vector<double>& quantiles, const Estimator& loop_estimator,
                         const Estimator& final_estimator, const OptimizerOptions& oo,
                         DesignReport& rep) {
  const bool restated = &loop_estimator != &final_estimator;
  // The independent check: a composite Gauss rule whose nodes are not the
  // design's, or a fresh pick-freeze design with its own seed (2^d flights
  // per base sample). A quadrature rule has no quantiles: a check of
  // quantile statistics is by MC.
  const double check_per_input =
      static_cast<double>(spec.check_quadrature.panels * spec.check_quadrature.points);
  const bool check_rule_affordable =
      tensor_flights(check_per_input, spec.inputs.dimension()) <= kMaxTensorFlights;
  const std::string check_kind =
      spec.check == "quadrature" && (!quantiles.empty() || !check_rule_affordable)
          ? std::string("mc")
          : spec.check;
  if (spec.check == "quadrature" && !check_rule_affordable) {
    rep.choices.push_back("check: mc, not quadrature (its rule has " +
                          tensor_text(check_per_input, spec.inputs.dimension()) + ")");
  }
  auto run_check = [&](const dynamics::Shaper& shaper) {
    report_stage(spec, check_kind + " check", 0, 1);
    Estimate e;
    if (check_kind == "quadrature") {
      QuadratureOptions qo = spec.check_quadrature;
      qo.batch.threads = spec.threads;
      const QuadratureEstimator q(model, spec.inputs, qo);
      e = q.estimate(shaper);
      // A rule has no confidence interval; its error is estimated by the same
      // rule on half the panels (nodes apart from the design's too): the
      // difference bounds the coarse rule's error, and so, conservatively,
      // the fine one's (on a kink the fine error is about a quarter of it).
      QuadratureOptions half = spec.check_quadrature;
      half.panels = std::max(1u, half.panels / 2);
      if (e.ok() && half.panels < spec.check_quadrature.panels) {
        const QuadratureEstimator coarse(model, spec.inputs, half);
        const Estimate c = coarse.estimate(shaper);
        e.flights += c.flights;
        if (!c.ok()) e.message = "the half-panel rule of the error estimate: " + c.message;
        for (std::size_t k = 0; c.ok() && k < e.outputs.size(); ++k) {
          auto& o = e.outputs[k];
          const double dm = std::abs(o.mean - c.outputs[k].mean);
          const double ds = std::abs(o.std - c.outputs[k].std);
          o.mean_ci = {o.mean - dm, o.mean + dm};
          o.std_ci = {o.std - ds, o.std + ds};
        }
      }
    } else {
      uq::SensitivityOptions so;
      so.samples = spec.check_flights / (std::size_t{1} << spec.inputs.dimension());
      so.seed = kCheckSeed;
      so.batch.threads = spec.threads;
      const McEstimator mc(model, spec.inputs, so, quantiles);
      e = mc.estimate(shaper);
    }
    report_stage(spec, check_kind + " check", 1, 1);
    rep.check_flights += e.flights;
    return e;
  };
  if (check_kind != "none") {
    rep.check_kind = check_kind;
    rep.check = run_check(rep.result.shaper);
    if (!rep.check->ok()) return check_kind + " check: " + rep.check->message;
    // A constraint the surrogate meets but the check does not is the
    // surrogate's bias at that shaper (its Shapley effects are off by ~0.02
    // where the cable is short): move the limit by the bias the check
    // measured, and optimise again from the design, up to kBiasRounds times.
    constexpr int kBiasRounds = 2;
    for (int round = 0; round < kBiasRounds; ++round) {
      DesignProblem corrected = rep.problem;
      bool moved = false;
      for (std::size_t k = 0; k < corrected.constraints.size(); ++k) {
        auto& c = corrected.constraints[k];
        const double vc = statistic_value(*rep.check, c.statistic);
        const double vs = rep.result.constraint_values.at(k);
        const bool violated = c.upper ? vc > c.limit : vc < c.limit;
        if (!violated) continue;
        // The bias plus a tenth of it again, so that the next check lands inside.
        const double shift = 1.1 * (vc - vs);
        c.limit -= shift;
        moved = true;
      }
      // The budget covers the whole design: a round runs on what is left.
      const int left = oo.max_evaluations - rep.result.evaluations;
      if (!moved || left < 2) break;
      OptimizerOptions again = oo;
      again.max_evaluations = left;
      again.starts = {rep.result.shaper};
      again.start_names = {"bias-corrected " + std::to_string(round + 1)};
      again.random_starts = 0;
      DesignResult next = optimize_shaper(corrected, loop_estimator, again);
      if (!next.estimate.ok()) break;
      if (restated) restate(corrected, final_estimator, oo.constraint_tolerance, next);
      if (!next.estimate.ok()) break;
      Estimate next_check = run_check(next.shaper);
      if (!next_check.ok()) break;
      rep.bias_corrections.push_back({round + 1, corrected, next.objective});
      // Keep the round only if the check now holds better (or as well, for less).
      next.flights += rep.result.flights;
      next.evaluations += rep.result.evaluations;
      next.wall_time_s += rep.result.wall_time_s;
      next.starts.insert(next.starts.begin(), rep.result.starts.begin(), rep.result.starts.end());
      // Report the constraint values against the true limits.
      next.constraint_values = constraint_values(rep.problem, next.estimate);
      rep.result = std::move(next);
      rep.check = std::move(next_check);
    }
  }
  return {};
}

}  // namespace

void EstimatorSettings::validate() const {
  if (kind != "auto" && kind != "multi-element" && kind != "quadrature" && kind != "pce" &&
      kind != "mc") {
    throw std::invalid_argument("estimator = \"" + kind +
                                "\": expected auto, pce, quadrature, multi-element or mc");
  }
  quadrature.validate();
  if (kind == "multi-element" && max_flights < 8) {
    throw std::invalid_argument("max_flights = " + std::to_string(max_flights) +
                                ": expected >= 8 multi-element nodes");
  }
  if (nodes < 2) throw std::invalid_argument("nodes = " + std::to_string(nodes) + ": expected >= 2");
  if (mc_samples < 2) {
    throw std::invalid_argument("mc_samples = " + std::to_string(mc_samples) + ": expected >= 2");
  }
  if (regression_runs_per_input < 2) {
    throw std::invalid_argument("regression_runs_per_input = " +
                                std::to_string(regression_runs_per_input) + ": expected >= 2");
  }
}

void DesignSpec::validate() const {
  scenario.validate();
  nominal.validate();
  estimator.validate();
  optimizer.validate();
  if (problem.impulses < 2) {
    throw std::invalid_argument("impulses = " + std::to_string(problem.impulses) +
                                ": expected >= 2");
  }
  if (check != "quadrature" && check != "mc" && check != "none") {
    throw std::invalid_argument("check = \"" + check + "\": expected quadrature, mc or none");
  }
  if (gradients != "sensitivity" && gradients != "differences") {
    throw std::invalid_argument("gradients = \"" + gradients +
                                "\": expected sensitivity or differences");
  }
  check_quadrature.validate();
  if (check == "mc" && check_flights < 8) {
    throw std::invalid_argument("check_flights = " + std::to_string(check_flights) +
                                ": expected 0 (skip) or >= 8");
  }
  if (!(duration >= 0.0) || !(max_duration >= 0.0)) {
    throw std::invalid_argument("duration = " + fmt(duration) + ", max_duration = " +
                                fmt(max_duration) + ": expected >= 0 s (0 = default)");
  }
  if (!start_shaper && start != "classic" && start != "robust" && start != "minimax" &&
      start != "nonrobust") {
    throw std::invalid_argument("start = \"" + start +
                                "\": expected classic, robust, minimax, nonrobust or a shaper");
  }
  for (const auto& m : modes) m.validate();
}

namespace {

// The gradients of the trust region's Jacobians and SLSQP's: from the flights'
// sensitivities where the estimator is on fixed nodes and the mission a step,
// else differences (said in rep.choices). `loop_scenario` must outlive the run.
void choose_gradients(const DesignSpec& spec, const dynamics::FlightScenario& loop_scenario,
                      DesignAlgorithm algorithm, bool on_nodes, OptimizerOptions& oo,
                      DesignReport& rep) {
  const bool gradient_based =
      algorithm == DesignAlgorithm::kTrustRegion || algorithm == DesignAlgorithm::kSlsqp;
  rep.gradients = gradient_based ? "differences" : "none";
  if (!gradient_based || spec.gradients != "sensitivity") return;
  if (on_nodes && dynamics::is_shaped_step(loop_scenario.reference())) {
    oo.peaks_sensitivity_model = [&loop_scenario, &spec](const Eigen::MatrixXd& d) {
      return shaped_peaks_sensitivity_model(loop_scenario, spec.inputs.names(), d);
    };
    rep.gradients = "sensitivity";
  } else {
    rep.choices.push_back(std::string("gradients: differences, not sensitivity (") +
                          (on_nodes ? "the mission is not a shaped step"
                                    : "the estimator is not on fixed nodes") +
                          ")");
  }
}

// The modes of the classic shapers: given, or identified from the nominal
// flight. False (with `failure` said) when the identification fails.
bool set_modes(const DesignSpec& spec, DesignReport& rep, std::string& failure) {
  if (!spec.modes.empty()) {
    rep.modes = spec.modes;
    return true;
  }
  const shaping::ScenarioModes id = shaping::identify_scenario_modes(spec.nominal);
  if (!id.ok()) {
    failure = id.message;
    return false;
  }
  rep.modes = id.modes;
  rep.modes_identified = true;
  return true;
}

}  // namespace

DesignRun run_design(const DesignSpec& spec) {
  spec.validate();
  DesignRun run;
  DesignReport rep;

  // Modes -> classic shapers -> t_f and the start.
  if (!set_modes(spec, rep, run.failure)) return run;
  rep.classic = shaping::classic_set(rep.modes);
  const double robust_duration = rep.classic[1].shaper.duration();
  rep.problem = spec.problem;
  if (spec.free_duration) {
    rep.problem.free_duration = true;
    rep.problem.min_duration = 0.0;
    rep.problem.max_duration = spec.max_duration > 0.0 ? spec.max_duration : 2.0 * robust_duration;
  } else {
    rep.problem.duration = spec.duration > 0.0 ? spec.duration : robust_duration;
  }
  OptimizerOptions oo = spec.optimizer;
  if (spec.start_shaper) {
    oo.starts = {*spec.start_shaper};
    oo.start_names = {"file"};
  } else {
    // The robust shaper first: the paper's start, and the first centre on ties.
    for (const char* name : {"robust", "minimax", "nonrobust"}) {
      if (spec.start != "classic" && spec.start != name) continue;
      for (const auto& c : rep.classic) {
        if (c.name == name) {
          oo.starts.push_back(c.shaper);
          oo.start_names.push_back(name);
        }
      }
    }
  }
  rep.problem.validate();

  // The estimator and the optimisation. The loop flies at the loop
  // tolerance; `final_estimator` restates the result at the scenario's.
  const auto model = shaped_flight_model(spec.scenario, spec.inputs.names());
  const auto quantiles = quantiles_of(rep.problem);
  const dynamics::FlightScenario loop_scenario = loop_flights(spec);
  const bool loose_loop = loop_scenario.options.integrator.rtol != spec.scenario.options.integrator.rtol ||
                          loop_scenario.options.integrator.atol != spec.scenario.options.integrator.atol;
  const auto loop_model = loose_loop ? shaped_flight_model(loop_scenario, spec.inputs.names()) : model;
  if (loose_loop) rep.loop_tolerance = loop_scenario.options.integrator.rtol;
  report_stage(spec, "estimator set-up", 0, 1);
  const auto estimator =
      make_estimator(spec, loop_model, quantiles, oo.starts.front(), &rep.choices);
  const auto final_owned =
      loose_loop ? make_estimator(spec, model, quantiles, oo.starts.front()) : nullptr;
  const Estimator& final_estimator = loose_loop ? *final_owned : *estimator;
  report_stage(spec, "estimator set-up", 1, 1);
  if (const auto* me = dynamic_cast<const MultiElementEstimator*>(estimator.get())) {
    rep.setup_flights = me->adaptation_flights();
    rep.elements = me->element_records();
  }
  rep.estimator = estimator->name();
  rep.flights_per_evaluation = estimator->flights_per_estimate();
  const long budget = oo.max_evaluations;
  std::unique_ptr<SuperpositionModel> cheap;
  const auto* nodes = dynamic_cast<const NodeEstimator*>(estimator.get());
  // The superposition model scales one small step's response, so it cannot follow an
  // input that moves the mission itself (reference.*): those designs fly every evaluation.
  const auto& names = spec.inputs.names();
  const bool mission_fixed = std::none_of(names.begin(), names.end(), [](const std::string& n) {
    return dynamics::parameter_moves_reference(n);
  });
  const DesignAlgorithm algorithm =
      resolve_algorithm(oo.algorithm, rep.problem, nodes != nullptr && mission_fixed);
  if (algorithm == DesignAlgorithm::kTrustRegion) {
    if (nodes == nullptr) {
      throw std::invalid_argument("algorithm = trust-region: expected an estimator on fixed "
                                  "design points (pce), not " + estimator->name());
    }
    if (!mission_fixed) {
      throw std::invalid_argument("algorithm = trust-region: expected plant or controller "
                                  "inputs only (its superposition model cannot vary the "
                                  "mission's reference.* keys)");
    }
    report_stage(spec, "superposition responses", 0, 1);
    SuperpositionOptions sp = spec.superposition;
    sp.batch.threads = spec.threads;
    cheap = std::make_unique<SuperpositionModel>(loop_scenario, spec.inputs.names(),
                                                 nodes->design(), sp);
    report_stage(spec, "superposition responses", 1, 1);
    oo.cheap_model = cheap.get();
    oo.peaks_model = shaped_peaks_model(loop_scenario, spec.inputs.names());
    oo.algorithm = algorithm;
  }
  choose_gradients(spec, loop_scenario, algorithm, nodes != nullptr, oo, rep);
  oo.progress = [&spec, budget](int k, double, double) {
    report_stage(spec, "design evaluations", k, budget);
  };
  rep.result = optimize_shaper(rep.problem, *estimator, oo);
  if (cheap) rep.cheap_flights = cheap->points();  // one response flight per point
  if (!rep.result.estimate.ok()) {
    run.failure = "design: " + rep.result.status;
    return run;
  }
  if (loose_loop) restate(rep.problem, final_estimator, oo.constraint_tolerance, rep.result);
  if (!rep.result.estimate.ok()) {
    run.failure = "design: at the scenario's tolerance: " + rep.result.estimate.message;
    return run;
  }

  if (std::string why = check_design(spec, model, quantiles, *estimator, final_estimator, oo, rep);
      !why.empty()) {
    run.failure = why;
    return run;
  }
  rep.constraints =
      judge_constraints(rep.problem, rep.result, rep.check, oo.constraint_tolerance);
  if (rep.check) {
    rep.agreement = compare_means(rep.result.estimate, *rep.check, flight_outputs());
    for (const auto& a : rep.agreement) rep.consistent = rep.consistent && a.consistent;
  }

  // The classic shapers under the same bounds, by the same estimator.
  if (spec.comparison) {
    std::vector<dynamics::Shaper> shapers{dynamics::Shaper()};
    std::vector<std::string> names{"none"};
    for (const auto& c : rep.classic) {
      shapers.push_back(c.shaper);
      names.push_back(c.name);
    }
    const auto estimates = final_estimator.estimate_many(shapers);
    for (std::size_t i = 0; i < names.size(); ++i) {
      rep.comparison_flights += estimates[i].flights;
      if (!estimates[i].ok()) {
        run.failure = names[i] + ": " + estimates[i].message;
        return run;
      }
      rep.table.emplace_back(names[i], estimates[i]);
      // "none" has no shaper (it flies as the identity).
      rep.table_shapers.push_back(i == 0 ? std::nullopt : std::optional(shapers[i]));
    }
  }
  rep.table.emplace_back("gsa", rep.result.estimate);
  rep.table_shapers.push_back(rep.result.shaper);
  run.report = std::move(rep);
  return run;
}

}  // namespace gsashape::design
