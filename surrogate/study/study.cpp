#include "surrogate/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <utility>

#include "surrogate/chaos.hpp"
#include "surrogate/combination.hpp"
#include "surrogate/index_set.hpp"
#include "surrogate/quadrature.hpp"
#include "uq/format.hpp"

namespace gsashape::study {
namespace {

using surrogate::ChaosExpansion;
using surrogate::MultiIndexSet;
using surrogate::PolynomialBasis;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

StatisticsRecord record_of(const surrogate::SensitivitySummary& s) {
  StatisticsRecord r;
  r.mean = s.mean;
  r.std = std::sqrt(std::max(0.0, s.variance));
  r.sobol_first = to_vector(s.first);
  r.sobol_total = to_vector(s.total);
  r.shapley = to_vector(s.shapley);
  return r;
}

StatisticsRecord record_of(const ChaosExpansion& e) {
  StatisticsRecord r;
  r.mean = e.mean();
  r.std = std::sqrt(e.variance());
  r.sobol_first = to_vector(e.sobol_first());
  r.sobol_total = to_vector(e.sobol_total());
  r.shapley = to_vector(e.shapley());
  return r;
}

StatisticsRecord record_of(const uq::OutputSensitivity& s) {
  StatisticsRecord r;
  r.mean = s.moments.mean;
  r.std = s.moments.std;
  r.mean_ci = s.moments.mean_ci;
  r.std_ci = s.moments.std_ci;
  auto take = [](const std::vector<uq::IndexEstimate>& from, std::vector<double>& value,
                 std::vector<uq::Interval>& ci) {
    for (const auto& e : from) {
      value.push_back(e.value);
      ci.push_back(e.ci);
    }
  };
  take(s.first, r.sobol_first, r.sobol_first_ci);
  take(s.total, r.sobol_total, r.sobol_total_ci);
  take(s.shapley, r.shapley, r.shapley_ci);
  return r;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return kNaN;
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

struct Errors {
  double mean = 0, std = 0, first = 0, total = 0, shapley = 0;
};
Errors errors_of(const StatisticsRecord& e, const StatisticsRecord& ref) {
  return {std::abs(e.mean - ref.mean) / std::abs(ref.mean), std::abs(e.std - ref.std) / ref.std,
          max_abs_diff(e.sobol_first, ref.sobol_first), max_abs_diff(e.sobol_total, ref.sobol_total),
          max_abs_diff(e.shapley, ref.shapley)};
}

// Root mean square of the replications' errors into the row.
void set_errors(ErrorRow& row, const std::vector<Errors>& reps) {
  auto rms = [&](double Errors::*field) {
    double s = 0.0;
    for (const auto& e : reps) s += (e.*field) * (e.*field);
    return std::sqrt(s / static_cast<double>(reps.size()));
  };
  row.replications = static_cast<unsigned>(reps.size());
  row.mean_error = rms(&Errors::mean);
  row.std_error = rms(&Errors::std);
  row.first_error = rms(&Errors::first);
  row.total_error = rms(&Errors::total);
  row.shapley_error = rms(&Errors::shapley);
}

void set_shapley_checks(ErrorRow& row) {
  const auto& sh = row.estimate.shapley;
  row.shapley_min = sh.empty() ? kNaN : *std::min_element(sh.begin(), sh.end());
  row.shapley_sum = 0.0;
  for (double s : sh) row.shapley_sum += s;
}

// Runs the model on physical points; failures become a message.
class Runner {
 public:
  Runner(const uq::Model& model, const StudyOptions& options) : model_(model), options_(options) {}

  std::optional<Eigen::MatrixXd> run(const std::string& stage, const Eigen::MatrixXd& physical,
                                     std::string* message) {
    uq::BatchOptions b = options_.batch;
    if (options_.progress) {
      const auto& cb = options_.progress;
      b.progress = [&cb, &stage](std::size_t done, std::size_t total) { cb(stage, done, total); };
    } else {
      b.progress = nullptr;
    }
    const uq::BatchResult r = uq::evaluate_batch(model_, physical, b);
    runs += static_cast<std::size_t>(physical.rows());
    evaluated += r.evaluated;
    cached += r.cached;
    failed += r.failures.size();
    if (!r.ok()) {
      *message = stage + ": " + std::to_string(r.failures.size()) + " of " +
                 std::to_string(physical.rows()) + " runs failed (first: run " +
                 std::to_string(r.failures.front().index) + ": " + r.failures.front().message + ")";
      return std::nullopt;
    }
    return r.outputs;
  }
  std::size_t runs = 0, evaluated = 0, cached = 0, failed = 0;

 private:
  const uq::Model& model_;
  const StudyOptions& options_;
};

void check_uniform(const uq::JointDistribution& inputs, const std::string& why) {
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    if (inputs.marginal(i).kind() != uq::Distribution::Kind::kUniform) {
      throw std::invalid_argument("inputs " + inputs.names()[i] + " = " +
                                  inputs.marginal(i).describe() + ": expected a uniform input (" +
                                  why + ")");
    }
  }
}

// Germ edges of one input: its breaks mapped to the germ, each sub-interval cut
// into `panels` equal panels.
std::vector<double> panel_edges(const uq::Distribution& d, const std::vector<double>& breaks,
                                std::size_t panels) {
  std::vector<double> cuts{-1.0};
  for (double b : breaks) cuts.push_back(d.to_germ(b));
  cuts.push_back(1.0);
  std::vector<double> e{-1.0};
  for (std::size_t s = 0; s + 1 < cuts.size(); ++s) {
    for (std::size_t p = 1; p <= panels; ++p) {
      e.push_back(p == panels ? cuts[s + 1]
                              : cuts[s] + (cuts[s + 1] - cuts[s]) * static_cast<double>(p) /
                                              static_cast<double>(panels));
    }
  }
  return e;
}

}  // namespace

ReferenceKind parse_reference_kind(const std::string& text) {
  if (text == "quadrature") return ReferenceKind::kQuadrature;
  if (text == "mc") return ReferenceKind::kMonteCarlo;
  throw std::invalid_argument("reference = \"" + text + "\": expected quadrature or mc");
}

std::string to_string(ReferenceKind kind) {
  return kind == ReferenceKind::kQuadrature ? "quadrature" : "mc";
}

void ReferenceOptions::validate(std::size_t dimension) const {
  if (!breaks.empty() && breaks.size() != dimension) {
    throw std::invalid_argument("reference.breaks = [" + std::to_string(breaks.size()) +
                                " lists]: expected one per input (" + std::to_string(dimension) +
                                ") or none");
  }
  if (points_per_panel == 0) {
    throw std::invalid_argument("reference.points_per_panel = 0: expected at least 1");
  }
  if (min_level > max_level || max_level > 12) {
    throw std::invalid_argument("reference.max_level = " + std::to_string(max_level) +
                                ": expected min_level (" + std::to_string(min_level) +
                                ") <= max_level <= 12");
  }
  if (!(tolerance > 0.0)) {
    throw std::invalid_argument("reference.tolerance = " + std::to_string(tolerance) +
                                ": expected a relative tolerance > 0");
  }
  const std::size_t blocks = std::size_t{1} << dimension;
  if (kind == ReferenceKind::kMonteCarlo && mc_runs < 2 * blocks) {
    throw std::invalid_argument("reference.mc_runs = " + std::to_string(mc_runs) +
                                ": expected at least " + std::to_string(2 * blocks));
  }
}

void StudyOptions::validate(std::size_t dimension) const {
  reference.validate(dimension);
  batch.validate();
  for (unsigned n : tensor_points) {
    if (n < 1 || n > 64) {
      throw std::invalid_argument("tensor_points = " + std::to_string(n) + ": expected 1 .. 64");
    }
  }
  if (smolyak_max_level > 8) {
    throw std::invalid_argument("smolyak_max_level = " + std::to_string(smolyak_max_level) +
                                ": expected 0 .. 8");
  }
  for (std::size_t n : design_sizes) {
    if (n < 4) {
      throw std::invalid_argument("design_sizes = " + std::to_string(n) + ": expected >= 4");
    }
  }
  if (max_degree < 1) throw std::invalid_argument("max_degree = 0: expected >= 1");
  if (replications < 1) throw std::invalid_argument("replications = 0: expected >= 1");
  for (std::size_t b : adaptive_budgets) {
    if (b == 0) throw std::invalid_argument("adaptive_budgets = 0: expected >= 1 flight");
  }
  if (!split_at.empty()) {
    if (split_input >= dimension) {
      throw std::invalid_argument("split_input = " + std::to_string(split_input) + ": expected < " +
                                  std::to_string(dimension));
    }
    for (unsigned n : element_points) {
      if (n < 1 || n > 64) {
        throw std::invalid_argument("element_points = " + std::to_string(n) + ": expected 1 .. 64");
      }
    }
  }
}

void StudyOptions::validate(const uq::JointDistribution& inputs) const {
  const std::size_t d = inputs.dimension();
  validate(d);
  auto check_breaks = [&](const std::string& field, std::size_t input,
                          const std::vector<double>& at) {
    const double lo = inputs.marginal(input).lower(), hi = inputs.marginal(input).upper();
    for (std::size_t k = 0; k < at.size(); ++k) {
      if (!(at[k] > lo && at[k] < hi)) {
        throw std::invalid_argument(field + " = " + uq::format_number(at[k]) + ": expected a break of " +
                                    inputs.names()[input] + " inside (" + uq::format_number(lo) + ", " +
                                    uq::format_number(hi) + ")");
      }
      if (k > 0 && !(at[k] > at[k - 1])) {
        throw std::invalid_argument(field + " = " + uq::format_number(at[k]) +
                                    ": expected increasing breaks");
      }
    }
  };
  if (!split_at.empty()) check_breaks("split_at", split_input, split_at);
  for (std::size_t i = 0; i < reference.breaks.size(); ++i) {
    check_breaks("reference.breaks", i, reference.breaks[i]);
  }
  if (reference.kind == ReferenceKind::kQuadrature && reference.max_runs > 0) {
    // The first level must fit under the cap, or there is no reference at all.
    double nodes = 1.0;
    for (std::size_t i = 0; i < d; ++i) {
      const std::size_t pieces = reference.breaks.empty() ? 1 : reference.breaks[i].size() + 1;
      nodes *= static_cast<double>(reference.points_per_panel) *
               static_cast<double>(pieces << reference.min_level);
    }
    if (nodes > static_cast<double>(reference.max_runs)) {
      throw std::invalid_argument("reference.max_runs = " + std::to_string(reference.max_runs) +
                                  ": expected at least " + uq::format_number(nodes) +
                                  " flights, the quadrature reference's first level");
    }
  }
}

void TargetOptions::validate() const {
  if (max_runs == 0) throw std::invalid_argument("max_runs = 0: expected at least 1 run");
  const std::pair<const char*, double> tolerances[] = {{"mean_tolerance", mean_tolerance},
                                                       {"std_tolerance", std_tolerance},
                                                       {"shapley_tolerance", shapley_tolerance}};
  for (const auto& [name, value] : tolerances) {
    if (!(value > 0.0)) {
      throw std::invalid_argument(std::string(name) + " = " + uq::format_number(value) +
                                  ": expected a tolerance > 0");
    }
  }
}

Reference compute_reference(const uq::Model& model, const uq::JointDistribution& inputs,
                            const StudyOptions& options) {
  const std::size_t d = inputs.dimension();
  options.validate(inputs);
  const ReferenceOptions& ro = options.reference;
  Runner runner(model, options);
  Reference ref;
  ref.kind = ro.kind;

  if (ro.kind == ReferenceKind::kMonteCarlo) {
    uq::SensitivityOptions so;
    so.samples = ro.mc_runs / (std::size_t{1} << d);
    so.seed = ro.mc_seed;
    so.shapley = true;
    const Eigen::MatrixXd x = uq::pick_freeze_inputs(inputs, so);
    auto y = runner.run("reference mc", x, &ref.message);
    ref.runs = ref.total_runs = static_cast<std::size_t>(x.rows());
    if (!y) return ref;
    const uq::SensitivityResult s = uq::sensitivity_from_outputs(*y, d, so);
    if (s.outputs.empty()) {
      ref.message = "reference mc: too few complete rows";
      return ref;
    }
    for (const auto& o : s.outputs) ref.outputs.push_back(record_of(o));
    // Held-out points: the independent rows of A and B.
    const auto rows = static_cast<Eigen::Index>(2 * so.samples);
    ref.germ_points = inputs.to_germ_rows(x.topRows(rows));
    ref.weights = Eigen::VectorXd::Constant(rows, 1.0 / static_cast<double>(rows));
    ref.values = y->topRows(rows);
    ref.converged = true;
    return ref;
  }

  check_uniform(inputs, "the quadrature reference uses Gauss-Legendre panels");
  std::vector<std::vector<double>> previous_closed;
  for (unsigned level = ro.min_level; level <= ro.max_level; ++level) {
    std::vector<surrogate::Rule1D> axes;
    for (std::size_t i = 0; i < d; ++i) {
      const std::vector<double> none;
      axes.push_back(surrogate::composite_gauss_legendre(
          panel_edges(inputs.marginal(i), ro.breaks.empty() ? none : ro.breaks[i],
                      std::size_t{1} << level),
          ro.points_per_panel));
    }
    std::size_t nodes = 1;
    for (const auto& a : axes) nodes *= static_cast<std::size_t>(a.nodes.size());
    // The first level fits (validate()); a later one over the cap ends the
    // refinement, and the last level stands, not converged.
    if (ro.max_runs > 0 && nodes > ro.max_runs) break;
    const surrogate::TensorRule rule(std::move(axes));
    const Eigen::MatrixXd germ = rule.nodes();
    auto y = runner.run("reference level " + std::to_string(level), inputs.from_germ_rows(germ),
                        &ref.message);
    ref.total_runs += rule.size();
    if (!y) return ref;
    ReferenceLevel lv;
    lv.level = level;
    lv.runs = rule.size();
    std::vector<std::vector<double>> closed;
    double change = 0.0;
    for (Eigen::Index j = 0; j < y->cols(); ++j) {
      closed.push_back(rule.closed_variances(y->col(j)));
      const auto s = surrogate::sensitivity_from_closed_variances(rule.weights().dot(y->col(j)),
                                                                  closed.back());
      lv.outputs.push_back(record_of(s));
      if (!ref.history.empty()) {
        const auto& p = ref.history.back().outputs[static_cast<std::size_t>(j)];
        const auto& c = lv.outputs.back();
        change = std::max(change, std::abs(c.mean - p.mean) / std::abs(c.mean));
        change = std::max(change, std::abs(c.std - p.std) / c.std);
        const double v = closed.back().back();
        for (std::size_t u = 1; u < closed.back().size(); ++u) {
          change = std::max(
              change,
              std::abs(closed.back()[u] - previous_closed[static_cast<std::size_t>(j)][u]) / v);
        }
      }
    }
    lv.change = ref.history.empty() ? kNaN : change;
    ref.history.push_back(lv);
    previous_closed = std::move(closed);
    ref.outputs = lv.outputs;
    ref.runs = lv.runs;
    ref.level = level;
    ref.change = lv.change;
    ref.germ_points = germ;
    ref.weights = rule.weights();
    ref.values = std::move(*y);
    if (!std::isnan(lv.change) && lv.change <= ro.tolerance) {
      ref.converged = true;
      break;
    }
  }
  return ref;
}

// One study: the reference, the runner and the rows so far; one method per
// estimator family, each adding its rows.
class StudyRun {
 public:
  StudyRun(const uq::Model& model, const uq::JointDistribution& inputs,
           const StudyOptions& options, const Reference& reference)
      : inputs(inputs),
        options(options),
        reference(reference),
        runner(model, options),
        families(surrogate::families_of(inputs)),
        d(inputs.dimension()),
        m(reference.outputs.size()),
        w(reference.weights) {}

  const uq::JointDistribution& inputs;
  const StudyOptions& options;
  const Reference& reference;
  Runner runner;
  const std::vector<surrogate::OrthonormalFamily> families;
  const std::size_t d, m;
  const Eigen::VectorXd& w;
  StudyResult result;

  double true_error(const Eigen::VectorXd& predicted, std::size_t j) const {
    const Eigen::VectorXd r = reference.values.col(static_cast<Eigen::Index>(j)) - predicted;
    const double s = reference.outputs[j].std;
    return w.dot(r.cwiseAbs2()) / (s * s);
  }

  void failed_rows(const std::string& method, const std::string& design, std::size_t runs,
                   const std::string& message) {
    for (std::size_t j = 0; j < m; ++j) {
      ErrorRow row;
      row.method = method;
      row.design = design;
      row.runs = runs;
      row.output = j;
      row.mean_error = row.std_error = row.first_error = row.total_error = row.shapley_error = kNaN;
      row.message = message;
      result.rows.push_back(row);
    }
  }

  ErrorRow expansion_row(const std::string& method, const std::string& design, std::size_t runs,
                         std::size_t j, const ChaosExpansion& e) const {
    ErrorRow row;
    row.method = method;
    row.design = design;
    row.runs = runs;
    row.output = j;
    row.estimate = record_of(e);
    set_errors(row, {errors_of(row.estimate, reference.outputs[j])});
    set_shapley_checks(row);
    row.true_error = true_error(e.evaluate_rows(reference.germ_points), j);
    row.degree = e.basis().indices().total_degree();
    row.terms = e.basis().size();
    return row;
  }

  void tensor() {
    // Tensor Gauss grids, projection with total degree n - 1.
    for (unsigned n : options.tensor_points) {
      const auto rule = surrogate::tensor_gauss_grid(families, std::vector<unsigned>(d, n));
      const std::size_t runs = static_cast<std::size_t>(rule.nodes.rows());
      std::string msg;
      auto y = runner.run("tensor " + std::to_string(n), inputs.from_germ_rows(rule.nodes), &msg);
      if (!y) {
        failed_rows("tensor", "gauss", runs, msg);
        continue;
      }
      const surrogate::Fitter fitter(PolynomialBasis(families, MultiIndexSet::total_degree(d, n - 1)),
                                     rule);
      const auto fits = fitter.fit(*y);
      for (std::size_t j = 0; j < m; ++j) {
        if (!fits[j].ok()) {
          failed_rows("tensor", "gauss", runs, "projection refused");
          break;
        }
        ErrorRow row = expansion_row("tensor", "gauss", runs, j, *fits[j].expansion);
        row.loo_error = fits[j].loo_error;
        result.rows.push_back(row);
      }
    }
  }

  void smolyak() {
    // Smolyak sparse interpolation by the combination technique.
    const auto sparse_rule = surrogate::CombinationInterpolator::default_rule(families);
    const std::string sparse_name = sparse_rule == surrogate::SparseRule::kClenshawCurtis ? "cc" : "gauss";
    for (unsigned level = 1; level <= options.smolyak_max_level; ++level) {
      const surrogate::CombinationInterpolator interpolator(families, level, sparse_rule);
      const std::size_t runs = static_cast<std::size_t>(interpolator.nodes().rows());
      std::string msg;
      auto y = runner.run("smolyak " + std::to_string(level),
                          inputs.from_germ_rows(interpolator.nodes()), &msg);
      if (!y) {
        failed_rows("smolyak", sparse_name, runs, msg);
        continue;
      }
      for (std::size_t j = 0; j < m; ++j) {
        const ChaosExpansion e = interpolator.expansion(y->col(static_cast<Eigen::Index>(j)));
        result.rows.push_back(expansion_row("smolyak", sparse_name, runs, j, e));
      }
    }
  }

  void regression() {
    // Regression PCE on random designs, with repetitions.
    for (uq::DesignKind kind : options.designs) {
      for (std::size_t n : options.design_sizes) {
        std::vector<std::vector<Errors>> errs(options.regressions.size() * m);
        std::vector<ErrorRow> first(options.regressions.size() * m);
        std::vector<std::string> msgs(options.regressions.size());
        for (unsigned rep = 0; rep < options.replications; ++rep) {
          const Eigen::MatrixXd x =
              inputs.from_unit_design(uq::make_design(kind, n, d, options.seed + rep));
          std::string msg;
          auto y = runner.run(uq::to_string(kind) + " " + std::to_string(n), x, &msg);
          if (!y) {
            for (auto& s : msgs) s = msg;
            break;
          }
          const Eigen::MatrixXd z = inputs.to_germ_rows(x);
          for (std::size_t k = 0; k < options.regressions.size(); ++k) {
            if (!msgs[k].empty()) continue;
            surrogate::AdaptiveOptions ao;
            ao.fit.method = options.regressions[k];
            ao.min_degree = 1;
            ao.max_degree = options.max_degree;
            surrogate::AdaptiveFit fit;
            try {
              fit = surrogate::fit_adaptive(families, z, *y, ao);
            } catch (const std::invalid_argument& e) {
              msgs[k] = e.what();
              continue;
            }
            for (std::size_t j = 0; j < m; ++j) {
              const auto& ex = *fit.outputs[j].expansion;
              const StatisticsRecord s = record_of(ex);
              errs[k * m + j].push_back(errors_of(s, reference.outputs[j]));
              if (rep == 0) {
                ErrorRow row = expansion_row(surrogate::to_string(options.regressions[k]),
                                             uq::to_string(kind), n, j, ex);
                row.loo_error = fit.outputs[j].loo_error;
                first[k * m + j] = row;
              }
            }
          }
        }
        for (std::size_t k = 0; k < options.regressions.size(); ++k) {
          const std::string method = surrogate::to_string(options.regressions[k]);
          if (!msgs[k].empty()) {
            failed_rows(method, uq::to_string(kind), n, msgs[k]);
            continue;
          }
          for (std::size_t j = 0; j < m; ++j) {
            ErrorRow row = first[k * m + j];
            set_errors(row, errs[k * m + j]);
            result.rows.push_back(row);
          }
        }
      }
    }
  }

  void monte_carlo() {
    // Pick-freeze Monte Carlo at the same run counts.
    if (options.monte_carlo) {
      const std::size_t blocks = std::size_t{1} << d;
      for (std::size_t n : options.design_sizes) {
        const std::size_t base = n / blocks;
        if (base < 2) continue;
        const std::size_t runs = uq::model_runs(base, d, true);
        std::vector<std::vector<Errors>> errs(m);
        std::vector<ErrorRow> first(m);
        std::string msg;
        for (unsigned rep = 0; rep < options.replications && msg.empty(); ++rep) {
          uq::SensitivityOptions so;
          so.samples = base;
          so.seed = options.seed + rep;
          so.shapley = true;
          const Eigen::MatrixXd x = uq::pick_freeze_inputs(inputs, so);
          auto y = runner.run("mc " + std::to_string(runs), x, &msg);
          if (!y) break;
          const auto s = uq::sensitivity_from_outputs(*y, d, so);
          if (s.outputs.empty()) {
            msg = "mc: too few complete rows";
            break;
          }
          for (std::size_t j = 0; j < m; ++j) {
            const StatisticsRecord r = record_of(s.outputs[j]);
            errs[j].push_back(errors_of(r, reference.outputs[j]));
            if (rep == 0) {
              first[j].method = "mc";
              first[j].design = "mc";
              first[j].runs = runs;
              first[j].output = j;
              first[j].estimate = r;
              set_shapley_checks(first[j]);
            }
          }
        }
        if (!msg.empty()) {
          failed_rows("mc", "mc", runs, msg);
          continue;
        }
        for (std::size_t j = 0; j < m; ++j) {
          set_errors(first[j], errs[j]);
          result.rows.push_back(first[j]);
        }
      }
    }
  }

  void multi_element() {
    // Multi-element projection, the remedy for the kinks.
    if (!options.split_at.empty()) {
      const std::size_t s = options.split_input;
      if (inputs.marginal(s).kind() != uq::Distribution::Kind::kUniform) {
        throw std::invalid_argument("split_input = " + std::to_string(s) +
                                    ": expected a uniform input, got " +
                                    inputs.marginal(s).describe());
      }
      std::vector<double> edges{-1.0};
      for (double b : options.split_at) edges.push_back(inputs.marginal(s).to_germ(b));
      edges.push_back(1.0);
      const std::string design = "gauss:" + std::to_string(edges.size() - 1);
      for (unsigned n : options.element_points) {
        const surrogate::MultiElementProjection proj(families, s, edges, std::vector<unsigned>(d, n));
        const std::size_t runs = static_cast<std::size_t>(proj.nodes().rows());
        std::string msg;
        auto y =
            runner.run("multi-element " + std::to_string(n), inputs.from_germ_rows(proj.nodes()), &msg);
        if (!y) {
          failed_rows("multi_element", design, runs, msg);
          continue;
        }
        for (std::size_t j = 0; j < m; ++j) {
          const auto fit = proj.fit(y->col(static_cast<Eigen::Index>(j)));
          ErrorRow row;
          row.method = "multi_element";
          row.design = design;
          row.runs = runs;
          row.output = j;
          row.estimate = record_of(fit.expansion.sensitivity());
          set_errors(row, {errors_of(row.estimate, reference.outputs[j])});
          set_shapley_checks(row);
          row.loo_error = fit.loo_error;
          row.true_error = true_error(fit.expansion.evaluate_rows(reference.germ_points), j);
          row.degree = n - 1;
          for (const auto& e : fit.expansion.elements()) row.terms += e.basis().size();
          result.rows.push_back(row);
        }
      }
    }
  }

  void adaptive() {
    // Adaptive multi-element PCE: the split found, not placed.
    for (std::size_t budget : options.adaptive_budgets) {
      surrogate::AdaptiveMultiElementOptions ao = options.adaptive;
      ao.max_flights = budget;
      const std::string stage = "adaptive multi-element " + std::to_string(budget);
      std::string msg;
      const auto germ_model = [&](const Eigen::MatrixXd& germ) -> Eigen::MatrixXd {
        auto y = runner.run(stage, inputs.from_germ_rows(germ), &msg);
        if (!y) throw std::runtime_error(msg);
        return *y;
      };
      surrogate::AdaptiveMultiElementResult a;
      try {
        a = surrogate::adapt_multi_element(families, germ_model, ao);
      } catch (const std::invalid_argument& e) {
        // A budget below the first element's nodes: a row that says so.
        failed_rows("adaptive_multi_element", "adaptive", budget, e.what());
        continue;
      }
      if (!a.ok()) {
        failed_rows("adaptive_multi_element", "adaptive", budget, msg.empty() ? a.message : msg);
        continue;
      }
      for (std::size_t j = 0; j < m; ++j) {
        const auto& expansion = a.fit.expansions[j];
        ErrorRow row;
        row.method = "adaptive_multi_element";
        row.design = "adaptive";
        row.runs = a.flights;
        row.output = j;
        row.estimate = record_of(a.fit.outputs[j].statistics);
        set_errors(row, {errors_of(row.estimate, reference.outputs[j])});
        set_shapley_checks(row);
        // The adaptation's own error estimate (relative MSE), in the LOO column.
        row.loo_error = a.fit.outputs[j].error_estimate;
        row.true_error = true_error(expansion.evaluate_rows(reference.germ_points), j);
        row.degree = ao.degree;
        for (const auto& e : expansion.elements()) row.terms += e.basis().size();
        result.rows.push_back(row);
      }
    }
  }
};

StudyResult run_study(const uq::Model& model, const uq::JointDistribution& inputs,
                      const StudyOptions& options, Reference reference) {
  options.validate(inputs);
  if (!reference.ok()) {
    throw std::invalid_argument("reference: expected a usable reference (" + reference.message +
                                ")");
  }
  StudyRun run(model, inputs, options, reference);
  run.tensor();
  run.smolyak();
  run.regression();
  run.monte_carlo();
  run.multi_element();
  run.adaptive();
  StudyResult result = std::move(run.result);
  result.reference = std::move(reference);
  result.runs = run.runner.runs;
  result.evaluated = run.runner.evaluated;
  result.cached = run.runner.cached;
  result.failed = run.runner.failed;
  return result;
}

std::vector<TargetCheck> check_target(const std::vector<ErrorRow>& rows, std::size_t outputs,
                                      const TargetOptions& options) {
  options.validate();
  std::vector<std::pair<std::string, std::string>> groups;
  for (const auto& r : rows) {
    const auto g = std::make_pair(r.method, r.design);
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  std::vector<TargetCheck> checks;
  for (const auto& [method, design] : groups) {
    // The largest run count <= max_runs at which every output has a usable row.
    std::map<std::size_t, std::vector<const ErrorRow*>> by_runs;
    for (const auto& r : rows) {
      if (r.method == method && r.design == design && r.runs <= options.max_runs &&
          r.message.empty()) {
        by_runs[r.runs].push_back(&r);
      }
    }
    TargetCheck c;
    c.method = method;
    c.design = design;
    for (auto it = by_runs.rbegin(); it != by_runs.rend(); ++it) {
      if (it->second.size() != outputs) continue;
      c.runs = it->first;
      c.shapley_min = std::numeric_limits<double>::infinity();
      for (const ErrorRow* r : it->second) {
        c.mean_error = std::max(c.mean_error, r->mean_error);
        c.std_error = std::max(c.std_error, r->std_error);
        c.shapley_error = std::max(c.shapley_error, r->shapley_error);
        c.shapley_min = std::min(c.shapley_min, r->shapley_min);
        c.shapley_sum_deviation = std::max(c.shapley_sum_deviation, std::abs(r->shapley_sum - 1.0));
      }
      // Sum to one and non-negativity hold to rounding for a PCE; 1e-9 leaves room for it.
      constexpr double kByConstruction = 1e-9;
      c.met = c.mean_error <= options.mean_tolerance && c.std_error <= options.std_tolerance &&
              c.shapley_error <= options.shapley_tolerance && c.shapley_min >= -kByConstruction &&
              c.shapley_sum_deviation <= kByConstruction;
      break;
    }
    checks.push_back(c);
  }
  return checks;
}

std::vector<double> detect_jumps(const std::vector<double>& parameter,
                                 const std::vector<double>& times, double jump) {
  if (parameter.size() != times.size()) {
    throw std::invalid_argument("times = [" + std::to_string(times.size()) +
                                " values]: expected one per sweep point (" +
                                std::to_string(parameter.size()) + ")");
  }
  if (!(jump > 0.0)) {
    throw std::invalid_argument("jump = " + std::to_string(jump) + ": expected > 0");
  }
  std::vector<double> at;
  for (std::size_t k = 1; k < times.size(); ++k) {
    if (std::abs(times[k] - times[k - 1]) > jump)
      at.push_back((parameter[k] + parameter[k - 1]) / 2);
  }
  return at;
}

void SweepOptions::validate(std::size_t dimension) const {
  if (input >= dimension) {
    throw std::invalid_argument("input = " + std::to_string(input) + ": expected < " +
                                std::to_string(dimension));
  }
  if (points < 2) {
    throw std::invalid_argument("points = " + std::to_string(points) + ": expected >= 2");
  }
  if (time_columns.empty()) {
    throw std::invalid_argument("time_columns: none: expected the extremum-time columns of at "
                                "least one output");
  }
  for (const auto& cols : time_columns) {
    for (Eigen::Index c : cols) {
      if (c < 0) {
        throw std::invalid_argument("time_columns = " + std::to_string(c) + ": expected >= 0");
      }
    }
  }
  if (!(jump > 0.0)) {
    throw std::invalid_argument("jump = " + std::to_string(jump) + ": expected > 0");
  }
  batch.validate();
}

Sweep kink_sweep(const uq::Model& model, const uq::JointDistribution& inputs,
                 const SweepOptions& options) {
  const std::size_t d = inputs.dimension();
  options.validate(d);
  const auto swept = static_cast<Eigen::Index>(options.input);
  Sweep s;
  s.input = inputs.names()[options.input];
  s.index = options.input;
  s.centre.resize(static_cast<Eigen::Index>(d));
  for (std::size_t i = 0; i < d; ++i) {
    const double lo = inputs.marginal(i).lower(), hi = inputs.marginal(i).upper();
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      throw std::invalid_argument("inputs " + inputs.names()[i] + " = " +
                                  inputs.marginal(i).describe() + ": expected a bounded input");
    }
    s.centre(static_cast<Eigen::Index>(i)) = (lo + hi) / 2.0;
  }
  const double lo = inputs.marginal(options.input).lower();
  const double hi = inputs.marginal(options.input).upper();
  const unsigned n = options.points;
  Eigen::MatrixXd x = s.centre.transpose().replicate(n, 1);
  s.values.resize(n);
  for (unsigned k = 0; k < n; ++k) {
    s.values(k) = lo + (hi - lo) * k / (n - 1.0);
    x(k, swept) = s.values(k);
  }
  const auto r = uq::evaluate_batch(model, x, options.batch);
  if (!r.ok()) {
    s.message = "sweep over " + s.input + ": " + r.failures.front().message;
    return s;
  }
  s.outputs = r.outputs;
  const std::vector<double> p(s.values.data(), s.values.data() + n);
  for (const auto& cols : options.time_columns) {
    std::vector<double> k;
    for (Eigen::Index col : cols) {
      if (col >= s.outputs.cols()) {
        throw std::invalid_argument("time_columns = " + std::to_string(col) + ": expected < " +
                                    std::to_string(s.outputs.cols()) + " (the model's outputs)");
      }
      std::vector<double> t(n);
      for (unsigned i = 0; i < n; ++i) t[i] = s.outputs(i, col);
      for (double at : detect_jumps(p, t, options.jump)) k.push_back(at);
    }
    // The max and the min may jump in the same sweep interval: one kink.
    std::sort(k.begin(), k.end());
    k.erase(std::unique(k.begin(), k.end()), k.end());
    s.kinks.push_back(k);
  }
  return s;
}

}  // namespace gsashape::study
