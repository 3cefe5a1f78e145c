// gsashape design: the surrogate-driven GSA shaper optimiser (spec §6, the
// paper's eq. 9), its independent check (quadrature or Monte Carlo), and the classic shapers
// under the same bounds for comparison. The pipeline is apps/design_run.cpp.
#include <cmath>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/design_run.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"

namespace gsashape::app::cmd_design {
namespace {

struct Options {
  UncertainFlags uncertain;
  std::optional<long> impulses, nodes, degree, samples, max_evaluations, random_starts, seed,
      check_flights;
  std::string duration, objective, estimator, algorithm, start, modes, out, check, gradients;
  std::vector<std::string> shapley_limits, constraints;
  std::optional<double> max_duration, horizon, rtol, atol, loop_tolerance, stall_tolerance;
  bool duration_alias = false;  ///< t_f came as the deprecated --duration
  bool no_comparison = false;
  unsigned threads = 0;
};

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  add_uncertain_flags(sub, opt->uncertain);
  sub.add_option("--impulses", opt->impulses, "Number of impulses N (default 9)");
  auto* shaper_duration = sub.add_option(
      "--shaper-duration", opt->duration,
      "Shaper duration t_f [s], or 'free' (default: the robust shaper's duration)");
  add_deprecated_alias(sub, "--duration", shaper_duration, opt->duration, opt->duration_alias);
  sub.add_option("--max-duration", opt->max_duration,
                 "Upper bound of a free t_f [s] (default twice the robust duration)");
  sub.add_option("--objective", opt->objective,
                 "Weighted statistics to minimise, e.g. 'mean:alpha,mean:beta' (default) or "
                 "'mean:alpha,0.5*std:beta'; kinds mean, std, variance, qP (quantile)");
  sub.add_option("--shapley-limit", opt->shapley_limits,
                 "Shapley constraint INPUT:OUTPUT:MAX, repeatable (the paper's: L:alpha:0.85)");
  sub.add_option("--constraint", opt->constraints,
                 "General constraint STATISTIC<=LIMIT or >=, repeatable, e.g. "
                 "'std:alpha<=1.0' or 'sobol_total:mass:beta>=0.05'");
  sub.add_option("--estimator", opt->estimator,
                 "auto (default: quadrature with an index constraint, else pce), pce "
                 "(polynomial chaos on the 10x10 Gauss grid), quadrature (composite Gauss, 3 "
                 "panels x 4 points per input, no surrogate: exact indices of the rule), "
                 "multi-element (adaptive PCE, adapted on the start), or mc (Monte Carlo "
                 "pick-freeze, the paper's formulation)");
  sub.add_option("--nodes", opt->nodes, "PCE Gauss points per input (default 10: 100 flights)");
  sub.add_option("--degree", opt->degree, "PCE total degree (default nodes - 1)");
  sub.add_option("--samples", opt->samples,
                 "MC estimator base size N per evaluation (4N flights; default 2500 = 10,000 "
                 "flights, as in the paper)");
  sub.add_option("--algorithm", opt->algorithm,
                 "auto (default: trust-region with the pce estimator; with mc, auglag-bobyqa "
                 "without constraints and cobyla with them), trust-region (multi-fidelity: "
                 "multi-start on the corrected superposition model, full flights at the "
                 "centres, stops on a KKT test), auglag-bobyqa, cobyla, or slsqp (NLopt; "
                 "gradients as --gradients); docs/benchmarks.md compares them");
  sub.add_option("--max-evaluations", opt->max_evaluations,
                 "Budget of estimates over the whole design, every start included; one "
                 "estimate is one shaper's flights, a gradient costs one per parameter "
                 "(default 300; never exceeded)");
  sub.add_option("--stall-tolerance", opt->stall_tolerance,
                 "Trust region: stop (not converged) after two cycles in a row that each lower "
                 "the objective by less than this fraction of it (default 1e-5); larger stops "
                 "sooner, e.g. 1e-3 (docs/benchmarks.md), 0 never stops on a stall");
  sub.add_option("--gradients", opt->gradients,
                 "Gradients of the trust region and SLSQP: sensitivity (default: one flight per node with "
                 "forward sensitivities, exact to the flight's tolerance, about the cost of "
                 "the differences' n + 1 flights) or differences (forward differences of "
                 "flights, n + 1 per node)");
  sub.add_option("--start", opt->start,
                 "Starting shaper: classic (default: robust, minimax and nonrobust, each a "
                 "start), robust (the paper's), minimax, nonrobust, or a shaper JSON file");
  sub.add_option("--random-starts", opt->random_starts, "Extra random starts (default 2)");
  sub.add_option("--seed", opt->seed, "Seed of random starts and of the MC estimator (default 1)");
  sub.add_option("--check", opt->check,
                 "Independent check of the design: quadrature (default: composite Gauss, 4 "
                 "panels x 4 points per input, 256 flights, and its error from the same rule on 2 panels, 64 more; nodes apart from the design's), mc "
                 "(pick-freeze with its own seed, --check-flights), or none");
  sub.add_option("--check-flights", opt->check_flights,
                 "Flights of the --check mc Monte Carlo check (default 10000); 0 skips any check");
  sub.add_option("--modes", opt->modes,
                 "Modes f:zeta,... for the classic shapers and t_f (default: identified from "
                 "the nominal flight)");
  sub.add_option("--out", opt->out, "Write the result JSON to this file");
  sub.add_option("--horizon", opt->horizon, "Flight horizon T_f [s] (default 15)");
  sub.add_option("--rtol", opt->rtol, "Integrator relative tolerance");
  sub.add_option("--atol", opt->atol, "Integrator absolute tolerance");
  sub.add_option("--loop-tolerance", opt->loop_tolerance,
                 "Integrator rtol and atol of the flights inside the optimisation loop "
                 "(default 1e-6; never tighter than --rtol/--atol); the reported statistics, "
                 "the check and the comparison fly at --rtol/--atol. 0 = the same in the loop");
  sub.add_option("--threads", opt->threads,
                 "Worker threads of the flights (default 0 = all cores)");
  sub.add_flag("--no-comparison", opt->no_comparison,
               "Skip the table of the classic shapers under the same bounds");

  return [opt](const Context& ctx) {
    warn_deprecated(ctx, opt->duration_alias, "--duration", "--shaper-duration");
    const std::string duration_flag = opt->duration_alias ? "--duration" : "--shaper-duration";
    // Before the optimisation: a bad --out must not lose its result.
    if (!opt->out.empty()) {
      check_output_file("--out", opt->out, {{"--config", ctx.config_path}, {"--start", opt->start}});
    }
    DesignRequest request;
    DesignConfig& c = request.config;
    c = ctx.config.get<DesignConfig>();
    if (opt->impulses) c.impulses = *opt->impulses;
    if (opt->nodes) c.nodes = *opt->nodes;
    if (opt->degree) c.degree = *opt->degree;
    if (opt->samples) c.mc_samples = *opt->samples;
    if (opt->max_evaluations) c.max_evaluations = *opt->max_evaluations;
    if (opt->random_starts) c.random_starts = *opt->random_starts;
    if (opt->seed) c.seed = *opt->seed;
    if (opt->check_flights) c.check_flights = *opt->check_flights;
    if (opt->loop_tolerance) c.loop_tolerance = *opt->loop_tolerance;
    if (opt->stall_tolerance) c.stall_tolerance = *opt->stall_tolerance;
    if (!opt->objective.empty()) c.objective = opt->objective;
    if (!opt->estimator.empty()) c.estimator = opt->estimator;
    if (!opt->algorithm.empty()) c.algorithm = opt->algorithm;
    if (!opt->start.empty()) c.start = opt->start;
    if (!opt->check.empty()) c.check = opt->check;
    if (!opt->gradients.empty()) c.gradients = opt->gradients;
    if (!opt->modes.empty()) c.modes = opt->modes;
    if (opt->max_duration) {
      if (!(*opt->max_duration > 0.0) || !std::isfinite(*opt->max_duration)) {
        throw UsageError("--max-duration = " + fmt(*opt->max_duration) + ": expected a time > 0 s");
      }
      if (opt->duration != "free" && !c.free_duration) {
        throw UsageError("--max-duration = " + fmt(*opt->max_duration) +
                         ": expected --shaper-duration free with it (a fixed t_f has no upper bound)");
      }
      c.max_duration = *opt->max_duration;
      request.max_duration_name = "--max-duration";
    }
    if (opt->duration == "free") {
      c.free_duration = true;
    } else if (!opt->duration.empty()) {
      c.duration = parse_double(duration_flag, opt->duration);
      c.free_duration = false;
      request.duration_name = duration_flag;
      if (opt->max_duration) {
        throw UsageError("--max-duration = " + fmt(*opt->max_duration) +
                         ": expected --shaper-duration free with it (a fixed t_f has no upper bound)");
      }
      c.max_duration = 0.0;  // the config's bound of a free t_f does not apply
      if (!(c.duration > 0.0)) {
        throw UsageError(duration_flag + " = " + opt->duration + ": expected a time > 0 s or 'free'");
      }
    }
    request.uncertain = opt->uncertain;
    request.constraints = opt->constraints;
    request.shapley_limits = opt->shapley_limits;
    request.horizon = opt->horizon;
    request.rtol = opt->rtol;
    request.atol = opt->atol;
    request.comparison = !opt->no_comparison;
    request.threads = opt->threads;
    const DesignOutcome outcome = run_design(ctx, request);
    if (!opt->out.empty()) write_file_atomic(opt->out, outcome.result.dump(2) + "\n");
    if (ctx.json) ctx.out << outcome.result.dump(2) << "\n";
    return outcome.exit_code;
  };
}

const CommandRegistrar kReg{
    {"design", "Optimise a GSA input shaper over uncertain payload mass and cable length",
     "Examples:\n"
     "  gsashape design                                  # the paper's standard GSA shaper\n"
     "  gsashape design --shapley-limit L:alpha:0.85     # the Shapley variant\n"
     "  gsashape design --mass 0.5:2 --length 0.5:3 --out redesign.json\n"
     "  gsashape design --estimator mc --samples 2500    # the paper's formulation (slow)\n",
     60, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_design
