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
  for (const auto& c : constraints) {
    if (!std::isfinite(c.limit)) {
      throw std::invalid_argument("constraint " + c.name + " limit = " + fmt(c.limit) +
                                  ": expected finite");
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

dynamics::ImpulseSequence ShaperParameterization::to_shaper(const std::vector<double>& x) const {
  if (x.size() != size()) {
    throw std::invalid_argument("parameters: " + std::to_string(x.size()) + " values, expected " +
                                std::to_string(size()));
  }
  const double tf = free_ ? t_min_ + std::clamp(x.back(), 0.0, 1.0) * (t_max_ - t_min_) : duration_;
  dynamics::ImpulseSequence s;
  s.amplitudes = break_stick(x.data(), n_ - 1);
  const auto gaps = break_stick(x.data() + (n_ - 1), n_ - 2);
  s.times.resize(n_);
  s.times[0] = 0.0;
  for (std::size_t i = 1; i < n_; ++i) s.times[i] = s.times[i - 1] + gaps[i - 1] * tf;
  s.times[n_ - 1] = tf;  // exact, not a rounded sum
  // Renormalise the rounding of the stick: the simplex holds to the last bit
  // the validator can see.
  double sum = 0.0;
  for (double a : s.amplitudes) sum += a;
  for (double& a : s.amplitudes) a /= sum;
  return s;
}

std::vector<double> ShaperParameterization::from_shaper(
    const dynamics::ImpulseSequence& shaper) const {
  if (shaper.times.empty() || shaper.times.size() != shaper.amplitudes.size()) {
    throw std::invalid_argument("start: expected a non-empty shaper with equal-length arrays");
  }
  if (shaper.times.size() > n_) {
    throw std::invalid_argument("start: " + std::to_string(shaper.times.size()) +
                                " impulses: expected at most impulses = " + std::to_string(n_));
  }
  std::vector<double> t = shaper.times, a = shaper.amplitudes;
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

DesignAlgorithm resolve_algorithm(DesignAlgorithm a, const DesignProblem& problem) {
  if (a != DesignAlgorithm::kAuto) return a;
  return problem.constraints.empty() ? DesignAlgorithm::kAuglagBobyqa : DesignAlgorithm::kCobyla;
}

DesignAlgorithm design_algorithm_from_string(const std::string& name) {
  if (name == "auto") return DesignAlgorithm::kAuto;
  if (name == "cobyla") return DesignAlgorithm::kCobyla;
  if (name == "auglag-bobyqa") return DesignAlgorithm::kAuglagBobyqa;
  if (name == "slsqp") return DesignAlgorithm::kSlsqp;
  throw std::invalid_argument("algorithm = \"" + name +
                              "\": expected auto, cobyla, auglag-bobyqa or slsqp");
}

std::string to_string(DesignAlgorithm a) {
  switch (a) {
    case DesignAlgorithm::kAuto:
      return "auto";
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
    const auto& c = problem.constraints[i];
    worst = std::max(worst, c.upper ? values[i] - c.limit : c.limit - values[i]);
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

// Everything one start needs; the NLopt callbacks reach it through a pointer.
struct Run {
  Run(const DesignProblem& p, const Estimator& e, const OptimizerOptions& o,
      const ShaperParameterization& s)
      : problem(p), estimator(e), options(o), param(s) {}
  const DesignProblem& problem;
  const Estimator& estimator;
  const OptimizerOptions& options;
  const ShaperParameterization& param;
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

  // Evaluates at x (and, if gradients are wanted, at x + h e_i in one batch).
  void evaluate(const std::vector<double>& x, bool gradients) {
    if (x == last_x && (!gradients || !last_grad_f.empty())) return;
    std::vector<dynamics::ImpulseSequence> shapers{param.to_shaper(x)};
    if (gradients) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        auto xi = x;
        // Step inward from the upper bound so the probe stays in the box.
        xi[i] += xi[i] + options.fd_step <= 1.0 ? options.fd_step : -options.fd_step;
        shapers.push_back(param.to_shaper(xi));
      }
    }
    auto estimates = estimator.estimate_many(shapers);
    ++evaluations;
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
    if (options.progress) options.progress(evaluations, last_f, max_violation(problem, last_c));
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

DesignResult optimize_shaper(const DesignProblem& problem, const Estimator& estimator,
                             const OptimizerOptions& options) {
  problem.validate();
  options.validate();
  const ShaperParameterization param(problem);
  const auto t_start = std::chrono::steady_clock::now();
  const unsigned n = static_cast<unsigned>(param.size());
  const DesignAlgorithm algorithm = resolve_algorithm(options.algorithm, problem);

  std::vector<std::vector<double>> starts;
  for (const auto& s : options.starts) starts.push_back(param.from_shaper(s));
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < options.random_starts; ++k) {
    std::vector<double> x(n);
    for (auto& v : x) v = unit(rng);
    starts.push_back(std::move(x));
  }
  if (starts.empty()) starts.emplace_back(n, 0.5);

  DesignResult result;
  bool have = false;
  double best_f = 0.0, best_viol = 0.0;
  for (const auto& x0 : starts) {
    Run run(problem, estimator, options, param);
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
    opt.set_maxeval(options.max_evaluations);
    if (options.max_time_s > 0.0) opt.set_maxtime(options.max_time_s);
    if (alg != nlopt::LD_SLSQP) opt.set_initial_step(options.initial_step);

    std::vector<double> x = x0;
    for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
    double f = 0.0;
    std::string status;
    bool converged = false;
    try {
      const nlopt::result r = opt.optimize(x, f);
      status = result_text(r);
      converged = r == nlopt::SUCCESS || r == nlopt::FTOL_REACHED || r == nlopt::XTOL_REACHED ||
                  r == nlopt::STOPVAL_REACHED;
    } catch (const nlopt::forced_stop&) {
      status = "stopped: " + (run.failure.empty() ? std::string("forced") : run.failure);
    } catch (const nlopt::roundoff_limited&) {
      status = "stopped: roundoff limited";
    } catch (const std::runtime_error& e) {
      status = std::string("failed: ") + e.what();
    }
    result.evaluations += run.evaluations;
    result.flights += run.flights;
    StartSummary summary{status, run.evaluations, run.have_best ? run.best_f : 0.0,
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
  result.algorithm = algorithm;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace gsashape::design
