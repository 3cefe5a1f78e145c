// gsashape pce: PCE statistics of the swing ranges R_alpha and R_beta over the
// uncertain (mass, length), from a tensor Gauss grid (projection) or a
// space-filling design (regression). Same JSON shape as `gsashape mc`.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_flight.hpp"
#include "apps/config_surrogate.hpp"
#include "apps/config_uq.hpp"
#include "apps/format.hpp"
#include "apps/pce_multi_element.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "shaping/design/flight_model.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/index_set.hpp"
#include "uq/batch.hpp"
#include "uq/design.hpp"

namespace gsashape::app::cmd_pce {
namespace {

constexpr std::size_t kShownFailures = 5;

// Most flights of a regression design: 1e6 runs x 66 terms (degree 10) is a
// 530 MB regression matrix, and ~3 h of flights on 2 cores.
constexpr long kMaxPceRuns = 1000000;

// Without --nodes or --design, the tensor grid is used while it has at most this
// many flights (8^3 = 512 for three inputs; about 2 s of flights on 2 cores at 2 ms
// each); beyond it, a Sobol' design with sparse regression (LARS, corrected LOO):
// 8^d grows too fast for more inputs (262,144 flights for six).
constexpr long kMaxAutoGridFlights = 1000;
// Flights of that automatic design per input: six inputs get 300, which the six-input
// example (docs/uncertain-inputs.md) shows is enough for Shapley effects within 0.02.
constexpr long kAutoSamplesPerInput = 50;

struct Options {
  std::optional<long> nodes, samples, degree, seed;
  std::optional<std::string> design, method, solver;
  std::optional<double> qnorm, tolerance;
  std::optional<long> max_flights;
  std::vector<double> split;  ///< --split: breaks of split_input (multi-element)
  std::optional<std::string> split_input;  ///< --split-input (default length)
  std::optional<std::string> allocate;  ///< --allocate: equal | error (with --split)
  UncertainFlags uncertain;
  unsigned threads = 0;
  FlightFlags flight;
};

// The flags as a fit: grid or design, method, degree. @throws UsageError.
struct PcePlan {
  bool grid = true;
  std::string method_text, design_name = "tensor-gauss";
  surrogate::FitMethod method = surrogate::FitMethod::kProjection;
  surrogate::FitOptions fit;
  double qnorm = 1.0;
  long seed = 0, nodes = 0, samples = 0, degree = -1;
  uq::DesignKind kind = uq::DesignKind::kSobol;
  std::string choice;  ///< why the automatic choice fell on a design; empty when chosen by flags
};

PcePlan plan_of(Options& opt, const PceConfig& cfg, std::size_t dimension) {
  PcePlan p;
  if (!opt.design && !opt.nodes && !opt.samples) {
    const double grid = std::pow(static_cast<double>(cfg.nodes), static_cast<double>(dimension));
    if (grid > static_cast<double>(kMaxAutoGridFlights)) {
      opt.design = "sobol";
      opt.samples = kAutoSamplesPerInput * static_cast<long>(dimension);
      if (!opt.method && cfg.method.empty()) opt.method = "lars";
      p.choice = "tensor grid of " + std::to_string(cfg.nodes) + "^" + std::to_string(dimension) +
                 " = " + fmt(grid) + " flights is over " + std::to_string(kMaxAutoGridFlights) +
                 ": Sobol' design of " + std::to_string(*opt.samples) + " flights (" +
                 std::to_string(kAutoSamplesPerInput) + " per input) with " +
                 opt.method.value_or(cfg.method);
    }
  }
  p.grid = !opt.design.has_value();
  if (p.grid && opt.samples) {
    throw UsageError("--samples = " + std::to_string(*opt.samples) +
                     ": expected --design sobol|lhs|mc with it (the grid size is --nodes)");
  }
  if (!p.grid && opt.nodes) {
    throw UsageError("--nodes = " + std::to_string(*opt.nodes) +
                     ": expected either --nodes (grid) or --design with --samples");
  }
  p.method_text =
      opt.method.value_or(!cfg.method.empty() ? cfg.method : (p.grid ? "projection" : "lars"));
  try {
    p.method = surrogate::fit_method_from_string(p.method_text);
  } catch (const std::invalid_argument&) {
    throw UsageError("--method = " + p.method_text +
                     ": expected projection, ols, lars, omp or multi-element");
  }
  if (!p.grid && p.method == surrogate::FitMethod::kProjection) {
    throw UsageError("--method = projection: expected the tensor grid (--nodes), not --design");
  }
  p.qnorm = opt.qnorm.value_or(cfg.qnorm);
  if (!(p.qnorm > 0.0 && p.qnorm <= 1.0)) {
    throw UsageError("--qnorm = " + fmt(p.qnorm) + ": expected 0 < q <= 1");
  }
  p.seed = opt.seed.value_or(static_cast<long>(kDefaultMcSeed));
  if (p.seed < 0) throw UsageError("--seed = " + std::to_string(p.seed) + ": expected >= 0");
  p.fit.method = p.method;
  p.fit.least_squares.backend = parse_solver(opt.solver.value_or(cfg.solver));
  return p;
}

// The design's germ points z and physical points x (and the grid's rule).
struct PcePoints {
  Eigen::MatrixXd z, x;
  surrogate::QuadratureRule rule;
};

PcePoints points_of(const Options& opt, const PceConfig& cfg, PcePlan& p,
                    const uq::JointDistribution& inputs,
                    const std::vector<surrogate::OrthonormalFamily>& families) {
  PcePoints pts;
  if (p.grid) {
    p.nodes = opt.nodes.value_or(cfg.nodes);
    if (p.nodes < 2 || p.nodes > 64) {
      throw UsageError("--nodes = " + std::to_string(p.nodes) + ": expected 2 .. 64");
    }
    pts.rule = surrogate::tensor_gauss_grid(
        families, std::vector<unsigned>(inputs.dimension(), static_cast<unsigned>(p.nodes)));
    pts.z = pts.rule.nodes;
    pts.x = inputs.from_germ_rows(pts.z);
  } else {
    try {
      p.kind = uq::parse_design_kind(*opt.design);
    } catch (const std::invalid_argument&) {
      throw UsageError("--design = \"" + *opt.design + "\": expected one of mc, lhs, sobol");
    }
    p.design_name = uq::to_string(p.kind);
    if (!opt.samples || *opt.samples < 4) {
      throw UsageError("--samples = " +
                       (opt.samples ? std::to_string(*opt.samples) : std::string("(none)")) +
                       ": expected at least 4 flights with --design");
    }
    p.samples = *opt.samples;
    if (p.samples > kMaxPceRuns) {
      throw UsageError("--samples = " + std::to_string(p.samples) + ": expected at most " +
                       std::to_string(kMaxPceRuns) + " flights (the regression matrix holds " +
                       "every run times every term)");
    }
    const Eigen::MatrixXd u =
        uq::make_design(p.kind, static_cast<std::size_t>(p.samples), inputs.dimension(),
                        static_cast<std::uint64_t>(p.seed));
    pts.x = inputs.from_unit_design(u);
    pts.z = inputs.to_germ_rows(pts.x);
  }
  p.degree = opt.degree.value_or(cfg.degree);
  if (opt.degree && (p.degree < 0 || p.degree > 60)) {
    throw UsageError("--degree = " + std::to_string(p.degree) + ": expected 0 .. 60");
  }
  if (p.grid && p.method == surrogate::FitMethod::kProjection) {
    if (p.degree < 0) p.degree = p.nodes - 1;
    if (p.degree > p.nodes - 1) {
      throw UsageError("--degree = " + std::to_string(p.degree) + ": expected <= nodes - 1 = " +
                       std::to_string(p.nodes - 1) + " for projection on the grid");
    }
  }
  return pts;
}

// The surrogate's L2 error is sqrt(loo Var); it bounds both |mean error| and
// (reverse triangle inequality on centred L2 norms) |std error|.
std::vector<OutputReport> pce_reports(const std::vector<surrogate::OutputFit>& fits,
                                      const uq::JointDistribution& inputs) {
  const auto& names = design::flight_outputs();
  std::vector<OutputReport> reports;
  for (std::size_t j = 0; j < fits.size(); ++j) {
    const auto& e = *fits[j].expansion;
    OutputReport r;
    r.name = names[j];
    r.mean = e.mean();
    r.std = std::sqrt(e.variance());
    const double band = std::sqrt(fits[j].loo_error * e.variance());
    if (std::isfinite(band)) {
      r.mean_ci = uq::Interval{r.mean - band, r.mean + band};
      r.std_ci = uq::Interval{std::max(0.0, r.std - band), r.std + band};
    }
    r.inputs = inputs.names();
    // A constant output has no variance to share out: its indices are
    // undefined (NaN, JSON null), as Monte Carlo reports them, not 0.
    const bool varies = has_variance(e.variance(), e.mean());
    constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < inputs.dimension(); ++i) {
      r.sobol_first.push_back(varies ? e.sobol_first(i) : kUndefined);
      r.sobol_total.push_back(varies ? e.sobol_total(i) : kUndefined);
      r.shapley.push_back(varies ? e.shapley(i) : kUndefined);
    }
    reports.push_back(std::move(r));
  }
  return reports;
}

struct PceRun {
  std::size_t dimension = 0;
  uq::BatchResult batch;
  double wall = 0.0;
  std::vector<surrogate::OutputFit> fits;
  std::vector<unsigned> degrees;
};

// Flies the design and fits every output (regression leaves failed flights out).
PceRun fly_and_fit(const Context& ctx, const Options& opt, const PcePlan& p, const PcePoints& pts,
                   const dynamics::FlightScenario& flight, const uq::JointDistribution& inputs,
                   const std::vector<surrogate::OrthonormalFamily>& families) {
  PceRun out;
  out.dimension = inputs.dimension();
  Progress progress(ctx.err, ctx.progress, "flights", static_cast<long>(pts.x.rows()));
  uq::BatchOptions bo;
  bo.threads = opt.threads;
  bo.progress = [&progress](std::size_t done, std::size_t) {
    progress.update(static_cast<long>(done));
  };
  const auto start = std::chrono::steady_clock::now();
  out.batch = uq::evaluate_batch(design::flight_model(flight, inputs.names()), pts.x, bo);
  progress.finish();
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool projection = p.method == surrogate::FitMethod::kProjection;
  const auto& batch = out.batch;
  if (batch.outputs.cols() == 0 || (projection && !batch.ok())) {
    throw ComputationError(std::to_string(batch.failures.size()) + " of " +
                           std::to_string(pts.x.rows()) + " flights failed" +
                           (projection ? " (projection needs every grid node)" : "") +
                           (batch.failures.empty() ? "" : ": " + batch.failures.front().message));
  }
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < pts.x.rows(); ++k)
    if (batch.outputs.row(k).allFinite()) keep.push_back(k);
  Eigen::MatrixXd zk(static_cast<Eigen::Index>(keep.size()), pts.z.cols());
  Eigen::MatrixXd yk(static_cast<Eigen::Index>(keep.size()), batch.outputs.cols());
  for (std::size_t k = 0; k < keep.size(); ++k) {
    zk.row(static_cast<Eigen::Index>(k)) = pts.z.row(keep[k]);
    yk.row(static_cast<Eigen::Index>(k)) = batch.outputs.row(keep[k]);
  }
  auto m = surrogate::fit_outputs(
      families, zk, yk,
      {projection ? &pts.rule : nullptr, static_cast<int>(p.degree), p.qnorm, p.fit});
  out.fits = std::move(m.outputs);
  out.degrees = std::move(m.degree);
  const auto& names = design::flight_outputs();
  for (std::size_t j = 0; j < out.fits.size(); ++j) {
    if (!out.fits[j].ok()) throw ComputationError(names[j] + ": " + out.fits[j].report.message);
  }
  return out;
}

nlohmann::json pce_json(const PcePlan& p, const PceRun& run, Eigen::Index flights,
                        const uq::JointDistribution& inputs,
                        const std::vector<OutputReport>& reports) {
  const auto& batch = run.batch;
  nlohmann::json j{{"flights", flights},
                   {"estimator", "pce"},
                   {"seed", p.seed},
                   {"design", p.design_name},
                   {"method", p.method_text},
                   {"qnorm", p.qnorm},
                   {"ci_method", "leave-one-out error band: +- sqrt(loo_error * variance)"},
                   {"evaluated", batch.evaluated},
                   {"failed", batch.failures.size()},
                   {"wall_time_s", run.wall},
                   {"inputs", nlohmann::json::object()},
                   {"outputs", outputs_json(reports)}};
  if (p.grid) j["nodes"] = p.nodes;
  if (!p.choice.empty()) j["automatic_choice"] = p.choice;
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    j["inputs"][inputs.names()[i]] = inputs.marginal(i).describe();
  }
  const auto& names = design::flight_outputs();
  for (std::size_t k = 0; k < run.fits.size(); ++k) {
    auto& o = j["outputs"][names[k]];
    o["loo_error"] = run.fits[k].loo_error;
    o["degree"] = run.degrees[k];
    o["terms"] = run.fits[k].expansion->basis().size();
  }
  if (!batch.failures.empty()) {
    j["failures"] = nlohmann::json::array();
    for (std::size_t i = 0; i < std::min(kShownFailures, batch.failures.size()); ++i) {
      j["failures"].push_back(
          {{"index", batch.failures[i].index}, {"message", batch.failures[i].message}});
    }
  }
  return j;
}

void print_pce(std::ostream& o, const PcePlan& p, const PceRun& run, Eigen::Index flights,
               const std::vector<OutputReport>& reports) {
  o << "PCE: " << flights << " flights ("
    << (p.grid ? std::to_string(p.nodes) + "^" + std::to_string(run.dimension) + " tensor Gauss grid"
               : p.design_name + " design, seed " + std::to_string(p.seed))
    << "), method " << p.method_text << ", " << std::fixed << std::setprecision(1) << run.wall
    << " s\n";
  o.unsetf(std::ios::fixed);
  if (!p.choice.empty()) o << "automatic choice: " << p.choice << "\n";
  const auto& names = design::flight_outputs();
  for (std::size_t k = 0; k < run.fits.size(); ++k) {
    o << names[k] << ": degree " << run.degrees[k] << ", " << run.fits[k].expansion->basis().size()
      << " terms, LOO error " << std::setprecision(3) << run.fits[k].loo_error << "\n";
  }
  o << "\n";
  print_outputs(o, reports, "LOO band");
  o << "\nLOO bands: the surrogate's leave-one-out error, +- sqrt(loo_error * variance), not a "
       "sampling CI.\n";
}

// --method multi-element: the adaptive piecewise PCE (apps/pce_multi_element).
int run_multi_element(const Context& ctx, const Options& opt) {
  MultiElementRequest me{uncertain_inputs(ctx, opt.uncertain),
                         flight_scenario(ctx, opt.flight)};
  me.flight.plant.validate();
  if (opt.max_flights) me.max_flights = *opt.max_flights;
  if (opt.tolerance) me.tolerance = *opt.tolerance;
  if (opt.degree) me.degree = static_cast<unsigned>(*opt.degree);
  me.threads = opt.threads;
  return run_multi_element_pce(ctx, me);
}

// --method multi-element --split: the given split, regression per element.
int run_split(const Context& ctx, const Options& opt) {
  if (opt.max_flights || opt.tolerance) {
    throw UsageError("--max-flights/--tolerance: expected no --split with them (they steer the "
                     "adaptive split)");
  }
  if (opt.nodes) {
    throw UsageError("--nodes = " + std::to_string(*opt.nodes) +
                     ": expected --samples with --split (each element gets its own design)");
  }
  SplitRequest sr{uncertain_inputs(ctx, opt.uncertain), flight_scenario(ctx, opt.flight), opt.split};
  sr.flight.plant.validate();
  if (opt.samples) {
    if (*opt.samples < 4) {
      throw UsageError("--samples = " + std::to_string(*opt.samples) + ": expected >= 4 flights");
    }
    if (*opt.samples > static_cast<long>(kMaxPceRuns)) {
      throw UsageError("--samples = " + std::to_string(*opt.samples) + ": expected at most " +
                       std::to_string(kMaxPceRuns) + " flights");
    }
    sr.samples = *opt.samples;
  }
  if (opt.design) sr.design = *opt.design;
  if (opt.seed) {
    if (*opt.seed < 0) {
      throw UsageError("--seed = " + std::to_string(*opt.seed) + ": expected >= 0");
    }
    sr.seed = *opt.seed;
  }
  if (opt.degree) sr.max_degree = *opt.degree;
  if (opt.allocate) sr.allocate = *opt.allocate;
  if (opt.split_input) sr.split_input = canonical_or_throw("--split-input", *opt.split_input);
  sr.threads = opt.threads;
  return run_split_pce(ctx, sr);
}

int run(const Context& ctx, const Options& opt) {
  const auto& cfg = ctx.config.get<PceConfig>();
  const bool multi = opt.method.value_or(cfg.method) == "multi-element";
  if (!opt.split.empty() && !multi) {
    throw UsageError("--split: expected --method multi-element with it");
  }
  if (opt.split_input && opt.split.empty()) {
    throw UsageError("--split-input: expected --method multi-element --split with it");
  }
  if (opt.allocate && opt.split.empty()) {
    throw UsageError("--allocate: expected --method multi-element --split with it");
  }
  if (multi && !opt.split.empty()) return run_split(ctx, opt);
  if (multi) return run_multi_element(ctx, opt);
  if (opt.max_flights || opt.tolerance) {
    throw UsageError("--max-flights/--tolerance: expected --method multi-element with them");
  }
  const uq::JointDistribution inputs = uncertain_inputs(ctx, opt.uncertain);
  Options chosen = opt;
  PcePlan p = plan_of(chosen, cfg, inputs.dimension());
  const dynamics::FlightScenario flight = flight_scenario(ctx, opt.flight);
  const std::vector<surrogate::OrthonormalFamily> families = surrogate::families_of(inputs);
  const PcePoints pts = points_of(chosen, cfg, p, inputs, families);
  if (!p.grid && p.degree >= 0) {
    // More candidate terms than runs: the regression is underdetermined and
    // its indices come out arbitrary (S_first 0, S_total 1). Say so.
    const std::size_t terms = surrogate::MultiIndexSet::hyperbolic(
                                  inputs.dimension(), static_cast<unsigned>(p.degree), p.qnorm)
                                  .size();
    if (terms > static_cast<std::size_t>(pts.x.rows())) {
      ctx.err << "gsashape: warning: --degree " << p.degree << " has " << terms
              << " candidate terms for " << pts.x.rows()
              << " flights: the fit is underdetermined and its indices are unreliable "
                 "(use fewer terms than flights, or omit --degree)\n";
    }
  }
  const PceRun fitted = fly_and_fit(ctx, opt, p, pts, flight, inputs, families);
  const std::vector<OutputReport> reports = pce_reports(fitted.fits, inputs);
  if (ctx.json) {
    ctx.out << pce_json(p, fitted, pts.x.rows(), inputs, reports).dump(2) << "\n";
  } else {
    print_pce(ctx.out, p, fitted, pts.x.rows(), reports);
  }
  const auto& failures = fitted.batch.failures;
  if (!failures.empty()) {
    ctx.err << "gsashape: " << failures.size() << " of " << pts.x.rows()
            << " flights failed and were left out of the fit:\n";
    for (std::size_t i = 0; i < std::min(kShownFailures, failures.size()); ++i) {
      ctx.err << "  flight " << failures[i].index << ": " << failures[i].message << "\n";
    }
    return kExitComputationFailed;
  }
  return kExitSuccess;
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--nodes", opt->nodes,
                 "Tensor Gauss grid: N points per input, N^d flights for d inputs (default 8; [pce] "
                 "nodes; without --nodes or --design, more than 1000 grid flights switch to a "
                 "Sobol' design of 50 d flights with lars)");
  sub.add_option("--design", opt->design,
                 "Regression design instead of the grid: sobol, lhs or mc (with --samples)");
  sub.add_option("--samples", opt->samples, "Flights of the regression design");
  sub.add_option("--degree", opt->degree,
                 "Total degree (default: nodes - 1 on the grid; adaptive 1..10 by corrected LOO "
                 "on a design)");
  sub.add_option(
      "--method", opt->method,
      "projection | ols | lars | omp (default projection on the grid, lars on a design) | "
      "multi-element (adaptive: splits where the error is, --max-flights, --tolerance)");
  sub.add_option("--split", opt->split,
                 "multi-element: cable length breaks [m] instead of the adaptive split (e.g. 0.5, "
                 "where the short-cable resonance starts on the paper's bounds), with sparse "
                 "regression (lars) on its own --design of --samples / elements flights in each "
                 "element (default samples max(100, 50 d)); --degree caps each element's degree "
                 "(default 8)")
      ->delimiter(',');
  sub.add_option("--split-input", opt->split_input,
                 "with --split: the uncertain input the breaks cut, by its key (default length; "
                 "any uniform input, e.g. reference.scale with --uncertain reference.scale=...)");
  sub.add_option("--allocate", opt->allocate,
                 "with --split: error (default: half the flights shared equally, the rest by the "
                 "elements' estimated error contributions, keeping every flight) or equal");
  sub.add_option("--max-flights", opt->max_flights,
                 "multi-element: flight budget of the adaptation (default 100)");
  sub.add_option("--tolerance", opt->tolerance,
                 "multi-element: stop when the estimated relative mean-square error is below "
                 "(default 1e-4)");
  sub.add_option("--qnorm", opt->qnorm, "Hyperbolic truncation q in (0, 1] (default 1)");
  sub.add_option("--solver", opt->solver, "Least-squares QR: auto | householder | colpiv | spqr");
  add_uncertain_flags(sub, opt->uncertain);
  sub.add_option("--seed", opt->seed, "Seed of the regression design (default 20251214)");
  sub.add_option("--threads", opt->threads, "Worker threads (default 0 = all cores)");
  add_flight_flags(sub, opt->flight);

  return [opt](const Context& ctx) { return run(ctx, *opt); };
}

const CommandRegistrar kReg{
    {"pce",
     "Polynomial chaos statistics, Sobol and Shapley indices of the swing ranges over (m, L)",
     "Examples:\n"
     "  gsashape pce --json                                # 8x8 Gauss grid, projection\n"
     "  gsashape pce --nodes 12 --shaper-file robust.json\n"
     "  gsashape pce --design sobol --samples 128 --method lars\n",
     45, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_pce
