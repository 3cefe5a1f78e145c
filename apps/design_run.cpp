#include "apps/design_run.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>

#include "apps/config_uq.hpp"
#include "apps/flight_model.hpp"
#include "apps/flight_setup.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "shaping/classic.hpp"
#include "shaping/design_optimizer.hpp"

namespace gsashape::app {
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
  t.get("modes", c.modes);
}
const ConfigSection<DesignConfig> kDesignSection{"design", &read_design};

const std::vector<std::string> kOutputs = {"range_alpha_deg", "range_beta_deg"};
const std::vector<std::string> kInputs = {kMassInput, kLengthInput};

std::size_t output_index(const std::string& field, const std::string& s) {
  if (s == "alpha" || s == "range_alpha_deg" || s == "a") return 0;
  if (s == "beta" || s == "range_beta_deg" || s == "b") return 1;
  throw UsageError(field + " output = \"" + s + "\": expected alpha or beta");
}

std::size_t input_index(const std::string& field, const std::string& s) {
  if (s == "m" || s == "mass") return 0;
  if (s == "L" || s == "l" || s == "length") return 1;
  throw UsageError(field + " input = \"" + s + "\": expected mass (m) or length (L)");
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t b = 0;
  while (true) {
    const auto e = s.find(sep, b);
    parts.push_back(s.substr(b, e == std::string::npos ? e : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return parts;
}

// "mean:alpha", "std:beta", "q0.9:alpha", "shapley:length:alpha", ...
shaping::StatisticRef parse_statistic(const std::string& field, const std::string& text) {
  using K = shaping::StatisticRef::Kind;
  const auto parts = split(text, ':');
  shaping::StatisticRef r;
  const std::string& kind = parts[0];
  const bool indexed = kind == "sobol_first" || kind == "sobol_total" || kind == "shapley";
  if (parts.size() != (indexed ? 3u : 2u)) {
    throw UsageError(field + " = \"" + text +
                     "\": expected KIND:OUTPUT (mean, std, variance, qP) "
                     "or KIND:INPUT:OUTPUT (sobol_first, sobol_total, shapley)");
  }
  if (kind == "mean")
    r.kind = K::kMean;
  else if (kind == "std")
    r.kind = K::kStd;
  else if (kind == "variance")
    r.kind = K::kVariance;
  else if (kind == "sobol_first")
    r.kind = K::kSobolFirst;
  else if (kind == "sobol_total")
    r.kind = K::kSobolTotal;
  else if (kind == "shapley")
    r.kind = K::kShapley;
  else if (kind.size() > 1 && kind[0] == 'q') {
    r.kind = K::kQuantile;
    r.p = parse_double(field + " quantile level", kind.substr(1));
    if (!(r.p > 0.0 && r.p < 1.0)) {
      throw UsageError(field + " = \"" + text + "\": expected a quantile level 0 < P < 1");
    }
  } else {
    throw UsageError(field + " kind = \"" + kind +
                     "\": expected mean, std, variance, qP, sobol_first, sobol_total or shapley");
  }
  if (indexed) r.input = input_index(field, parts[1]);
  r.output = output_index(field, parts.back());
  return r;
}

// "mean:alpha,mean:beta" or "1*mean:alpha,0.5*std:beta"
std::vector<shaping::ObjectiveTerm> parse_objective(const std::string& text) {
  std::vector<shaping::ObjectiveTerm> terms;
  for (const auto& item : split(text, ',')) {
    shaping::ObjectiveTerm t;
    std::string stat = item;
    if (const auto star = item.find('*'); star != std::string::npos) {
      t.weight = parse_double("--objective weight", item.substr(0, star));
      stat = item.substr(star + 1);
    }
    t.statistic = parse_statistic("--objective", stat);
    terms.push_back(t);
  }
  return terms;
}

// "shapley:length:alpha<=0.85"
shaping::DesignConstraint parse_constraint(const std::string& field, const std::string& text) {
  const auto le = text.find("<="), ge = text.find(">=");
  if ((le == std::string::npos) == (ge == std::string::npos)) {
    throw UsageError(field + " = \"" + text + "\": expected STATISTIC<=LIMIT or STATISTIC>=LIMIT");
  }
  const auto pos = le != std::string::npos ? le : ge;
  shaping::DesignConstraint c;
  c.statistic = parse_statistic(field, text.substr(0, pos));
  c.upper = le != std::string::npos;
  c.limit = parse_double(field + " limit", text.substr(pos + 2));
  c.name = shaping::describe(c.statistic, kInputs, kOutputs) + (c.upper ? " <= " : " >= ") +
           text.substr(pos + 2);
  return c;
}

// "L:alpha:0.85" -> shapley(length, range_alpha_deg) <= 0.85
shaping::DesignConstraint parse_shapley_limit(const std::string& text) {
  const auto parts = split(text, ':');
  if (parts.size() != 3) {
    throw UsageError("--shapley-limit = \"" + text +
                     "\": expected INPUT:OUTPUT:MAX, e.g. L:alpha:0.85");
  }
  return parse_constraint("--shapley-limit",
                          "shapley:" + parts[0] + ":" + parts[1] + "<=" + parts[2]);
}

std::vector<OutputReport> reports_of(const shaping::Estimate& e) {
  std::vector<OutputReport> out;
  for (std::size_t k = 0; k < e.outputs.size(); ++k) {
    const auto& s = e.outputs[k];
    OutputReport r;
    r.name = kOutputs.at(k);
    r.mean = s.mean;
    r.std = s.std;
    r.mean_ci = Ci{s.mean_ci.lo, s.mean_ci.hi};
    r.std_ci = Ci{s.std_ci.lo, s.std_ci.hi};
    r.inputs = kInputs;
    r.sobol_first = s.sobol_first;
    r.sobol_total = s.sobol_total;
    r.shapley = s.shapley;
    for (const auto& c : s.sobol_first_ci) r.sobol_first_ci.push_back({c.lo, c.hi});
    for (const auto& c : s.sobol_total_ci) r.sobol_total_ci.push_back({c.lo, c.hi});
    for (const auto& c : s.shapley_ci) r.shapley_ci.push_back({c.lo, c.hi});
    out.push_back(std::move(r));
  }
  return out;
}

// The confidence interval of a statistic from an estimate, when it has one.
std::optional<uq::Interval> interval_of(const shaping::Estimate& e,
                                        const shaping::StatisticRef& r) {
  using K = shaping::StatisticRef::Kind;
  const auto& s = e.outputs.at(r.output);
  switch (r.kind) {
    case K::kMean:
      return s.mean_ci;
    case K::kStd:
      return s.std_ci;
    case K::kShapley:
      if (r.input < s.shapley_ci.size()) return s.shapley_ci[r.input];
      return std::nullopt;
    case K::kSobolFirst:
      if (r.input < s.sobol_first_ci.size()) return s.sobol_first_ci[r.input];
      return std::nullopt;
    case K::kSobolTotal:
      if (r.input < s.sobol_total_ci.size()) return s.sobol_total_ci[r.input];
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

std::string fmt(double v, int precision = 4) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

}  // namespace

nlohmann::json estimate_json(const shaping::Estimate& e) {
  nlohmann::json j = outputs_json(reports_of(e));
  for (std::size_t k = 0; k < e.outputs.size(); ++k) {
    if (std::isfinite(e.outputs[k].loo_error)) {
      j[kOutputs[k]]["loo_error"] = e.outputs[k].loo_error;
      j[kOutputs[k]]["degree"] = e.outputs[k].degree;
      j[kOutputs[k]]["terms"] = e.outputs[k].terms;
    }
  }
  return j;
}

DesignOutcome run_design(const Context& ctx, const DesignRequest& request) {
  const DesignConfig& c = request.config;
  if (c.impulses < 2) {
    throw UsageError("--impulses = " + std::to_string(c.impulses) + ": expected >= 2");
  }
  if (c.estimator != "pce" && c.estimator != "mc") {
    throw UsageError("--estimator = \"" + c.estimator + "\": expected pce or mc");
  }
  if (c.nodes < 2) throw UsageError("--nodes = " + std::to_string(c.nodes) + ": expected >= 2");
  if (c.mc_samples < 2) {
    throw UsageError("--samples = " + std::to_string(c.mc_samples) + ": expected >= 2");
  }
  if (c.check_flights < 0 || (c.check_flights > 0 && c.check_flights < 8)) {
    throw UsageError("--check-flights = " + std::to_string(c.check_flights) +
                     ": expected 0 (skip) or >= 8");
  }
  shaping::DesignProblem problem;
  problem.impulses = static_cast<std::size_t>(c.impulses);
  problem.objective = parse_objective(c.objective);
  for (const auto& s : c.constraints)
    problem.constraints.push_back(parse_constraint("design.constraints", s));
  for (const auto& s : request.constraints)
    problem.constraints.push_back(parse_constraint("--constraint", s));
  for (const auto& s : request.shapley_limits)
    problem.constraints.push_back(parse_shapley_limit(s));
  shaping::OptimizerOptions oo;
  oo.algorithm = shaping::design_algorithm_from_string(c.algorithm);
  oo.max_evaluations = static_cast<int>(c.max_evaluations);
  oo.xtol_rel = c.xtol_rel;
  oo.random_starts = static_cast<int>(c.random_starts);
  oo.seed = static_cast<std::uint64_t>(c.seed);

  FlightSetup flight = flight_setup(ctx);
  // Modes come from the configured nominal flight, whatever --horizon the
  // design flights use: identification needs the full swing record.
  const FlightSetup nominal = flight;
  if (request.horizon) flight.options.duration = *request.horizon;
  if (request.rtol) flight.options.integrator.rtol = *request.rtol;
  if (request.atol) flight.options.integrator.atol = *request.atol;
  flight.plant.validate();
  flight.controller.validate();
  flight.options.validate();
  const uq::JointDistribution inputs =
      uncertain_inputs(ctx, request.mass_bounds, request.length_bounds);

  // Modes -> classic shapers -> t_f and the start.
  const IdentifiedModes modes =
      c.modes.empty() ? identify_nominal_modes(ctx, nominal)
                      : IdentifiedModes{parse_mode_list("--modes", c.modes), "--modes"};
  const std::vector<std::pair<std::string, shaping::Shaper>> classic = {
      {"nonrobust", shaping::cascade_modes(modes.modes, shaping::zv)},
      {"robust", shaping::cascade_modes(modes.modes, shaping::zvd)},
      {"minimax", shaping::cascade_modes(
                      modes.modes, [](const shaping::Mode& m) { return shaping::minimax(m); })},
  };
  const double robust_duration = classic[1].second.duration();
  if (c.free_duration) {
    problem.free_duration = true;
    problem.min_duration = 0.0;
    problem.max_duration = c.max_duration > 0.0 ? c.max_duration : 2.0 * robust_duration;
  } else {
    problem.duration = c.duration > 0.0 ? c.duration : robust_duration;
  }
  dynamics::ImpulseSequence start;
  if (c.start == "robust" || c.start == "minimax" || c.start == "nonrobust") {
    for (const auto& [name, s] : classic) {
      if (name == c.start) start = shaping::to_impulse_sequence(s);
    }
  } else {
    const ShaperFile f = read_shaper_file(c.start);
    start.times = f.times;
    start.amplitudes = f.amplitudes;
    start.validate();
  }
  oo.starts = {start};
  problem.validate();

  // The estimator.
  const auto model = shaped_flight_model(flight);
  std::unique_ptr<shaping::Estimator> estimator;
  std::vector<double> quantiles;
  for (const auto& t : problem.objective) {
    if (t.statistic.kind == shaping::StatisticRef::Kind::kQuantile)
      quantiles.push_back(t.statistic.p);
  }
  for (const auto& k : problem.constraints) {
    if (k.statistic.kind == shaping::StatisticRef::Kind::kQuantile)
      quantiles.push_back(k.statistic.p);
  }
  if (c.estimator == "pce") {
    shaping::PceEstimatorOptions po;
    po.nodes = static_cast<unsigned>(c.nodes);
    po.degree = static_cast<unsigned>(c.degree);
    po.seed = static_cast<std::uint64_t>(c.seed);
    po.quantiles = quantiles;
    estimator = std::make_unique<shaping::PceEstimator>(model, inputs, po);
  } else {
    uq::SensitivityOptions so;
    so.samples = static_cast<std::size_t>(c.mc_samples);
    so.seed = static_cast<std::uint64_t>(c.seed);
    estimator = std::make_unique<shaping::McEstimator>(model, inputs, so, quantiles);
  }

  Progress progress(ctx.err, ctx.progress, "design evaluations", c.max_evaluations);
  oo.progress = [&progress](int k, double, double) { progress.update(k); };
  const shaping::DesignResult result = shaping::optimize_shaper(problem, *estimator, oo);
  progress.finish();
  if (!result.estimate.ok()) {
    throw ComputationError("design: " + result.status);
  }

  // The independent Monte Carlo check: a fresh pick-freeze design with its
  // own seed, 4 flights per base sample for mass and length.
  std::optional<shaping::Estimate> check;
  std::size_t check_flights = 0;
  constexpr std::uint64_t kCheckSeed = 20251215;  // apart from the design's seeds
  if (c.check_flights > 0) {
    uq::SensitivityOptions so;
    so.samples = static_cast<std::size_t>(c.check_flights) / 4;
    so.seed = kCheckSeed;
    Progress pc(ctx.err, ctx.progress, "Monte Carlo check", 1);
    const shaping::McEstimator mc(model, inputs, so, quantiles);
    check = mc.estimate(result.shaper);
    pc.finish();
    check_flights = check->flights;
    if (!check->ok()) throw ComputationError("Monte Carlo check: " + check->message);
  }

  // Constraints by both estimators.
  nlohmann::json constraints = nlohmann::json::array();
  bool all_surrogate = true, all_check = true;
  for (std::size_t i = 0; i < problem.constraints.size(); ++i) {
    const auto& k = problem.constraints[i];
    const double vs = result.constraint_values[i];
    const bool ok_s =
        k.upper ? vs <= k.limit + oo.constraint_tolerance : vs >= k.limit - oo.constraint_tolerance;
    nlohmann::json jc{{"name", k.name},
                      {"limit", k.limit},
                      {"upper", k.upper},
                      {"surrogate", vs},
                      {"satisfied_surrogate", ok_s}};
    all_surrogate = all_surrogate && ok_s;
    bool ok = ok_s;
    if (check) {
      const double vc = shaping::statistic_value(*check, k.statistic);
      const auto ci = interval_of(*check, k.statistic);
      // Within its confidence interval: the limit is not excluded by the CI.
      const bool ok_c = ci ? (k.upper ? ci->lo <= k.limit : ci->hi >= k.limit)
                           : (k.upper ? vc <= k.limit : vc >= k.limit);
      const bool ok_point = k.upper ? vc <= k.limit : vc >= k.limit;
      jc["check"] = vc;
      if (ci) jc["check_ci"] = {ci->lo, ci->hi};
      jc["satisfied_check"] = ok_point;
      jc["satisfied_check_within_ci"] = ok_c;
      all_check = all_check && ok_c;
      ok = ok && ok_c;
    }
    jc["satisfied"] = ok;
    constraints.push_back(jc);
  }

  // Does the surrogate agree with the check within the stated errors?
  nlohmann::json agreement = nlohmann::json::array();
  bool consistent = true;
  if (check) {
    for (std::size_t k = 0; k < kOutputs.size(); ++k) {
      const auto& s = result.estimate.outputs[k];
      const auto& m = check->outputs[k];
      const double diff = std::abs(s.mean - m.mean);
      const double allowed = 0.5 * (s.mean_ci.width() + m.mean_ci.width());
      const bool ok = diff <= allowed;
      consistent = consistent && ok;
      agreement.push_back({{"output", kOutputs[k]},
                           {"statistic", "mean"},
                           {"surrogate", s.mean},
                           {"check", m.mean},
                           {"relative_difference", diff / std::abs(m.mean)},
                           {"allowed", allowed},
                           {"consistent", ok}});
    }
  }

  // The classic shapers under the same bounds, by the same estimator.
  nlohmann::json comparison = nlohmann::json::object();
  std::vector<std::pair<std::string, shaping::Estimate>> table;
  std::size_t comparison_flights = 0;
  if (request.comparison) {
    std::vector<dynamics::ImpulseSequence> shapers{dynamics::ImpulseSequence{}};
    for (const auto& [name, s] : classic) shapers.push_back(shaping::to_impulse_sequence(s));
    const auto estimates = estimator->estimate_many(shapers);
    const std::vector<std::string> names{"none", "nonrobust", "robust", "minimax"};
    for (std::size_t i = 0; i < names.size(); ++i) {
      comparison_flights += estimates[i].flights;
      if (!estimates[i].ok()) throw ComputationError(names[i] + ": " + estimates[i].message);
      comparison[names[i]] = estimate_json(estimates[i]);
      comparison[names[i]]["shaper"] = shaper_json(shapers[i].times, shapers[i].amplitudes);
      table.emplace_back(names[i], estimates[i]);
    }
  }
  table.emplace_back("gsa", result.estimate);

  nlohmann::json jmodes = nlohmann::json::array();
  for (const auto& m : modes.modes) {
    jmodes.push_back({{"frequency_hz", m.frequency_hz}, {"damping_ratio", m.damping_ratio}});
  }
  nlohmann::json j{
      {"shaper", shaper_json(result.shaper.times, result.shaper.amplitudes)},
      {"duration_s", result.shaper.times.back()},
      {"status", result.status},
      {"converged", result.converged},
      {"feasible", result.feasible},
      {"iterations", result.evaluations},
      {"flights", result.flights + check_flights + comparison_flights},
      {"check_flights", check_flights},
      {"comparison_flights", comparison_flights},
      {"design_flights", result.flights},
      {"wall_time_s", result.wall_time_s},
      {"estimator", estimator->name()},
      {"flights_per_evaluation", estimator->flights_per_estimate()},
      {"algorithm", shaping::to_string(result.algorithm)},
      {"objective", {{"expression", c.objective}, {"value", result.objective}}},
      {"inputs",
       {{kMassInput, inputs.marginal(0).describe()},
        {kLengthInput, inputs.marginal(1).describe()}}},
      {"modes", jmodes},
      {"modes_source", modes.source},
      {"start", c.start},
      {"surrogate",
       {{"estimator", estimator->name()},
        {"flights", estimator->flights_per_estimate()},
        {"outputs", estimate_json(result.estimate)}}},
      {"constraints", constraints},
  };
  if (check) {
    j["check"] = {{"estimator", "mc"},
                  {"flights", check_flights},
                  {"seed", kCheckSeed},
                  {"objective", shaping::objective_value(problem, *check)},
                  {"outputs", estimate_json(*check)}};
    j["agreement"] = agreement;
    j["surrogate_consistent"] = consistent;
  }
  if (request.comparison) j["comparison"] = comparison;
  nlohmann::json starts = nlohmann::json::array();
  for (const auto& s : result.starts) {
    starts.push_back({{"status", s.status},
                      {"evaluations", s.evaluations},
                      {"objective", s.objective},
                      {"max_violation", s.max_violation},
                      {"history", s.history}});
  }
  j["starts"] = starts;

  if (!consistent) {
    ctx.err << "gsashape: warning: the surrogate's mean disagrees with the Monte Carlo check "
               "beyond their stated errors (see \"agreement\")\n";
  }
  if (!ctx.json && request.print_text) {
    auto& o = ctx.out;
    o << "GSA shaper design (" << estimator->name() << ", " << estimator->flights_per_estimate()
      << " flights per evaluation, " << shaping::to_string(result.algorithm) << ")\n";
    o << "inputs: mass " << inputs.marginal(0).describe() << ", length "
      << inputs.marginal(1).describe() << "\n";
    o << "status: " << result.status << (result.feasible ? "" : " (INFEASIBLE)") << "\n";
    o << "evaluations " << result.evaluations << ", flights " << result.flights << " (+"
      << check_flights << " check), wall time " << fmt(result.wall_time_s, 1) << " s\n";
    o << "objective " << c.objective << " = " << fmt(result.objective) << "\n\nshaper:\n  T [s]:";
    for (double t : result.shaper.times) o << " " << fmt(t);
    o << "\n  A    :";
    for (double a : result.shaper.amplitudes) o << " " << fmt(a);
    o << "\n\n" << std::left << std::setw(18) << "shaper";
    for (const auto& name : kOutputs) {
      o << std::setw(10) << ("mu " + name.substr(6, name.find("_deg") - 6)) << std::setw(10)
        << "sigma" << std::setw(10) << "Sh_mass" << std::setw(10) << "Sh_length";
    }
    o << "\n";
    auto row = [&](const std::string& name, const shaping::Estimate& e) {
      o << std::setw(18) << name;
      for (const auto& s : e.outputs) {
        o << std::setw(10) << fmt(s.mean) << std::setw(10) << fmt(s.std) << std::setw(10)
          << fmt(s.shapley[0]) << std::setw(10) << fmt(s.shapley[1]);
      }
      o << "\n";
    };
    for (const auto& [name, e] : table) row(name + " (" + estimator->name() + ")", e);
    if (check) row("gsa (mc)", *check);
    o << std::right;
    if (!problem.constraints.empty()) o << "\nconstraints:\n";
    for (const auto& jc : constraints) {
      o << "  " << jc["name"].get<std::string>() << ": surrogate "
        << fmt(jc["surrogate"].get<double>());
      if (jc.contains("check")) o << ", check " << fmt(jc["check"].get<double>());
      o << (jc["satisfied"].get<bool>() ? "  holds" : "  VIOLATED") << "\n";
    }
    if (check) {
      o << "\nsurrogate vs check: " << (consistent ? "consistent" : "DISAGREE")
        << " within the stated errors\n";
    }
  }
  DesignOutcome outcome;
  outcome.result = std::move(j);
  outcome.design = result;
  outcome.check = check;
  outcome.table = table;
  outcome.consistent = consistent;
  outcome.exit_code = result.converged || result.feasible ? kExitSuccess : kExitComputationFailed;
  return outcome;
}

}  // namespace gsashape::app
