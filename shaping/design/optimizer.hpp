#pragma once
// The GSA shaper design problem (spec §6, the paper's eq. 9) in its general
// form, solved with NLopt: N impulses on the simplex, times from 0 to t_f,
// a weighted sum of output statistics as the objective, and any number of
// bounds on statistics, Sobol indices or Shapley effects as constraints.
//
// Parameterisation: every unknown lives in [0, 1], and the map to a shaper
// enforces the simplex and the ordering by construction (stick-breaking):
//   A_1 = a_1, A_k = a_k prod_{j<k} (1 - a_j), A_N = prod_{j<N} (1 - a_j),
//   gaps g_1..g_{N-1} of t_f likewise from b_1..b_{N-2}, T_k = g_1 + ... + g_k,
//   and, when t_f is free, t_f = t_min + c (t_max - t_min).
// So every point of the box is a valid shaper, and every shaper with
// non-negative amplitudes and ordered times has a preimage.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dynamics/reference.hpp"
#include "shaping/design/estimator.hpp"

namespace gsashape::design {

struct ObjectiveTerm {
  StatisticRef statistic;
  double weight = 1.0;
};

struct DesignConstraint {
  StatisticRef statistic;
  bool upper = true;  ///< true: statistic <= limit; false: statistic >= limit
  double limit = 0.0;
  std::string name;  ///< for reports, e.g. "shapley(length, range_alpha_deg) <= 0.85"
  /// How far `value` is past the limit, signed: value - limit (upper) or
  /// limit - value (lower); > 0 is a violation.
  double excess(double value) const { return upper ? value - limit : limit - value; }
};

struct DesignProblem {
  std::size_t impulses = 9;  ///< N >= 2
  /// Fixed t_f [s] (> 0) when !free_duration; otherwise t_f in [min_duration, max_duration].
  double duration = 0.0;
  bool free_duration = false;
  double min_duration = 0.0, max_duration = 0.0;  ///< [s]
  std::vector<ObjectiveTerm> objective;           ///< minimised; non-empty
  std::vector<DesignConstraint> constraints;
  /// @throws std::invalid_argument naming the field ("impulses", "duration", ...).
  void validate() const;
};

/// The map between the box [0, 1]^n and shapers (see the file comment).
class ShaperParameterization {
 public:
  /// @throws std::invalid_argument as DesignProblem::validate().
  explicit ShaperParameterization(const DesignProblem& problem);
  std::size_t size() const;  ///< n = (N - 1) + (N - 2) + (free t_f ? 1 : 0)
  /// The shaper at x (clamped to the box). @throws std::invalid_argument on a wrong size.
  dynamics::Shaper to_shaper(const std::vector<double>& x) const;
  /// The preimage of `shaper`. A shaper with fewer than N impulses is padded
  /// with zero-amplitude impulses in the middle of its longest gaps; a fixed
  /// t_f rescales its times to t_f.
  /// @throws std::invalid_argument naming "start" for more than N impulses or
  /// negative amplitudes.
  std::vector<double> from_shaper(const dynamics::Shaper& shaper) const;
  /// d(T_1..T_N, A_1..A_N) / dx at x: rows = 2N (times, then amplitudes), cols = size().
  /// Exact (the closed-form derivative of the stick-breaking map).
  /// @throws std::invalid_argument on a wrong size.
  Eigen::MatrixXd jacobian(const std::vector<double>& x) const;

 private:
  std::size_t n_;
  bool free_;
  double duration_, t_min_, t_max_;
};

/// Measured on the paper's problem (docs/benchmarks.md, "GSA shaper design"),
/// 300 evaluations of 100 flights each: without constraints BOBYQA reaches an
/// objective 3x lower than COBYLA for the same flights; with the Shapley
/// constraint the augmented Lagrangian around BOBYQA had not yet met the
/// constraint after 300 evaluations, while COBYLA had. SLSQP with
/// finite-difference gradients goes lower still but needs ~5x the flights.
enum class DesignAlgorithm {
  kAuto,          ///< the trust region when a superposition model is given, else as measured:
                  ///< BOBYQA without constraints, COBYLA with them
  kTrustRegion,   ///< multi-fidelity trust region (see trust_region.hpp): multi-start on the
                  ///< corrected superposition model, full flights at the centres

  kCobyla,        ///< derivative-free, native inequality constraints
  kAuglagBobyqa,  ///< augmented Lagrangian around BOBYQA
  kSlsqp,         ///< gradient-based; forward-difference gradients, one parallel batch each
};
/// kAuto resolved for a problem; other algorithms unchanged.
DesignAlgorithm resolve_algorithm(DesignAlgorithm a, const DesignProblem& problem,
                                  bool have_cheap_model = false);
/// "auto", "trust-region", "cobyla", "auglag-bobyqa", "slsqp".
/// @throws std::invalid_argument naming "algorithm".
DesignAlgorithm design_algorithm_from_string(const std::string& name);
std::string to_string(DesignAlgorithm a);

class SuperpositionModel;

struct OptimizerOptions {
  DesignAlgorithm algorithm = DesignAlgorithm::kAuto;
  /// Estimates over the whole optimisation (every start), each one shaper's
  /// statistics (a batch of flights); a forward-difference gradient in n
  /// parameters costs n. Honoured exactly: never exceeded.
  int max_evaluations = 300;
  double xtol_rel = 1e-4;     ///< on the [0, 1] parameters
  double ftol_rel = 1e-6;
  double max_time_s = 0.0;     ///< 0 = no limit
  double initial_step = 0.05;  ///< COBYLA/BOBYQA initial trust radius in the box
  double constraint_tolerance = 1e-6;
  double fd_step = 1e-4;  ///< SLSQP forward-difference step in the box
  /// Starting shapers (padded to N impulses). Empty: the centre of the box.
  std::vector<dynamics::Shaper> starts;
  std::vector<std::string> start_names;  ///< optional, one per start ("robust", ...)
  int random_starts = 0;   ///< extra starts drawn uniformly in the box
  std::uint64_t seed = 1;  ///< for random_starts
  /// Called after every estimate with (evaluation, objective, max constraint violation);
  /// evaluation never exceeds max_evaluations.
  std::function<void(int, double, double)> progress;
  /// The cheap model of the trust region (not owned; its points must be the
  /// estimator's design points, in order). Null: no trust region.
  const SuperpositionModel* cheap_model = nullptr;
  /// Trust region: the estimator's flights with the peaks behind each range
  /// (shaped_peaks_model()). Given, the stationarity test also measures the
  /// Clarke subdifferential of the ranges from the competing peaks (see
  /// trust_region.hpp), at one more estimate per Jacobian. Empty: not measured.
  ShapedModel peaks_model;
  /// Trust region (with peaks_model) and SLSQP (with an estimator on fixed nodes):
  /// the gradients from forward sensitivities instead of forward differences. Called at each centre with d(T, A)/dx of the
  /// parameterisation (2N x n), it gives shaped_peaks_sensitivity_model()'s model:
  /// one flight per node instead of n + 1, exact to the flights' tolerance. Each
  /// such flight costs about as much as the n + 1 it replaces (docs/benchmarks.md,
  /// "Flight sensitivities"), so it counts as n + 1 estimates and flights in the
  /// budget and the reports. Empty: forward differences (fd_step).
  std::function<ShapedModel(const Eigen::MatrixXd& directions)> peaks_sensitivity_model;
  /// Trust region with peaks_model: besides the peaks' linear programme, fly
  /// the curved step (the same linearisation with the cheap model's
  /// curvature) and take the better. False: the programme alone, as before
  /// 2026-12-24 (for comparisons).
  bool curved_steps = true;
  /// Trust region: first-order optimality reached when the KKT residual
  /// (projected on the box and the active constraints, multipliers by least
  /// squares; the smallest convex combination of those at the recent centres,
  /// since the objective has kinks) is below kkt_tolerance (1 + |objective|)
  /// per unit box parameter: no first-order decrease of more than 1 % of the
  /// objective for a move across the whole box.
  double kkt_tolerance = 1e-2;
  double initial_radius = 0.1;  ///< trust region, in the [0, 1] box (max norm)
  double min_radius = 1e-4;     ///< stop when the radius falls below
  int cheap_evaluations = 150;  ///< cheap-model evaluations per subproblem
  /// Trust region: stop (not converged) when a cycle between two Jacobians
  /// lowers the merit by less than this fraction of (1 + |merit|). 1e-5:
  /// smaller than the ~2e-4 per cycle a design still gains near its end, so a
  /// design that approaches the KKT test gets there (docs/benchmarks.md,
  /// "The stall tolerance's default").
  double stall_tolerance = 1e-5;

  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// One start's course.
struct StartSummary {
  std::string name;    ///< "robust", "random 1", ...
  std::string status;  ///< NLopt's termination in words
  int evaluations = 0;
  double start_objective = 0.0;  ///< at the exact start shaper
  double objective = 0.0;
  double max_violation = 0.0;
  /// (objective, max violation) after every evaluation, in order: the course
  /// of the optimisation, to judge whether more evaluations would pay.
  std::vector<std::pair<double, double>> history;
};

struct DesignResult {
  dynamics::Shaper shaper;           ///< the best shaper found (feasible if any was)
  Estimate estimate;                 ///< the estimator's statistics at `shaper`
  double objective = 0.0;
  std::vector<double> constraint_values;  ///< statistic values, in problem order
  bool feasible = false;                  ///< every constraint within its tolerance
  /// In words: the termination of the best start ("converged: xtol_rel reached", ...).
  std::string status;
  DesignAlgorithm algorithm = DesignAlgorithm::kAuto;  ///< the one that ran
  bool converged = false;   ///< false when stopped by max_evaluations, time, or a failure
  /// First-order optimality measure at `shaper` (trust region: the KKT
  /// residual per unit parameter; NaN when the algorithm has no gradient).
  double optimality = std::numeric_limits<double>::quiet_NaN();
  /// Trust region: steps taken along the peaks' descent direction where the
  /// corrected model stalled at a kink (see trust_region.hpp).
  int bundle_steps = 0;
  /// Accepted steps of the peaks' minimax linear programme (trust region only).
  int peak_steps = 0;
  /// Accepted steps of the same linearisation with the cheap model's
  /// curvature (trust region only).
  int curved_steps = 0;
  double kkt_threshold = std::numeric_limits<double>::quiet_NaN();  ///< converged if below
  int iterations = 0;  ///< trust-region iterations (centres tried)
  int evaluations = 0;      ///< estimator calls over all starts
  std::size_t flights = 0;  ///< flights over all starts
  double wall_time_s = 0.0;
  std::vector<StartSummary> starts;
  /// max - min over the starts' objectives (the spread of the local optima found).
  double start_spread = 0.0;
};

/// A start in the [0, 1] box with its name.
struct NamedStart {
  std::string name;
  std::vector<double> x;
};
/// The starts of a design: options.starts (padded to N impulses), then the
/// random ones, or the centre of the box if there are none.
/// @throws std::invalid_argument as ShaperParameterization::from_shaper.
std::vector<NamedStart> design_starts(const DesignProblem& problem,
                                      const OptimizerOptions& options);

/// Minimises the problem's objective over shapers.
/// @throws std::invalid_argument for an invalid problem or options; numerical
/// trouble (failed flights, an early stop) is reported in the result.
DesignResult optimize_shaper(const DesignProblem& problem, const Estimator& estimator,
                             const OptimizerOptions& options);

/// The objective and constraint values of `estimate` for `problem`.
double objective_value(const DesignProblem& problem, const Estimate& estimate);
std::vector<double> constraint_values(const DesignProblem& problem, const Estimate& estimate);
/// max(0, violation) over the constraints (0 when all hold).
double max_violation(const DesignProblem& problem, const std::vector<double>& values);

}  // namespace gsashape::design
