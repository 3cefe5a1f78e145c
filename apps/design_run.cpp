#include "apps/design_run.hpp"

#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <memory>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include "apps/config_flight.hpp"
#include "apps/config_uq.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "shaping/design/flight_model.hpp"
#include "shaping/design/optimizer.hpp"
#include "shaping/design/pipeline.hpp"
#include "shaping/design/problem_text.hpp"

namespace gsashape::app {

void validate_design_config(const DesignConfig& c,
                            const std::function<std::string(const char*, const char*)>& name) {
  auto n = [&](const char* key, const char* flag) { return name(key, flag); };
  if (c.impulses < 2 || c.impulses > kMaxDesignImpulses) {
    throw UsageError(n("impulses", "--impulses") + " = " + std::to_string(c.impulses) +
                     ": expected 2 .. " + std::to_string(kMaxDesignImpulses) +
                     " (each impulse adds two optimiser parameters)");
  }
  if (c.estimator != "auto" && c.estimator != "multi-element" && c.estimator != "quadrature" &&
      c.estimator != "pce" && c.estimator != "mc") {
    throw UsageError(n("estimator", "--estimator") + " = \"" + c.estimator +
                     "\": expected auto, pce, quadrature, multi-element or mc");
  }
  if (c.nodes < 2 || c.nodes > kMaxDesignNodes) {
    throw UsageError(n("nodes", "--nodes") + " = " + std::to_string(c.nodes) + ": expected 2 .. " +
                     std::to_string(kMaxDesignNodes));
  }
  if (c.degree < 0) {
    throw UsageError(n("degree", "--degree") + " = " + std::to_string(c.degree) +
                     ": expected >= 0 (0 = nodes - 1)");
  }
  if (c.mc_samples < 2) {
    throw UsageError(n("mc_samples", "--samples") + " = " + std::to_string(c.mc_samples) +
                     ": expected >= 2");
  }
  check_mc_fits(n("mc_samples", "--samples"), c.mc_samples);
  if (c.check_flights < 0 || (c.check_flights > 0 && c.check_flights < 8)) {
    throw UsageError(n("check_flights", "--check-flights") + " = " +
                     std::to_string(c.check_flights) + ": expected 0 (skip) or >= 8");
  }
  check_mc_fits(n("check_flights", "--check-flights"), c.check_flights / 4);
  if (c.max_evaluations < 2 || c.max_evaluations > std::numeric_limits<int>::max()) {
    throw UsageError(n("max_evaluations", "--max-evaluations") + " = " +
                     std::to_string(c.max_evaluations) + ": expected 2 .. " +
                     std::to_string(std::numeric_limits<int>::max()) +
                     " (a start and at least one step)");
  }
  if (c.random_starts < 0 || c.random_starts > kMaxRandomStarts) {
    throw UsageError(n("random_starts", "--random-starts") + " = " +
                     std::to_string(c.random_starts) + ": expected 0 .. " +
                     std::to_string(kMaxRandomStarts));
  }
  if (c.seed < 0) {
    throw UsageError(n("seed", "--seed") + " = " + std::to_string(c.seed) + ": expected >= 0");
  }
  if (!(c.stall_tolerance >= 0.0 && c.stall_tolerance < 1.0)) {
    throw UsageError(n("stall_tolerance", "--stall-tolerance") + " = " + fmt(c.stall_tolerance) +
                     ": expected a fraction in [0, 1) (0: never stop on a stall)");
  }
  if (!(c.loop_tolerance >= 0.0 && c.loop_tolerance < 1e-2)) {
    throw UsageError(n("loop_tolerance", "--loop-tolerance") + " = " + fmt(c.loop_tolerance) +
                     ": expected 0 (the flights' own tolerances) or a tolerance below 1e-2");
  }
  if (c.gradients != "sensitivity" && c.gradients != "differences") {
    throw UsageError(n("gradients", "--gradients") + " = \"" + c.gradients +
                     "\": expected sensitivity or differences");
  }
  if (c.check != "quadrature" && c.check != "mc" && c.check != "none") {
    throw UsageError(n("check", "--check") + " = \"" + c.check +
                     "\": expected quadrature, mc or none");
  }
  if (!std::isfinite(c.duration) || c.duration < 0.0) {
    throw UsageError(n("duration", "--shaper-duration") + " = " + fmt(c.duration) +
                     ": expected a time > 0 s (0 = the robust shaper's)");
  }
  if (!std::isfinite(c.max_duration) || c.max_duration < 0.0) {
    throw UsageError(n("max_duration", "--max-duration") + " = " + fmt(c.max_duration) +
                     ": expected a time > 0 s");
  }
  if (c.max_duration > 0.0 && !c.free_duration) {
    throw UsageError(n("max_duration", "--max-duration") + " = " + fmt(c.max_duration) +
                     ": expected a free duration with it (" +
                     n("free_duration", "--shaper-duration free") + ")");
  }
}

namespace {

void read_design(const ConfigTable& t, DesignConfig& c) {
  t.get("impulses", c.impulses);
  t.get("duration", c.duration);
  t.get("free_duration", c.free_duration);
  t.get("max_duration", c.max_duration);
  t.get("objective", c.objective);
  t.get("constraints", c.constraints);
  t.get("estimator", c.estimator);
  t.get("nodes", c.nodes);
  t.get("degree", c.degree);
  t.get("mc_samples", c.mc_samples);
  t.get("algorithm", c.algorithm);
  t.get("max_evaluations", c.max_evaluations);
  t.get("xtol_rel", c.xtol_rel);
  t.get("start", c.start);
  t.get("random_starts", c.random_starts);
  t.get("seed", c.seed);
  t.get("check_flights", c.check_flights);
  t.get("loop_tolerance", c.loop_tolerance);
  t.get("stall_tolerance", c.stall_tolerance);
  t.get("gradients", c.gradients);
  t.get("check", c.check);
  t.get("modes", c.modes);
  validate_design_config(c, [&t](const char* key, const char*) { return t.full_key(key); });
}
const ConfigSection<DesignConfig> kDesignSection{"design", &read_design};

const std::vector<std::string>& kOutputs = design::flight_outputs();
std::vector<OutputReport> reports_of(const design::Estimate& e,
                                     const std::vector<std::string>& inputs) {
  std::vector<OutputReport> out;
  for (std::size_t k = 0; k < e.outputs.size(); ++k) {
    OutputReport r;
    static_cast<uq::OutputStatistics&>(r) = e.outputs[k];  // the same type: no field left behind
    r.name = kOutputs.at(k);
    r.inputs = inputs;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

nlohmann::json estimate_json(const design::Estimate& e, const std::vector<std::string>& inputs) {
  nlohmann::json j = outputs_json(reports_of(e, inputs));
  for (std::size_t k = 0; k < e.outputs.size(); ++k) {
    if (std::isfinite(e.outputs[k].loo_error)) {
      j[kOutputs[k]]["loo_error"] = e.outputs[k].loo_error;
      j[kOutputs[k]]["degree"] = e.outputs[k].degree;
      j[kOutputs[k]]["terms"] = e.outputs[k].terms;
    }
  }
  return j;
}

namespace {

// The design settings and flags as a library spec. @throws UsageError.
design::DesignSpec design_spec(const Context& ctx, const DesignRequest& request) {
  const DesignConfig& c = request.config;
  // The config's values were checked under their keys when it was read; what
  // is wrong now came from a flag.
  validate_design_config(c, [](const char*, const char* flag) { return std::string(flag); });
  design::DesignSpec spec;
  spec.inputs = uncertain_inputs(ctx, request.uncertain);
  const std::vector<std::string>& names = spec.inputs.names();
  spec.problem.impulses = static_cast<std::size_t>(c.impulses);
  try {
    spec.problem.objective = design::parse_objective("--objective", c.objective, names);
    for (const auto& s : c.constraints) {
      spec.problem.constraints.push_back(design::parse_constraint("design.constraints", s, names));
    }
    for (const auto& s : request.constraints) {
      spec.problem.constraints.push_back(design::parse_constraint("--constraint", s, names));
    }
    for (const auto& s : request.shapley_limits) {
      spec.problem.constraints.push_back(design::parse_shapley_limit("--shapley-limit", s, names));
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  spec.duration = c.duration;
  spec.free_duration = c.free_duration;
  spec.max_duration = c.max_duration;
  design::OptimizerOptions& oo = spec.optimizer;
  oo.algorithm = design::design_algorithm_from_string(c.algorithm);
  oo.max_evaluations = static_cast<int>(c.max_evaluations);
  oo.xtol_rel = c.xtol_rel;
  oo.stall_tolerance = c.stall_tolerance;
  oo.random_starts = static_cast<int>(c.random_starts);
  oo.seed = static_cast<std::uint64_t>(c.seed);
  spec.estimator.kind = c.estimator;
  spec.estimator.nodes = static_cast<unsigned>(c.nodes);
  spec.estimator.degree = static_cast<unsigned>(c.degree);
  spec.estimator.mc_samples = static_cast<std::size_t>(c.mc_samples);
  spec.estimator.seed = static_cast<std::uint64_t>(c.seed);
  spec.check_flights = static_cast<std::size_t>(c.check_flights);
  spec.loop_tolerance = c.loop_tolerance;
  spec.gradients = c.gradients;
  spec.check = c.check_flights == 0 ? "none" : c.check;
  spec.comparison = request.comparison;
  spec.threads = request.threads;

  // Modes come from the configured nominal flight, whatever --horizon the
  // design flights use: identification needs the full swing record.
  spec.nominal = flight_scenario(ctx);
  spec.scenario = spec.nominal;
  if (request.horizon) spec.scenario.options.duration = *request.horizon;
  if (request.rtol) spec.scenario.options.integrator.rtol = *request.rtol;
  if (request.atol) spec.scenario.options.integrator.atol = *request.atol;
  if (!c.modes.empty()) spec.modes = parse_mode_list("--modes", c.modes);
  // As a --start shaper's: the last impulse must fall inside the flight (a
  // longer t_f gave a shaper `simulate --shaper-file` refuses, or an overflow).
  const double horizon = spec.scenario.options.duration;
  const auto check_duration = [horizon](const std::string& name, double t) {
    if (t > 0.0 && !(t < horizon)) {
      throw UsageError(name + " = " + fmt(t) + " s: expected < the flight's " + fmt(horizon) +
                       " s (an impulse after the end is never applied)");
    }
  };
  if (c.free_duration) {
    check_duration(request.max_duration_name, c.max_duration);
  } else {
    check_duration(request.duration_name, c.duration);
  }
  if (c.start == "classic" || c.start == "robust" || c.start == "minimax" ||
      c.start == "nonrobust") {
    spec.start = c.start;
  } else {
    const dynamics::Shaper start = read_shaper_flag("--start", c.start);
    check_shaper_in_flight("--start " + c.start, start, spec.scenario.options.duration);
    spec.start_shaper = start;
  }
  return spec;
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json constraints_json(const std::vector<design::ConstraintVerdict>& verdicts) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& v : verdicts) {
    nlohmann::json jc{{"name", v.name},
                      {"limit", v.limit},
                      {"upper", v.upper},
                      {"surrogate", v.surrogate},
                      {"satisfied_surrogate", v.satisfied_surrogate}};
    if (v.check) {
      jc["check"] = *v.check;
      if (v.check_ci) jc["check_ci"] = {v.check_ci->lo, v.check_ci->hi};
      jc["satisfied_check"] = v.satisfied_check;
      jc["satisfied_check_within_ci"] = v.satisfied_check_within_ci;
    }
    jc["satisfied"] = v.satisfied;
    out.push_back(jc);
  }
  return out;
}

nlohmann::json report_json(const design::DesignReport& rep, const DesignConfig& c,
                           const uq::JointDistribution& inputs) {
  const design::DesignResult& result = rep.result;
  nlohmann::json jmodes = nlohmann::json::array();
  for (const auto& m : rep.modes) {
    jmodes.push_back({{"frequency_hz", m.frequency_hz}, {"damping_ratio", m.damping_ratio}});
  }
  const std::vector<std::string> names = inputs.names();
  nlohmann::json jinputs = nlohmann::json::object();
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    jinputs[inputs.names()[i]] = inputs.marginal(i).describe();
  }
  nlohmann::json j{
      {"shaper", shaper_json(result.shaper)},
      {"duration_s", result.shaper.duration()},
      {"status", result.status},
      {"converged", result.converged},
      {"optimality", {{"kkt_residual", number_or_null(result.optimality)},
                      {"threshold", number_or_null(result.kkt_threshold)},
                      {"measure", "max |projected grad f + sum lambda grad g| per unit box "
                                  "parameter, least over the swing peaks' subdifferential at "
                                  "radius 0.01 (trust region); null without gradients"}}},
      {"trust_region_iterations", result.iterations},
      {"bundle_steps", result.bundle_steps},
      {"peak_steps", result.peak_steps},
      {"curved_steps", result.curved_steps},
      {"superposition_flights", rep.cheap_flights},
      {"loop_tolerance", rep.loop_tolerance},
      {"stall_tolerance", c.stall_tolerance},
      {"gradients", rep.gradients},
      {"estimator_setup_flights", rep.setup_flights},
      {"start_spread", result.start_spread},
      {"feasible", result.feasible},
      {"iterations", result.evaluations},  // kept for old readers: the estimates made
      {"evaluations", result.evaluations},
      {"flights", rep.total_flights()},
      {"check_flights", rep.check_flights},
      {"comparison_flights", rep.comparison_flights},
      {"design_flights", result.flights},
      {"wall_time_s", result.wall_time_s},
      {"estimator", rep.estimator},
      {"automatic_choices", rep.choices},
      {"flights_per_evaluation", rep.flights_per_evaluation},
      {"algorithm", design::to_string(result.algorithm)},
      {"objective", {{"expression", c.objective}, {"value", result.objective}}},
      {"inputs", jinputs},
      {"modes", jmodes},
      {"modes_source", rep.modes_identified ? "identified from the unshaped flight (alpha, beta)"
                                            : "--modes"},
      {"start", c.start},
      {"surrogate",
       {{"estimator", rep.estimator},
        {"flights", rep.flights_per_evaluation},
        {"outputs", estimate_json(result.estimate, names)}}},
      {"constraints", constraints_json(rep.constraints)},
  };
  if (rep.check) {
    nlohmann::json agreement = nlohmann::json::array();
    for (const auto& a : rep.agreement) {
      agreement.push_back({{"output", a.output},
                           {"statistic", "mean"},
                           {"surrogate", a.surrogate},
                           {"check", a.check},
                           {"relative_difference", a.relative_difference},
                           {"allowed", a.allowed},
                           {"consistent", a.consistent}});
    }
    j["check"] = {{"estimator", rep.check_kind},
                  {"flights", rep.check_flights},
                  {"objective", design::objective_value(rep.problem, *rep.check)},
                  {"outputs", estimate_json(*rep.check, names)}};
    if (rep.check_kind == "mc") j["check"]["seed"] = design::kCheckSeed;
    j["agreement"] = agreement;
    j["surrogate_consistent"] = rep.consistent;
  }
  if (rep.table.size() > 1) {
    nlohmann::json comparison = nlohmann::json::object();
    for (std::size_t i = 0; i + 1 < rep.table.size(); ++i) {
      const auto& [name, e] = rep.table[i];
      comparison[name] = estimate_json(e, names);
      comparison[name]["shaper"] = shaper_json(rep.table_shapers[i]);
    }
    j["comparison"] = comparison;
  }
  nlohmann::json starts = nlohmann::json::array();
  for (const auto& s : result.starts) {
    starts.push_back({{"name", s.name},
                      {"status", s.status},
                      {"start_objective", number_or_null(s.start_objective)},
                      {"evaluations", s.evaluations},
                      {"objective", s.objective},
                      {"max_violation", s.max_violation},
                      {"history", s.history}});
  }
  j["starts"] = starts;
  nlohmann::json bias = nlohmann::json::array();
  for (const auto& b : rep.bias_corrections) {
    nlohmann::json limits = nlohmann::json::array();
    for (const auto& c : b.problem.constraints) limits.push_back({{"name", c.name}, {"limit", c.limit}});
    bias.push_back({{"round", b.round}, {"moved_limits", limits}, {"objective", b.objective}});
  }
  j["constraint_bias_corrections"] = bias;
  return j;
}

void print_report(std::ostream& o, const design::DesignReport& rep, const DesignConfig& c,
                  const uq::JointDistribution& inputs, const nlohmann::json& constraints) {
  const design::DesignResult& result = rep.result;
  o << "GSA shaper design (" << rep.estimator << ", " << rep.flights_per_evaluation
    << " flights per evaluation, " << design::to_string(result.algorithm) << ")\n";
  o << "inputs:";
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    o << (i ? ", " : " ") << inputs.names()[i] << " " << inputs.marginal(i).describe();
  }
  o << "\n";
  for (const auto& choice : rep.choices) o << "automatic choice: " << choice << "\n";
  o << "status: " << result.status << (result.feasible ? "" : " (INFEASIBLE)") << "\n";
  o << "evaluations " << result.evaluations << ", flights " << result.flights << " (+"
    << rep.check_flights << " check), wall time " << fixed(result.wall_time_s, 1) << " s\n";
  if (std::isfinite(result.optimality)) {
    o << "first-order optimality: KKT residual " << fixed(result.optimality, 6) << " (threshold "
      << fixed(result.kkt_threshold, 6) << ")\n";
  }
  if (result.algorithm == design::DesignAlgorithm::kTrustRegion) {
    o << "trust region: " << result.iterations << " Jacobians (" << rep.gradients << "), "
      << result.peak_steps
      << " peak steps, " << result.curved_steps << " curved steps, " << result.bundle_steps
      << " bundle steps\n";
  }
  if (result.starts.size() > 1) {
    o << "starts:";
    for (const auto& s : result.starts) {
      o << " " << s.name << " " << fixed(s.start_objective, 3) << " -> " << fixed(s.objective, 3) << ";";
    }
    o << " spread " << fixed(result.start_spread, 3) << "\n";
  }
  o << "objective " << c.objective << " = " << fixed(result.objective) << "\n\nshaper:\n  T [s]:";
  for (double t : result.shaper.times()) o << " " << fixed(t);
  o << "\n  A    :";
  for (double a : result.shaper.amplitudes()) o << " " << fixed(a);
  // Moments, then the Shapley effects with one column per input (d may be large).
  std::vector<std::pair<std::string, const design::Estimate*>> rows;
  for (const auto& [name, e] : rep.table) rows.emplace_back(name + " (" + rep.estimator + ")", &e);
  // The check is named as such: with a quadrature estimator it is a quadrature too.
  if (rep.check) rows.emplace_back("gsa (check: " + rep.check_kind + ")", &*rep.check);
  auto short_name = [](const std::string& out) { return out.substr(6, out.find("_deg") - 6); };
  o << "\n\n" << std::left << std::setw(26) << "shaper";
  for (const auto& name : kOutputs) o << std::setw(10) << ("mu " + short_name(name)) << std::setw(10) << "sigma";
  o << "\n";
  for (const auto& [name, e] : rows) {
    o << std::setw(26) << name;
    for (const auto& s : e->outputs) o << std::setw(10) << fixed(s.mean) << std::setw(10) << fixed(s.std);
    o << "\n";
  }
  std::vector<int> width;
  o << "\n" << std::setw(26) << "Shapley effects" << std::setw(8) << "output";
  for (const auto& input : inputs.names()) {
    width.push_back(std::max(10, static_cast<int>(input.size()) + 2));
    o << std::setw(width.back()) << input;
  }
  o << "\n";
  for (const auto& [name, e] : rows) {
    for (std::size_t k = 0; k < e->outputs.size(); ++k) {
      o << std::setw(26) << (k == 0 ? name : "") << std::setw(8) << short_name(kOutputs[k]);
      for (std::size_t i = 0; i < e->outputs[k].shapley.size() && i < width.size(); ++i) {
        o << std::setw(width[i]) << fixed(e->outputs[k].shapley[i]);
      }
      o << "\n";
    }
  }
  o << std::right;
  if (!rep.problem.constraints.empty()) o << "\nconstraints:\n";
  for (const auto& jc : constraints) {
    o << "  " << jc["name"].get<std::string>() << ": surrogate "
      << fixed(jc["surrogate"].get<double>());
    if (jc.contains("check")) o << ", check " << fixed(jc["check"].get<double>());
    o << (jc["satisfied"].get<bool>() ? "  holds" : "  VIOLATED") << "\n";
  }
  if (rep.check) {
    o << "\nsurrogate vs check: " << (rep.consistent ? "consistent" : "DISAGREE")
      << " within the stated errors\n";
  }
}

}  // namespace

DesignOutcome run_design(const Context& ctx, const DesignRequest& request) {
  design::DesignSpec spec = design_spec(ctx, request);
  std::unique_ptr<Progress> progress;
  std::string stage;
  spec.progress = [&](const std::string& s, long done, long total) {
    if (s != stage || !progress) {
      if (progress) progress->finish();
      stage = s;
      progress = std::make_unique<Progress>(ctx.err, ctx.progress, s, total);
    }
    progress->update(done);
    if (request.on_progress) request.on_progress(s, done, total);
  };
  design::DesignRun run;
  try {
    run = design::run_design(spec);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (progress) progress->finish();
  if (!run.report) {
    throw ComputationError(run.failure.empty() ? "the design stopped without a result"
                                               : run.failure);
  }
  const design::DesignReport& rep = *run.report;
  nlohmann::json j = report_json(rep, request.config, spec.inputs);
  if (!rep.consistent) {
    ctx.err << "gsashape: warning: the surrogate's mean disagrees with the independent check "
               "beyond their stated errors (see \"agreement\")\n";
  }
  if (!ctx.json && request.print_text) {
    print_report(ctx.out, rep, request.config, spec.inputs, j["constraints"]);
  }
  DesignOutcome outcome;
  outcome.result = std::move(j);
  outcome.design = rep.result;
  outcome.check = rep.check;
  outcome.table = rep.table;
  outcome.consistent = rep.consistent;
  // A design is usable when its constraints hold by the check (or by the
  // surrogate without one); whether it converged is in its status.
  bool holds = rep.result.feasible;
  if (rep.check) {
    holds = true;
    for (const auto& v : rep.constraints) holds = holds && v.satisfied;
  }
  if (!holds) {
    ctx.err << "gsashape: design infeasible: a constraint is violated (see \"constraints\")\n";
  }
  if (!rep.result.converged) {
    ctx.err << "gsashape: warning: the design did not converge: " << rep.result.status << "\n";
  }
  outcome.exit_code = holds ? kExitSuccess : kExitComputationFailed;
  return outcome;
}

}  // namespace gsashape::app
