// gsashape pce: PCE statistics of the swing ranges R_alpha and R_beta over the
// uncertain (mass, length), from a tensor Gauss grid (projection) or a
// space-filling design (regression). Same JSON shape as `gsashape mc`.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_surrogate.hpp"
#include "apps/config_uq.hpp"
#include "shaping/design/flight_model.hpp"
#include "apps/config_flight.hpp"
#include "apps/pce_multi_element.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "surrogate/fit.hpp"
#include "uq/batch.hpp"
#include "uq/design.hpp"

namespace gsashape::app {
namespace {

constexpr std::size_t kShownFailures = 5;

struct Options {
  std::optional<long> nodes, samples, degree, seed;
  std::optional<std::string> design, method, solver;
  std::optional<double> qnorm, tolerance;
  std::optional<long> max_flights;
  std::string mass, length;
  unsigned threads = 0;
  FlightFlags flight;
};

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--nodes", opt->nodes,
                 "Tensor Gauss grid: N points per input, N^2 flights (default 8; [pce] nodes)");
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
  sub.add_option("--max-flights", opt->max_flights,
                 "multi-element: flight budget of the adaptation (default 100)");
  sub.add_option("--tolerance", opt->tolerance,
                 "multi-element: stop when the estimated relative mean-square error is below "
                 "(default 1e-4)");
  sub.add_option("--qnorm", opt->qnorm, "Hyperbolic truncation q in (0, 1] (default 1)");
  sub.add_option("--solver", opt->solver, "Least-squares QR: auto | householder | colpiv | spqr");
  sub.add_option("--mass", opt->mass, "Payload mass bounds LO:HI [kg], uniform (default 0.2:1)");
  sub.add_option("--length", opt->length,
                 "Cable length bounds LO:HI [m], uniform (default 0.2:1.8)");
  sub.add_option("--seed", opt->seed, "Seed of the regression design (default 20251214)");
  sub.add_option("--threads", opt->threads, "Worker threads (default 0 = all cores)");
  add_flight_flags(sub, opt->flight);

  return [opt](const Context& ctx) {
    const auto& cfg = ctx.config.get<PceConfig>();
    const bool grid = !opt->design.has_value();
    if (grid && opt->samples) {
      throw UsageError("--samples = " + std::to_string(*opt->samples) +
                       ": expected --design sobol|lhs|mc with it (the grid size is --nodes)");
    }
    if (!grid && opt->nodes) {
      throw UsageError("--nodes = " + std::to_string(*opt->nodes) +
                       ": expected either --nodes (grid) or --design with --samples");
    }
    const std::string method_text =
        opt->method.value_or(!cfg.method.empty() ? cfg.method : (grid ? "projection" : "lars"));
    if (method_text == "multi-element") {
      MultiElementRequest me{uncertain_inputs(ctx, opt->mass, opt->length),
                             flight_scenario(ctx, opt->flight)};
      me.flight.plant.validate();
      if (opt->max_flights) me.max_flights = *opt->max_flights;
      if (opt->tolerance) me.tolerance = *opt->tolerance;
      if (opt->degree) me.degree = static_cast<unsigned>(*opt->degree);
      me.threads = opt->threads;
      return run_multi_element_pce(ctx, me);
    }
    if (opt->max_flights || opt->tolerance) {
      throw UsageError("--max-flights/--tolerance: expected --method multi-element with them");
    }
    surrogate::FitMethod method;
    try {
      method = surrogate::fit_method_from_string(method_text);
    } catch (const std::invalid_argument&) {
      throw UsageError("--method = " + method_text +
                       ": expected projection, ols, lars, omp or multi-element");
    }
    if (!grid && method == surrogate::FitMethod::kProjection) {
      throw UsageError("--method = projection: expected the tensor grid (--nodes), not --design");
    }
    const double qnorm = opt->qnorm.value_or(cfg.qnorm);
    if (!(qnorm > 0.0 && qnorm <= 1.0)) {
      throw UsageError("--qnorm = " + std::to_string(qnorm) + ": expected 0 < q <= 1");
    }
    const long seed = opt->seed.value_or(static_cast<long>(kDefaultMcSeed));
    if (seed < 0) throw UsageError("--seed = " + std::to_string(seed) + ": expected >= 0");
    surrogate::FitOptions fo;
    fo.method = method;
    const std::string solver = opt->solver.value_or(cfg.solver);
    fo.least_squares.backend = parse_solver(solver);

    const uq::JointDistribution inputs = uncertain_inputs(ctx, opt->mass, opt->length);
    const dynamics::FlightScenario flight = flight_scenario(ctx, opt->flight);
    const std::vector<surrogate::OrthonormalFamily> families = surrogate::families_of(inputs);

    // Germ points z and physical points x of the design.
    Eigen::MatrixXd z, x;
    surrogate::QuadratureRule rule;
    long nodes = 0, samples = 0;
    std::string design_name = "tensor-gauss";
    if (grid) {
      nodes = opt->nodes.value_or(cfg.nodes);
      if (nodes < 2 || nodes > 64) {
        throw UsageError("--nodes = " + std::to_string(nodes) + ": expected 2 .. 64");
      }
      rule = surrogate::tensor_gauss_grid(
          families, std::vector<unsigned>(inputs.dimension(), static_cast<unsigned>(nodes)));
      z = rule.nodes;
    } else {
      uq::DesignKind kind;
      try {
        kind = uq::parse_design_kind(*opt->design);
      } catch (const std::invalid_argument&) {
        throw UsageError("--design = \"" + *opt->design + "\": expected one of mc, lhs, sobol");
      }
      design_name = uq::to_string(kind);
      if (!opt->samples || *opt->samples < 4) {
        throw UsageError("--samples = " +
                         (opt->samples ? std::to_string(*opt->samples) : std::string("(none)")) +
                         ": expected at least 4 flights with --design");
      }
      samples = *opt->samples;
      const Eigen::MatrixXd u =
          uq::make_design(kind, static_cast<std::size_t>(samples), inputs.dimension(),
                          static_cast<std::uint64_t>(seed));
      x = inputs.from_unit_design(u);
      z.resize(x.rows(), x.cols());
      for (Eigen::Index k = 0; k < x.rows(); ++k)
        for (Eigen::Index i = 0; i < x.cols(); ++i)
          z(k, i) = inputs.marginal(static_cast<std::size_t>(i)).to_germ(x(k, i));
    }
    if (grid) {
      x.resize(z.rows(), z.cols());
      for (Eigen::Index k = 0; k < z.rows(); ++k)
        for (Eigen::Index i = 0; i < z.cols(); ++i)
          x(k, i) = inputs.marginal(static_cast<std::size_t>(i)).from_germ(z(k, i));
    }
    long degree = opt->degree.value_or(cfg.degree);
    if (opt->degree && (degree < 0 || degree > 60)) {
      throw UsageError("--degree = " + std::to_string(degree) + ": expected 0 .. 60");
    }
    if (grid && method == surrogate::FitMethod::kProjection) {
      if (degree < 0) degree = nodes - 1;
      if (degree > nodes - 1) {
        throw UsageError("--degree = " + std::to_string(degree) + ": expected <= nodes - 1 = " +
                         std::to_string(nodes - 1) + " for projection on the grid");
      }
    }

    Progress progress(ctx.err, ctx.progress, "flights", static_cast<long>(x.rows()));
    uq::BatchOptions bo;
    bo.threads = opt->threads;
    bo.progress = [&progress](std::size_t done, std::size_t) {
      progress.update(static_cast<long>(done));
    };
    const auto start = std::chrono::steady_clock::now();
    const uq::BatchResult batch = uq::evaluate_batch(design::flight_model(flight, inputs.names()), x, bo);
    progress.finish();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (batch.outputs.cols() == 0 || (method == surrogate::FitMethod::kProjection && !batch.ok())) {
      throw ComputationError(std::to_string(batch.failures.size()) + " of " +
                             std::to_string(x.rows()) + " flights failed" +
                             (method == surrogate::FitMethod::kProjection
                                  ? " (projection needs every grid node)"
                                  : "") +
                             (batch.failures.empty() ? "" : ": " + batch.failures.front().message));
    }
    // Regression: leave the failed runs out.
    std::vector<Eigen::Index> keep;
    for (Eigen::Index k = 0; k < x.rows(); ++k)
      if (batch.outputs.row(k).allFinite()) keep.push_back(k);
    Eigen::MatrixXd zk(static_cast<Eigen::Index>(keep.size()), z.cols());
    Eigen::MatrixXd yk(static_cast<Eigen::Index>(keep.size()), batch.outputs.cols());
    for (std::size_t k = 0; k < keep.size(); ++k) {
      zk.row(static_cast<Eigen::Index>(k)) = z.row(keep[k]);
      yk.row(static_cast<Eigen::Index>(k)) = batch.outputs.row(keep[k]);
    }

    std::vector<surrogate::OutputFit> fits;
    std::vector<unsigned> degrees(static_cast<std::size_t>(yk.cols()));
    {
      const bool projection = method == surrogate::FitMethod::kProjection;
      auto m = surrogate::fit_outputs(
          families, zk, yk, {projection ? &rule : nullptr, static_cast<int>(degree), qnorm, fo});
      fits = std::move(m.outputs);
      degrees = std::move(m.degree);
    }
    const auto& names = design::flight_outputs();
    for (std::size_t j = 0; j < fits.size(); ++j) {
      if (!fits[j].ok()) throw ComputationError(names[j] + ": " + fits[j].report.message);
    }

    // The surrogate's L2 error is sqrt(loo Var); it bounds both |mean error| and
    // (reverse triangle inequality on centred L2 norms) |std error|.
    std::vector<OutputReport> reports;
    for (std::size_t j = 0; j < fits.size(); ++j) {
      const auto& e = *fits[j].expansion;
      OutputReport r;
      r.name = names[j];
      r.mean = e.mean();
      r.std = std::sqrt(e.variance());
      const double band = std::sqrt(fits[j].loo_error * e.variance());
      if (std::isfinite(band)) {
        r.mean_ci = Ci{r.mean - band, r.mean + band};
        r.std_ci = Ci{std::max(0.0, r.std - band), r.std + band};
      }
      r.inputs = inputs.names();
      for (std::size_t i = 0; i < inputs.dimension(); ++i) {
        r.sobol_first.push_back(e.sobol_first(i));
        r.sobol_total.push_back(e.sobol_total(i));
        r.shapley.push_back(e.shapley(i));
      }
      reports.push_back(std::move(r));
    }

    if (ctx.json) {
      nlohmann::json j{{"flights", x.rows()},
                       {"estimator", "pce"},
                       {"seed", seed},
                       {"design", design_name},
                       {"method", method_text},
                       {"qnorm", qnorm},
                       {"ci_method", "surrogate error band: +- sqrt(loo_error * variance)"},
                       {"evaluated", batch.evaluated},
                       {"failed", batch.failures.size()},
                       {"wall_time_s", wall},
                       {"inputs", nlohmann::json::object()},
                       {"outputs", outputs_json(reports)}};
      if (grid) j["nodes"] = nodes;
      for (std::size_t i = 0; i < inputs.dimension(); ++i) {
        j["inputs"][inputs.names()[i]] = inputs.marginal(i).describe();
      }
      for (std::size_t k = 0; k < fits.size(); ++k) {
        auto& o = j["outputs"][names[k]];
        o["loo_error"] = fits[k].loo_error;
        o["degree"] = degrees[k];
        o["terms"] = fits[k].expansion->basis().size();
      }
      if (!batch.failures.empty()) {
        j["failures"] = nlohmann::json::array();
        for (std::size_t i = 0; i < std::min(kShownFailures, batch.failures.size()); ++i) {
          j["failures"].push_back(
              {{"index", batch.failures[i].index}, {"message", batch.failures[i].message}});
        }
      }
      ctx.out << j.dump(2) << "\n";
    } else {
      auto& o = ctx.out;
      o << "PCE: " << x.rows() << " flights ("
        << (grid ? std::to_string(nodes) + "x" + std::to_string(nodes) + " tensor Gauss grid"
                 : design_name + " design, seed " + std::to_string(seed))
        << "), method " << method_text << ", " << std::fixed << std::setprecision(1) << wall
        << " s\n";
      o.unsetf(std::ios::fixed);
      for (std::size_t k = 0; k < fits.size(); ++k) {
        o << names[k] << ": degree " << degrees[k] << ", " << fits[k].expansion->basis().size()
          << " terms, LOO error " << std::setprecision(3) << fits[k].loo_error << "\n";
      }
      o << "\n";
      print_outputs(o, reports, 0.0);
      o << "\nbands: the surrogate's error, +- sqrt(loo_error * variance), not a sampling CI.\n";
    }
    if (!batch.failures.empty()) {
      ctx.err << "gsashape: " << batch.failures.size() << " of " << x.rows()
              << " flights failed and were left out of the fit:\n";
      for (std::size_t i = 0; i < std::min(kShownFailures, batch.failures.size()); ++i) {
        ctx.err << "  flight " << batch.failures[i].index << ": " << batch.failures[i].message
                << "\n";
      }
      return kExitComputationFailed;
    }
    return kExitSuccess;
  };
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
}  // namespace gsashape::app
