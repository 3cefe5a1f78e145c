// gsashape fit: a polynomial chaos expansion fitted to any table of runs, with
// its moments, Sobol indices and Shapley effects, and optionally saved for
// `gsashape eval`.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <set>

#include "apps/cli.hpp"
#include "apps/config_surrogate.hpp"
#include "apps/distribution_spec.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"
#include "apps/stats_json.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/grid_match.hpp"

namespace gsashape::app::cmd_fit {
namespace {

struct Options {
  std::string data, save;
  std::vector<std::string> inputs, outputs;
  std::optional<std::string> method, solver;
  std::optional<long> degree;
  std::optional<double> qnorm;
};

// Germ coordinates of every input column; a point outside a bounded support is bad input.
Eigen::MatrixXd to_germ(const CsvTable& t, const std::vector<std::string>& names,
                        const std::vector<uq::Distribution>& dists) {
  Eigen::MatrixXd z(static_cast<Eigen::Index>(t.rows.size()),
                    static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::size_t c = t.column(names[i]);
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
      const double x = t.rows[k][c];
      if (!(x >= dists[i].lower() && x <= dists[i].upper())) {
        throw UsageError(t.source + ": line " + std::to_string(t.line_of(k)) + ", column " + names[i] +
                         " = " + fmt(x) + ": expected a value in the support of " +
                         dists[i].describe());
      }
      z(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) = dists[i].to_germ(x);
    }
  }
  return z;
}

// The tensor Gauss grid the runs sit on, with its weights; UsageError if they do not.
surrogate::QuadratureRule detect_tensor_grid(const Eigen::MatrixXd& z,
                                             const std::vector<surrogate::OrthonormalFamily>& f,
                                             const std::vector<std::string>& names,
                                             const CsvTable& table,
                                             std::vector<unsigned>& points) {
  // Germ values in a CSV carry ~1e-12 relative rounding from printing and the
  // germ map; nodes of a <= 100 point rule are >= 1e-4 apart: 1e-7 separates them.
  constexpr double kMatch = 1e-7;
  surrogate::GridMatch m = surrogate::match_tensor_gauss_grid(z, f, kMatch);
  using Problem = surrogate::GridMatch::Problem;
  const std::string at = "--method = projection: " + table.source;
  const std::string line = " line " + std::to_string(table.line_of(m.run));
  switch (m.problem) {
    case Problem::kNotANode:
      throw UsageError(at + line + ", column " + names[static_cast<std::size_t>(m.input)] +
                       ": expected the runs on a tensor Gauss grid of the inputs (this value is "
                       "not a node of the " +
                       std::to_string(m.points[static_cast<std::size_t>(m.input)]) +
                       "-point rule); use ols, lars or omp for other designs");
    case Problem::kRepeated:
      throw UsageError(at + line + ": expected each tensor-grid node once (this one is repeated)");
    case Problem::kIncomplete: {
      double total = 1.0;
      for (unsigned p : m.points) total *= p;
      throw UsageError(at + ": " + std::to_string(z.rows()) +
                       " runs: expected the full tensor Gauss grid of " +
                       std::to_string(static_cast<long long>(total)) + " nodes");
    }
    case Problem::kNone:
      break;
  }
  points = m.points;
  return std::move(m.rule);
}

nlohmann::json indices_json(const Eigen::VectorXd& v, const std::vector<std::string>& names) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size(); ++i) j[names[i]] = v[static_cast<Eigen::Index>(i)];
  return j;
}

nlohmann::json undefined_indices(const std::vector<std::string>& names) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& n : names) j[n] = nullptr;
  return j;
}

nlohmann::json fit_json(const Options& opt, const std::vector<std::string>& names,
                        const std::vector<uq::Distribution>& dists, Eigen::Index runs,
                        const std::string& method_text, double qnorm,
                        const std::vector<surrogate::OutputFit>& fits,
                        const std::vector<unsigned>& degrees) {
  nlohmann::json j{{"runs", runs},
                   {"method", method_text},
                   {"qnorm", qnorm},
                   {"inputs", nlohmann::json::object()},
                   {"outputs", nlohmann::json::object()}};
  for (std::size_t i = 0; i < names.size(); ++i) j["inputs"][names[i]] = dists[i].describe();
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const auto& e = *fits[k].expansion;
    // A constant output has no variance to share out: its indices are
    // undefined (null), as Monte Carlo reports them, not 0.
    const bool varies = has_variance(e.variance(), e.mean());
    const nlohmann::json undefined = undefined_indices(names);
    j["outputs"][opt.outputs[k]] = {
        {"mean", e.mean()},
        {"variance", e.variance()},
        {"sobol_first", varies ? indices_json(e.sobol_first(), names) : undefined},
        {"sobol_total", varies ? indices_json(e.sobol_total(), names) : undefined},
        {"shapley", varies ? indices_json(e.shapley(), names) : undefined},
        {"loo_error", fits[k].loo_error},
        {"empirical_error", fits[k].empirical_error},
        {"degree", degrees[k]},
        {"terms", e.basis().size()},
        {"condition", fits[k].report.condition},
        {"solver", surrogate::to_string(fits[k].report.backend)}};
  }
  if (!opt.save.empty()) j["saved"] = opt.save;
  return j;
}

// The --input NAME=SPEC laws and the --output columns, each named once and
// no column both.
void parse_columns(const Options& opt, std::vector<std::string>& names,
                   std::vector<uq::Distribution>& dists) {
  for (const auto& spec : opt.inputs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--input = " + spec + ": expected NAME=SPEC, e.g. x1=uniform:0:1");
    }
    const std::string name = spec.substr(0, eq);
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      throw UsageError("--input = " + spec + ": input '" + name +
                       "' given twice: expected each input once");
    }
    names.push_back(name);
    dists.push_back(parse_distribution("--input " + names.back(), spec.substr(eq + 1)));
  }
  for (std::size_t j = 0; j < opt.outputs.size(); ++j) {
    const std::string& o = opt.outputs[j];
    if (std::find(opt.outputs.begin(), opt.outputs.begin() + static_cast<long>(j), o) !=
        opt.outputs.begin() + static_cast<long>(j)) {
      throw UsageError("--output = " + o + ": given twice: expected each output once");
    }
    if (std::find(names.begin(), names.end(), o) != names.end()) {
      throw UsageError("--output = " + o + ": is also an --input: expected an output column");
    }
  }
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--data", opt->data, "CSV of runs: a header row, one run per line")->required();
  sub.add_option("--input", opt->inputs,
                 "Input column and its law, NAME=SPEC (uniform:LO:HI, normal:MU:SIGMA, "
                 "beta:A:B:LO:HI, lognormal:MU:SIGMA, truncnormal:MU:SIGMA:LO:HI, "
                 "gamma:SHAPE:SCALE); repeat per input")
      ->required();
  sub.add_option("--output", opt->outputs, "Output column to fit; repeat per output")->required();
  sub.add_option("--method", opt->method,
                 "projection (runs on a tensor Gauss grid) | ols | lars | omp (default lars)");
  sub.add_option("--degree", opt->degree,
                 "Total degree P (default: adaptive 1..10 by corrected LOO for ols/lars/omp; "
                 "nodes - 1 for projection)");
  sub.add_option("--qnorm", opt->qnorm, "Hyperbolic truncation q in (0, 1] (default 1)");
  sub.add_option("--solver", opt->solver, "Least-squares QR: auto | householder | colpiv | spqr");
  sub.add_option("--save", opt->save, "Write the fitted expansions to this model file (JSON)");

  return [opt](const Context& ctx) {
    if (!opt->save.empty()) {
      check_output_file("--save", opt->save, {{"--config", ctx.config_path}, {"--data", opt->data}});
    }
    const auto& cfg = ctx.config.get<PceConfig>();
    std::vector<std::string> names;
    std::vector<uq::Distribution> dists;
    parse_columns(*opt, names, dists);
    const std::string method_text = opt->method.value_or(cfg.method.empty() ? "lars" : cfg.method);
    surrogate::FitMethod method;
    try {
      method = surrogate::fit_method_from_string(method_text);
    } catch (const std::invalid_argument&) {
      throw UsageError("--method = " + method_text + ": expected projection, ols, lars or omp");
    }
    const double qnorm = opt->qnorm.value_or(cfg.qnorm);
    if (!(qnorm > 0.0 && qnorm <= 1.0)) {
      throw UsageError("--qnorm = " + fmt(qnorm) + ": expected 0 < q <= 1");
    }
    const long degree = opt->degree.value_or(cfg.degree);
    if (opt->degree && (degree < 0 || degree > 60)) {
      throw UsageError("--degree = " + std::to_string(degree) + ": expected 0 .. 60");
    }
    surrogate::FitOptions fo;
    fo.method = method;
    const std::string solver = opt->solver.value_or(cfg.solver);
    fo.least_squares.backend = parse_solver(solver);

    const CsvTable table = read_csv("--data", opt->data);
    const Eigen::MatrixXd z = to_germ(table, names, dists);
    Eigen::MatrixXd y(z.rows(), static_cast<Eigen::Index>(opt->outputs.size()));
    for (std::size_t j = 0; j < opt->outputs.size(); ++j) {
      const std::size_t c = table.column(opt->outputs[j]);
      for (std::size_t k = 0; k < table.rows.size(); ++k) {
        y(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = table.rows[k][c];
      }
    }
    std::vector<surrogate::OrthonormalFamily> families;
    for (const auto& dist : dists)
      families.push_back(surrogate::OrthonormalFamily::from_germ(dist.germ()));

    std::vector<surrogate::OutputFit> fits;
    std::vector<unsigned> degrees(opt->outputs.size());
    if (method == surrogate::FitMethod::kProjection) {
      std::vector<unsigned> points;
      auto rule = detect_tensor_grid(z, families, names, table, points);
      const unsigned pmax = *std::min_element(points.begin(), points.end()) - 1;
      const unsigned p = degree >= 0 ? static_cast<unsigned>(degree) : pmax;
      if (p > pmax) {
        throw UsageError("--degree = " + std::to_string(p) +
                         ": expected <= " + std::to_string(pmax) +
                         " (nodes - 1: higher products are not integrated exactly by the grid)");
      }
      surrogate::FitRequest request{&rule, static_cast<int>(p), qnorm, fo};
      auto m = surrogate::fit_outputs(families, z, y, request);
      fits = std::move(m.outputs);
      degrees = std::move(m.degree);
    } else {
      auto m =
          surrogate::fit_outputs(families, z, y, {nullptr, static_cast<int>(degree), qnorm, fo});
      fits = std::move(m.outputs);
      degrees = std::move(m.degree);
    }
    for (std::size_t j = 0; j < fits.size(); ++j) {
      if (!fits[j].ok()) {
        throw ComputationError("output " + opt->outputs[j] + ": " + fits[j].report.message);
      }
    }

    if (!opt->save.empty()) {
      SavedModel m{names, dists, {}};
      for (std::size_t j = 0; j < fits.size(); ++j) {
        m.outputs.push_back(
            {opt->outputs[j], method_text, degrees[j], fits[j].loo_error, *fits[j].expansion});
      }
      write_file_atomic(opt->save, model_to_json(m).dump(2) + "\n");
    }

    if (ctx.json) {
      ctx.out << fit_json(*opt, names, dists, z.rows(), method_text, qnorm, fits, degrees).dump(2)
              << "\n";
      return kExitSuccess;
    }
    auto& o = ctx.out;
    o << "PCE fit: " << z.rows() << " runs, method " << method_text << ", q = " << qnorm << "\n";
    for (std::size_t i = 0; i < names.size(); ++i) {
      o << "  input " << names[i] << " ~ " << dists[i].describe() << " (" << families[i].describe()
        << ")\n";
    }
    for (std::size_t k = 0; k < fits.size(); ++k) {
      const auto& e = *fits[k].expansion;
      o << "\n"
        << opt->outputs[k] << ": degree " << degrees[k] << ", " << e.basis().size()
        << " terms, LOO error " << std::setprecision(3) << fits[k].loo_error << "\n"
        << std::setprecision(6) << "  mean " << e.mean() << ", variance " << e.variance()
        << ", std " << std::sqrt(e.variance()) << "\n"
        << "  " << std::left << std::setw(16) << "input" << std::right << std::setw(12)
        << "sobol_first" << std::setw(12) << "sobol_total" << std::setw(12) << "shapley"
        << "\n";
      // Else the indices are undefined: printed "nan".
      const bool varies = has_variance(e.variance(), e.mean());
      constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();
      for (std::size_t i = 0; i < names.size(); ++i) {
        o << "  " << std::left << std::setw(16) << names[i] << std::right << std::fixed
          << std::setprecision(4) << std::setw(12) << (varies ? e.sobol_first(i) : kUndefined)
          << std::setw(12) << (varies ? e.sobol_total(i) : kUndefined) << std::setw(12)
          << (varies ? e.shapley(i) : kUndefined) << "\n";
        o.unsetf(std::ios::fixed);
      }
    }
    if (!opt->save.empty()) o << "\nsaved " << opt->save << "\n";
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{
    {"fit", "Fit a polynomial chaos expansion to a CSV of runs (moments, Sobol, Shapley)",
     "Examples:\n"
     "  gsashape fit --data runs.csv --input m=uniform:0.2:1 --input L=uniform:0.2:1.8 \\\n"
     "      --output R --method lars --json\n"
     "  gsashape fit --data grid.csv --input x=normal:0:1 --output y --method projection "
     "--save model.json\n"
     "Projection needs the runs on the full tensor Gauss grid of the inputs' germs (as\n"
     "`gsashape pce --nodes N` flies); ols, lars and omp accept any design.\n",
     60, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_fit
