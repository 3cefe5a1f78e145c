#include "shaping/design/optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>

#include "dynamics/format.hpp"
#include "shaping/design/flight_model.hpp"
#include "shaping/design/trust_region.hpp"

namespace gsashape::design {

using dynamics::detail::fmt;

void DesignProblem::validate() const {
  if (impulses < 2) {
    throw std::invalid_argument("impulses = " + std::to_string(impulses) + ": expected >= 2");
  }
  if (!free_duration && !(std::isfinite(duration) && duration > 0.0)) {
    throw std::invalid_argument("duration = " + fmt(duration) + ": expected a finite value > 0");
  }
  if (free_duration && !(std::isfinite(min_duration) && std::isfinite(max_duration) &&
                         min_duration >= 0.0 && max_duration > min_duration)) {
    throw std::invalid_argument("duration bounds = " + fmt(min_duration) + ":" + fmt(max_duration) +
                                ": expected 0 <= min < max, finite");
  }
  if (objective.empty()) throw std::invalid_argument("objective: expected at least one term");
  for (const auto& t : objective) {
    if (!std::isfinite(t.weight)) {
      throw std::invalid_argument("objective weight = " + fmt(t.weight) + ": expected finite");
    }
  }
  using Kind = StatisticRef::Kind;
  for (const auto& c : constraints) {
    if (!std::isfinite(c.limit)) {
      throw std::invalid_argument("constraint " + c.name + " limit = " + fmt(c.limit) +
                                  ": expected finite");
    }
    // An index lies in [0, 1] and a spread is >= 0: a limit outside would make
    // the constraint always hold or never, which is a typo, not a design.
    const Kind k = c.statistic.kind;
    if ((k == Kind::kSobolFirst || k == Kind::kSobolTotal || k == Kind::kShapley) &&
        !(c.limit > 0.0 && c.limit < 1.0)) {
      throw std::invalid_argument("constraint " + c.name + " limit = " + fmt(c.limit) +
                                  ": expected a limit in (0, 1) (an index lies in [0, 1])");
    }
    if ((k == Kind::kStd || k == Kind::kVariance) && !(c.limit > 0.0)) {
      throw std::invalid_argument("constraint " + c.name + " limit = " + fmt(c.limit) +
                                  ": expected a limit > 0 (a spread is >= 0)");
    }
  }
}

ShaperParameterization::ShaperParameterization(const DesignProblem& problem)
    : n_(problem.impulses),
      free_(problem.free_duration),
      duration_(problem.duration),
      t_min_(problem.min_duration),
      t_max_(problem.max_duration) {
  problem.validate();
}

std::size_t ShaperParameterization::size() const { return (n_ - 1) + (n_ - 2) + (free_ ? 1 : 0); }

namespace {
// Stick-breaking: k fractions in [0, 1] -> k + 1 non-negative parts summing to 1.
std::vector<double> break_stick(const double* f, std::size_t k) {
  std::vector<double> parts(k + 1);
  double rest = 1.0;
  for (std::size_t i = 0; i < k; ++i) {
    const double fi = std::clamp(f[i], 0.0, 1.0);
    parts[i] = rest * fi;
    rest -= parts[i];
  }
  parts[k] = std::max(0.0, rest);
  return parts;
}
// The inverse; a part with nothing left to break gets the neutral 0.5.
std::vector<double> unbreak_stick(const std::vector<double>& parts) {
  std::vector<double> f(parts.size() - 1);
  double rest = 1.0;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    f[i] = rest > 1e-15 ? std::clamp(parts[i] / rest, 0.0, 1.0) : 0.5;
    rest -= parts[i];
  }
  return f;
}
}  // namespace

dynamics::Shaper ShaperParameterization::to_shaper(const std::vector<double>& x) const {
  if (x.size() != size()) {
    throw std::invalid_argument("parameters: " + std::to_string(x.size()) + " values, expected " +
                                std::to_string(size()));
  }
  const double tf = free_ ? t_min_ + std::clamp(x.back(), 0.0, 1.0) * (t_max_ - t_min_) : duration_;
  std::vector<double> amplitudes = break_stick(x.data(), n_ - 1);
  const auto gaps = break_stick(x.data() + (n_ - 1), n_ - 2);
  std::vector<double> times(n_);
  times[0] = 0.0;
  // A rounded partial sum may pass t_f by an ulp: clamp, so the times stay ordered.
  for (std::size_t i = 1; i < n_; ++i) times[i] = std::min(tf, times[i - 1] + gaps[i - 1] * tf);
  times[n_ - 1] = tf;  // exact, not a rounded sum
  // Renormalise the rounding of the stick: the simplex holds to the last bit
  // the validator can see.
  double sum = 0.0;
  for (double a : amplitudes) sum += a;
  for (double& a : amplitudes) a /= sum;
  return dynamics::Shaper(std::move(times), std::move(amplitudes));
}

std::vector<double> ShaperParameterization::from_shaper(const dynamics::Shaper& shaper) const {
  if (shaper.size() > n_) {
    throw std::invalid_argument("start: " + std::to_string(shaper.size()) +
                                " impulses: expected at most impulses = " + std::to_string(n_));
  }
  std::vector<double> t = shaper.times(), a = shaper.amplitudes();
  for (double v : a) {
    if (v < 0.0) throw std::invalid_argument("start amplitude = " + fmt(v) + ": expected >= 0");
  }
  const double t0 = t.front();
  for (double& v : t) v -= t0;
  // A one-impulse start has no length to split: give it the target duration.
  double tf = free_ ? std::clamp(t.back(), t_min_, t_max_) : duration_;
  if (t.back() <= 0.0) {
    t.push_back(tf);
    a.push_back(0.0);
  }
  while (t.size() < n_) {
    std::size_t widest = 0;
    for (std::size_t i = 1; i + 1 < t.size(); ++i) {
      if (t[i + 1] - t[i] > t[widest + 1] - t[widest]) widest = i;
    }
    t.insert(t.begin() + static_cast<long>(widest) + 1, 0.5 * (t[widest] + t[widest + 1]));
    a.insert(a.begin() + static_cast<long>(widest) + 1, 0.0);
  }
  const double span = t.back();
  std::vector<double> gaps(n_ - 1);
  for (std::size_t i = 0; i + 1 < n_; ++i) gaps[i] = (t[i + 1] - t[i]) / span;
  double sum = 0.0;
  for (double v : a) sum += v;
  for (double& v : a) v /= sum;
  std::vector<double> x = unbreak_stick(a);
  const auto g = unbreak_stick(gaps);
  x.insert(x.end(), g.begin(), g.end());
  if (free_) x.push_back((std::clamp(span, t_min_, t_max_) - t_min_) / (t_max_ - t_min_));
  return x;
}

namespace {
// d parts / d fractions of break_stick at f (k fractions, k + 1 parts): rows = parts.
// part_i = f_i prod_{j<i} (1 - f_j) (i < k), part_k = prod_{j<k} (1 - f_j); a clamped
// fraction (outside [0, 1]) has derivative 0, as the map is constant there.
Eigen::MatrixXd stick_jacobian(const double* f, std::size_t k) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(k + 1),
                                            static_cast<Eigen::Index>(k));
  std::vector<double> c(k);
  for (std::size_t i = 0; i < k; ++i) c[i] = std::clamp(f[i], 0.0, 1.0);
  auto prod_except = [&](std::size_t upto, std::size_t skip) {
    double p = 1.0;
    for (std::size_t j = 0; j < upto; ++j) {
      if (j != skip) p *= 1.0 - c[j];
    }
    return p;
  };
  for (std::size_t i = 0; i <= k; ++i) {
    for (std::size_t m = 0; m < k; ++m) {
      if (f[m] < 0.0 || f[m] > 1.0) continue;
      double d = 0.0;
      if (i < k) {
        if (m < i) d = -c[i] * prod_except(i, m);
        if (m == i) d = prod_except(i, k);
      } else {
        d = -prod_except(k, m);
      }
      J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(m)) = d;
    }
  }
  return J;
}
}  // namespace

Eigen::MatrixXd ShaperParameterization::jacobian(const std::vector<double>& x) const {
  if (x.size() != size()) {
    throw std::invalid_argument("parameters: " + std::to_string(x.size()) + " values, expected " +
                                std::to_string(size()));
  }
  const auto N = static_cast<Eigen::Index>(n_);
  const double tf = free_ ? t_min_ + std::clamp(x.back(), 0.0, 1.0) * (t_max_ - t_min_) : duration_;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * N, static_cast<Eigen::Index>(size()));
  // Amplitudes: the stick of the first N - 1 parameters.
  J.block(N, 0, N, N - 1) = stick_jacobian(x.data(), n_ - 1);
  // Times: T_k = tf sum_{i<k} g_i, the gaps g from the next N - 2 parameters; T_N = tf.
  const Eigen::MatrixXd G = stick_jacobian(x.data() + (n_ - 1), n_ - 2);
  const auto gaps = break_stick(x.data() + (n_ - 1), n_ - 2);
  Eigen::RowVectorXd cum = Eigen::RowVectorXd::Zero(N - 2);
  double cum_gap = 0.0;
  for (Eigen::Index k = 1; k < N - 1; ++k) {
    cum += G.row(k - 1);
    cum_gap += gaps[static_cast<std::size_t>(k - 1)];
    J.block(k, N - 1, 1, N - 2) = tf * cum;
    if (free_) J(k, J.cols() - 1) = (t_max_ - t_min_) * cum_gap;
  }
  if (free_ && x.back() >= 0.0 && x.back() <= 1.0) J(N - 1, J.cols() - 1) = t_max_ - t_min_;
  return J;
}

DesignAlgorithm resolve_algorithm(DesignAlgorithm a, const DesignProblem& problem,
                                  bool have_cheap_model) {
  if (a != DesignAlgorithm::kAuto) return a;
  if (have_cheap_model) return DesignAlgorithm::kTrustRegion;
  return problem.constraints.empty() ? DesignAlgorithm::kAuglagBobyqa : DesignAlgorithm::kCobyla;
}

DesignAlgorithm design_algorithm_from_string(const std::string& name) {
  if (name == "auto") return DesignAlgorithm::kAuto;
  if (name == "trust-region") return DesignAlgorithm::kTrustRegion;
  if (name == "cobyla") return DesignAlgorithm::kCobyla;
  if (name == "auglag-bobyqa") return DesignAlgorithm::kAuglagBobyqa;
  if (name == "slsqp") return DesignAlgorithm::kSlsqp;
  throw std::invalid_argument("algorithm = \"" + name +
                              "\": expected auto, trust-region, cobyla, auglag-bobyqa or slsqp");
}

std::string to_string(DesignAlgorithm a) {
  switch (a) {
    case DesignAlgorithm::kAuto:
      return "auto";
    case DesignAlgorithm::kTrustRegion:
      return "trust-region";
    case DesignAlgorithm::kCobyla:
      return "cobyla";
    case DesignAlgorithm::kAuglagBobyqa:
      return "auglag-bobyqa";
    case DesignAlgorithm::kSlsqp:
      return "slsqp";
  }
  return "?";
}

void OptimizerOptions::validate() const {
  if (max_evaluations < 1) {
    throw std::invalid_argument("max_evaluations = " + std::to_string(max_evaluations) +
                                ": expected >= 1");
  }
  auto positive = [](const char* field, double v) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string(field) + " = " + fmt(v) +
                                  ": expected a finite value > 0");
    }
  };
  positive("xtol_rel", xtol_rel);
  positive("ftol_rel", ftol_rel);
  positive("initial_step", initial_step);
  positive("constraint_tolerance", constraint_tolerance);
  positive("fd_step", fd_step);
  if (!(stall_tolerance >= 0.0 && stall_tolerance < 1.0)) {
    throw std::invalid_argument("stall_tolerance = " + fmt(stall_tolerance) +
                                ": expected a fraction in [0, 1)");
  }
  if (!(max_time_s >= 0.0))
    throw std::invalid_argument("max_time_s = " + fmt(max_time_s) + ": expected >= 0");
  if (random_starts < 0)
    throw std::invalid_argument("random_starts = " + std::to_string(random_starts) +
                                ": expected >= 0");
}

double objective_value(const DesignProblem& problem, const Estimate& estimate) {
  double f = 0.0;
  for (const auto& t : problem.objective) f += t.weight * statistic_value(estimate, t.statistic);
  return f;
}

std::vector<double> constraint_values(const DesignProblem& problem, const Estimate& estimate) {
  std::vector<double> v;
  for (const auto& c : problem.constraints) v.push_back(statistic_value(estimate, c.statistic));
  return v;
}

double max_violation(const DesignProblem& problem, const std::vector<double>& values) {
  double worst = 0.0;
  for (std::size_t i = 0; i < problem.constraints.size(); ++i) {
    worst = std::max(worst, problem.constraints[i].excess(values[i]));
  }
  return worst;
}

namespace {

std::string result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "converged";
    case nlopt::STOPVAL_REACHED:
      return "converged: stopval reached";
    case nlopt::FTOL_REACHED:
      return "converged: ftol_rel reached";
    case nlopt::XTOL_REACHED:
      return "converged: xtol_rel reached";
    case nlopt::MAXEVAL_REACHED:
      return "stopped early: max_evaluations reached";
    case nlopt::MAXTIME_REACHED:
      return "stopped early: max_time reached";
    case nlopt::ROUNDOFF_LIMITED:
      return "stopped: roundoff limited";
    case nlopt::FORCED_STOP:
      return "stopped: forced";
    case nlopt::FAILURE:
      return "failed";
    case nlopt::INVALID_ARGS:
      return "failed: invalid arguments";
    case nlopt::OUT_OF_MEMORY:
      return "failed: out of memory";
    default:
      return "unknown";
  }
}

// Step of the chain rule's central differences in the node outputs, relative
// to their size: exact for statistics linear or quadratic in them, O(h^2) else.
constexpr double kChainStep = 1e-6;

// Everything one start needs; the NLopt callbacks reach it through a pointer.
struct Run {
  Run(const DesignProblem& p, const Estimator& e, const OptimizerOptions& o,
      const ShaperParameterization& s)
      : problem(p), estimator(e), options(o), param(s) {}
  const DesignProblem& problem;
  const Estimator& estimator;
  const OptimizerOptions& options;
  const ShaperParameterization& param;
  int* used = nullptr;  // estimates over every start, against options.max_evaluations
  bool out_of_budget = false;
  int evaluations = 0;
  std::size_t flights = 0;
  std::string failure;  // set when flights failed: the run is stopped
  // The last point's estimate, shared by the objective and the constraints
  // (NLopt asks for them one by one at the same x). Local to this run.
  std::vector<double> last_x;
  Estimate last;
  double last_f = 0.0;
  std::vector<double> last_c;
  std::vector<std::vector<double>> grad_f_rows;  // per constraint gradients at last_x
  std::vector<double> last_grad_f;
  // Best point so far: feasible first, then objective.
  std::vector<std::pair<double, double>> history;
  bool have_best = false;
  std::vector<double> best_x;
  Estimate best;
  double best_f = 0.0, best_violation = 0.0;

  void record_best(const std::vector<double>& x) {
    const double viol = max_violation(problem, last_c);
    const bool feas = viol <= options.constraint_tolerance;
    const bool best_feas = have_best && best_violation <= options.constraint_tolerance;
    bool better = !have_best;
    if (have_best) {
      if (feas && !best_feas)
        better = true;
      else if (feas == best_feas)
        better = feas ? last_f < best_f : viol < best_violation;
    }
    if (better) {
      have_best = true;
      best_x = x;
      best = last;
      best_f = last_f;
      best_violation = viol;
    }
  }

  // With exact gradients (options' peaks_sensitivity_model and an estimator on
  // fixed nodes): one sensitivity flight per node gives the outputs and dY/dx,
  // and the statistics' derivatives follow by the chain rule, as central
  // differences of the fit along each dY/dx_i (exact for the mean, linear in Y,
  // and the variance, quadratic). False when not applicable.
  bool evaluate_exact(const std::vector<double>& x) {
    const auto* nodes = dynamic_cast<const NodeEstimator*>(&estimator);
    if (!options.peaks_sensitivity_model || nodes == nullptr) return false;
    const auto runs = nodes->fly({param.to_shaper(x)},
                                 options.peaks_sensitivity_model(param.jacobian(x)));
    evaluations += 1 + static_cast<int>(x.size());
    if (!runs.failures[0].empty()) {
      failure = runs.failures[0];
      throw nlopt::forced_stop();
    }
    const Eigen::MatrixXd& S = runs.outputs[0];
    const Eigen::Index outputs = 2, k = static_cast<Eigen::Index>(x.size());  // R_alpha, R_beta
    const Eigen::MatrixXd Y = S.leftCols(outputs);
    last = nodes->from_outputs(Y);
    flights += last.flights * (1 + x.size());  // the differences' units, as the trust region
    if (!last.ok()) {
      failure = last.message.empty() ? "estimate failed" : last.message;
      throw nlopt::forced_stop();
    }
    last_x = x;
    last_f = objective_value(problem, last);
    last_c = constraint_values(problem, last);
    last_grad_f.clear();
    grad_f_rows.assign(problem.constraints.size(), {});
    const double h = kChainStep * std::max(1.0, Y.cwiseAbs().maxCoeff());
    for (Eigen::Index i = 0; i < k; ++i) {
      Eigen::MatrixXd D(Y.rows(), outputs);
      for (Eigen::Index o = 0; o < outputs; ++o) D.col(o) = S.col(range_sensitivity_column(o, i, k));
      const Estimate up = nodes->from_outputs(Y + h * D), dn = nodes->from_outputs(Y - h * D);
      if (!up.ok() || !dn.ok()) {
        failure = "gradient: " + (up.ok() ? dn.message : up.message);
        throw nlopt::forced_stop();
      }
      last_grad_f.push_back((objective_value(problem, up) - objective_value(problem, dn)) / (2 * h));
      const auto cu = constraint_values(problem, up), cd = constraint_values(problem, dn);
      for (std::size_t c = 0; c < cu.size(); ++c) grad_f_rows[c].push_back((cu[c] - cd[c]) / (2 * h));
    }
    return true;
  }

  // Evaluates at x (and, if gradients are wanted, at x + h e_i in one batch,
  // or exactly: evaluate_exact).
  void evaluate(const std::vector<double>& x, bool gradients) {
    if (x == last_x && (!gradients || !last_grad_f.empty())) return;
    const int cost = 1 + (gradients ? static_cast<int>(x.size()) : 0);
    if (*used + cost > options.max_evaluations) {
      out_of_budget = true;
      throw nlopt::forced_stop();
    }
    *used += cost;
    if (gradients && evaluate_exact(x)) {
      record_best(x);
      history.emplace_back(last_f, max_violation(problem, last_c));
      if (options.progress) options.progress(*used, last_f, max_violation(problem, last_c));
      return;
    }
    std::vector<dynamics::Shaper> shapers{param.to_shaper(x)};
    if (gradients) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        auto xi = x;
        // Step inward from the upper bound so the probe stays in the box.
        xi[i] += xi[i] + options.fd_step <= 1.0 ? options.fd_step : -options.fd_step;
        shapers.push_back(param.to_shaper(xi));
      }
    }
    auto estimates = estimator.estimate_many(shapers);
    evaluations += cost;
    for (const auto& e : estimates) flights += e.flights;
    for (const auto& e : estimates) {
      if (!e.ok()) {
        failure = e.message.empty() ? "estimate failed" : e.message;
        throw nlopt::forced_stop();
      }
    }
    last_x = x;
    last = estimates[0];
    last_f = objective_value(problem, last);
    last_c = constraint_values(problem, last);
    last_grad_f.clear();
    grad_f_rows.assign(problem.constraints.size(), {});
    if (gradients) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double h = (x[i] + options.fd_step <= 1.0) ? options.fd_step : -options.fd_step;
        const auto& e = estimates[i + 1];
        last_grad_f.push_back((objective_value(problem, e) - last_f) / h);
        const auto ci = constraint_values(problem, e);
        for (std::size_t k = 0; k < ci.size(); ++k) {
          grad_f_rows[k].push_back((ci[k] - last_c[k]) / h);
        }
      }
    }
    record_best(x);
    history.emplace_back(last_f, max_violation(problem, last_c));
    if (options.progress) options.progress(*used, last_f, max_violation(problem, last_c));
  }
};

double objective_cb(unsigned n, const double* x, double* grad, void* data) {
  auto* run = static_cast<Run*>(data);
  std::vector<double> xv(x, x + n);
  run->evaluate(xv, grad != nullptr);
  if (grad != nullptr) std::copy(run->last_grad_f.begin(), run->last_grad_f.end(), grad);
  return run->last_f;
}

struct ConstraintData {
  Run* run;
  std::size_t index;
};

double constraint_cb(unsigned n, const double* x, double* grad, void* data) {
  auto* cd = static_cast<ConstraintData*>(data);
  Run* run = cd->run;
  std::vector<double> xv(x, x + n);
  run->evaluate(xv, grad != nullptr);
  const auto& c = run->problem.constraints[cd->index];
  const double sign = c.upper ? 1.0 : -1.0;
  if (grad != nullptr) {
    for (unsigned i = 0; i < n; ++i) grad[i] = sign * run->grad_f_rows[cd->index][i];
  }
  return sign * (run->last_c[cd->index] - c.limit);
}

}  // namespace

std::vector<NamedStart> design_starts(const DesignProblem& problem,
                                      const OptimizerOptions& options) {
  const ShaperParameterization param(problem);
  std::vector<NamedStart> starts;
  for (std::size_t k = 0; k < options.starts.size(); ++k) {
    const std::string name = k < options.start_names.size() ? options.start_names[k]
                                                             : "start " + std::to_string(k + 1);
    starts.push_back({name, param.from_shaper(options.starts[k])});
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < options.random_starts; ++k) {
    std::vector<double> x(param.size());
    for (auto& v : x) v = unit(rng);
    starts.push_back({"random " + std::to_string(k + 1), std::move(x)});
  }
  if (starts.empty()) starts.push_back({"centre", std::vector<double>(param.size(), 0.5)});
  return starts;
}

DesignResult optimize_shaper(const DesignProblem& problem, const Estimator& estimator,
                             const OptimizerOptions& options) {
  problem.validate();
  options.validate();
  const DesignAlgorithm algorithm =
      resolve_algorithm(options.algorithm, problem, options.cheap_model != nullptr);
  if (algorithm == DesignAlgorithm::kTrustRegion) {
    const auto* nodes = dynamic_cast<const NodeEstimator*>(&estimator);
    if (nodes == nullptr || options.cheap_model == nullptr) {
      throw std::invalid_argument(
          "algorithm = trust-region: expected an estimator on fixed design points (pce, "
          "multi-element, quadrature) and a superposition model");
    }
    return optimize_trust_region(problem, *nodes, *options.cheap_model, options);
  }
  const ShaperParameterization param(problem);
  const auto t_start = std::chrono::steady_clock::now();
  const unsigned n = static_cast<unsigned>(param.size());
  const std::vector<NamedStart> named = design_starts(problem, options);
  int used = 0;

  DesignResult result;
  bool have = false;
  double best_f = 0.0, best_viol = 0.0;
  for (const auto& [start_name, x0] : named) {
    if (used >= options.max_evaluations) break;
    Run run(problem, estimator, options, param);
    run.used = &used;
    nlopt::algorithm alg = nlopt::LN_COBYLA;
    if (algorithm == DesignAlgorithm::kAuglagBobyqa) alg = nlopt::AUGLAG;
    if (algorithm == DesignAlgorithm::kSlsqp) alg = nlopt::LD_SLSQP;
    nlopt::opt opt(alg, n);
    if (alg == nlopt::AUGLAG) {
      nlopt::opt local(nlopt::LN_BOBYQA, n);
      local.set_xtol_rel(options.xtol_rel);
      local.set_ftol_rel(options.ftol_rel);
      local.set_initial_step(options.initial_step);
      opt.set_local_optimizer(local);
    }
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(objective_cb, &run);
    std::vector<ConstraintData> cdata;
    cdata.reserve(problem.constraints.size());
    for (std::size_t k = 0; k < problem.constraints.size(); ++k) cdata.push_back({&run, k});
    for (auto& cd : cdata) {
      opt.add_inequality_constraint(constraint_cb, &cd, options.constraint_tolerance);
    }
    opt.set_xtol_rel(options.xtol_rel);
    opt.set_ftol_rel(options.ftol_rel);
    if (options.max_time_s > 0.0) opt.set_maxtime(options.max_time_s);
    if (alg != nlopt::LD_SLSQP) opt.set_initial_step(options.initial_step);

    std::vector<double> x = x0;
    for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
    double f = 0.0;
    std::string status;
    bool converged = false;
    double start_f = std::numeric_limits<double>::quiet_NaN();
    try {
      // The first estimate is the start itself, whatever the algorithm's own
      // first move (BOBYQA steps every parameter inward by its initial step).
      run.evaluate(x, false);
      start_f = run.last_f;
      opt.set_maxeval(std::max(1, options.max_evaluations - used));
      const nlopt::result r = opt.optimize(x, f);
      status = result_text(r);
      converged = r == nlopt::SUCCESS || r == nlopt::FTOL_REACHED || r == nlopt::XTOL_REACHED ||
                  r == nlopt::STOPVAL_REACHED;
    } catch (const nlopt::forced_stop&) {
      status = run.out_of_budget ? "stopped early: max_evaluations reached"
                                 : "stopped: " + (run.failure.empty() ? std::string("forced")
                                                                      : run.failure);
    } catch (const nlopt::roundoff_limited&) {
      status = "stopped: roundoff limited";
    } catch (const std::runtime_error& e) {
      status = std::string("failed: ") + e.what();
    }
    result.evaluations += run.evaluations;
    result.flights += run.flights;
    StartSummary summary{start_name, status, run.evaluations, start_f,
                         run.have_best ? run.best_f : 0.0,
                         run.have_best ? run.best_violation : 0.0, run.history};
    result.starts.push_back(summary);
    if (!run.have_best) continue;
    const bool feas = run.best_violation <= options.constraint_tolerance;
    const bool best_feas = have && best_viol <= options.constraint_tolerance;
    const bool better =
        !have || (feas && !best_feas) ||
        (feas == best_feas && (feas ? run.best_f < best_f : run.best_violation < best_viol));
    if (better) {
      have = true;
      best_f = run.best_f;
      best_viol = run.best_violation;
      result.shaper = param.to_shaper(run.best_x);
      result.estimate = run.best;
      result.objective = run.best_f;
      result.constraint_values = constraint_values(problem, run.best);
      result.feasible = feas;
      result.status = status;
      result.converged = converged;
    }
  }
  if (!have) {
    result.status = result.starts.empty() ? "failed: no start" : result.starts.front().status;
    result.converged = false;
  }
  if (!result.starts.empty()) {
    auto [lo, hi] = std::minmax_element(
        result.starts.begin(), result.starts.end(),
        [](const StartSummary& a, const StartSummary& b) { return a.objective < b.objective; });
    result.start_spread = hi->objective - lo->objective;
  }
  result.algorithm = algorithm;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace gsashape::design
