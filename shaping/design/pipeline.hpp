#pragma once
// The whole GSA design, from settings to a verified shaper: swing modes ->
// classic shapers -> t_f and the start -> estimator -> NLopt -> independent
// check -> the classic shapers under the same bounds. apps/ turns flags and
// files into a DesignSpec and the DesignReport into JSON and text.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/scenario.hpp"
#include "shaping/classic.hpp"
#include "shaping/design/estimator.hpp"
#include "shaping/design/optimizer.hpp"
#include "shaping/design/superposition.hpp"
#include "shaping/design/verify.hpp"
#include "uq/distribution.hpp"

namespace gsashape::design {

/// Which estimator the optimiser runs on.
struct EstimatorSettings {
  /// "auto" (quadrature when a constraint bounds a Sobol index or Shapley
  /// effect, else pce), "pce" (tensor Gauss projection), "quadrature"
  /// (composite Gauss, no surrogate), "multi-element" (adaptive, adapted once on
  /// the start shaper) or "mc" (pick-freeze).
  std::string kind = "auto";
  std::size_t max_flights = 100;  ///< multi-element nodes (the adaptation's budget)
  /// The quadrature estimator's rule: 3 panels x 4 points per input (144
  /// flights for two inputs), apart from the check's 4 x 4.
  QuadratureOptions quadrature{3, 4, {}};
  unsigned nodes = 10;         ///< PCE Gauss points per input
  unsigned degree = 0;         ///< PCE total degree; 0 = nodes - 1
  /// Runs per input of the PCE's Sobol' regression design, used instead of the grid
  /// when nodes^d exceeds kMaxTensorFlights (300 runs for six inputs).
  std::size_t regression_runs_per_input = 50;
  std::size_t mc_samples = 2500;  ///< MC base size N (4N flights per evaluation for 2 inputs)
  std::uint64_t seed = 1;
  /// @throws std::invalid_argument naming "estimator", "nodes" or "mc_samples".
  void validate() const;
};

/// Most flights of a tensor rule the design builds by itself: the PCE grid
/// (nodes^d), the quadrature estimator's and the quadrature check's composite
/// rules ((panels x points)^d). Two inputs stay far below (100, 144, 256); from
/// three or four inputs on, the "auto" choices turn to regression and Monte Carlo,
/// and the report says so (DesignReport::choices).
inline constexpr double kMaxTensorFlights = 500.0;

/// Progress of a stage: (stage name, done, total).
using StageProgress = std::function<void(const std::string&, long, long)>;

struct DesignSpec {
  /// The flights of the design (horizon and tolerances as the design wants).
  dynamics::FlightScenario scenario;
  /// The flight the modes are identified from (the full swing record).
  dynamics::FlightScenario nominal;
  uq::JointDistribution inputs{{"mass", "length"},
                               {uq::Distribution::uniform(0.2, 1.0),
                                uq::Distribution::uniform(0.2, 1.8)}};
  /// Impulses, objective and constraints; its duration fields are set by run_design
  /// from the ones below.
  DesignProblem problem;
  double duration = 0.0;      ///< fixed t_f [s]; 0 = the robust shaper's
  bool free_duration = false;
  double max_duration = 0.0;  ///< free t_f upper bound [s]; 0 = twice the robust duration
  /// Algorithm, budget, random starts; its starts are set by run_design.
  OptimizerOptions optimizer;
  EstimatorSettings estimator;
  /// The modes of the classic shapers; empty = identified from `nominal`.
  std::vector<shaping::Mode> modes;
  /// "classic" (robust, minimax and nonrobust, each a start), "robust",
  /// "minimax" or "nonrobust", unless start_shaper is set.
  std::string start = "classic";
  std::optional<dynamics::Shaper> start_shaper;
  /// The independent check: "quadrature" (composite Gauss on nodes that are
  /// not the design's), "mc" (pick-freeze with its own seed) or "none".
  std::string check = "quadrature";
  /// 16 x 16 = 256 flights for two inputs, plus the same rule on half the
  /// panels (8 x 8 = 64) for the check's error estimate (its mean_ci, std_ci).
  QuadratureOptions check_quadrature{4, 4, {}};
  std::size_t check_flights = 10000;             ///< MC check flights
  /// The trust region's cheap model (used when the estimator is on fixed nodes).
  SuperpositionOptions superposition;
  /// Integrator rtol and atol of the flights inside the optimisation loop
  /// (the estimator's evaluations and the superposition responses), never
  /// tighter than the scenario's own. Measured: rtol 1e-6 halves a flight's
  /// cost and keeps R within 6e-6 deg over the box, far below any difference
  /// an optimiser step makes. The reported statistics of the design, the check
  /// and the comparison fly at the scenario's tolerances. 0 = the scenario's
  /// (the multi-element estimator always uses them: it would adapt twice).
  double loop_tolerance = 1e-6;
  /// The gradients of the trust region and SLSQP: "sensitivity" (one flight per
  /// node with forward sensitivities, exact to the flights' tolerance; an
  /// estimator on fixed nodes and a shaped-step mission, else forward
  /// differences, said in DesignReport::choices) or "differences" (n + 1 flights
  /// per node, OptimizerOptions::fd_step).
  std::string gradients = "sensitivity";
  bool comparison = true;  ///< also estimate none/nonrobust/robust/minimax
  /// Worker threads of every batch of flights (0 = all cores); results do not
  /// depend on it.
  unsigned threads = 0;
  StageProgress progress;  ///< optional
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// The seed of the independent check: apart from every design seed.
inline constexpr std::uint64_t kCheckSeed = 20251215;

struct DesignReport {
  std::vector<shaping::Mode> modes;
  bool modes_identified = false;
  std::vector<shaping::NamedShaper> classic;  ///< classic_set(modes)
  DesignProblem problem;                      ///< as solved (t_f filled in)
  std::string estimator;                      ///< "pce" or "mc"
  std::size_t flights_per_evaluation = 0;
  DesignResult result;
  std::optional<Estimate> check;  ///< the independent check of result.shaper
  std::vector<ConstraintVerdict> constraints;
  std::vector<Agreement> agreement;  ///< empty without a check
  bool consistent = true;            ///< every agreement holds
  /// ("none", ...), ("nonrobust", ...), ... ("gsa", result.estimate): the
  /// estimator's statistics of each shaper (only "gsa" without comparison).
  std::vector<std::pair<std::string, Estimate>> table;
  /// The shapers in table order; none for "none" (unshaped).
  std::vector<std::optional<dynamics::Shaper>> table_shapers;
  std::string check_kind;  ///< "quadrature" or "mc" when a check ran
  /// Choices made for the user because a tensor rule was unaffordable (e.g. "check: mc,
  /// the quadrature rule has 16^6 = 16777216 flights"); empty for two inputs.
  std::vector<std::string> choices;
  /// Re-optimisations with constraint limits moved by the bias the check measured
  /// (the surrogate met a constraint the check did not).
  struct BiasCorrection {
    int round = 0;
    DesignProblem problem;  ///< with the moved limits
    double objective = 0.0;
  };
  std::vector<BiasCorrection> bias_corrections;
  std::size_t check_flights = 0, comparison_flights = 0;
  /// The integrator rtol/atol the optimisation loop flew at (0 = the scenario's).
  double loop_tolerance = 0.0;
  /// How the gradients were taken: "sensitivity" or "differences" (the trust
  /// region and SLSQP), "none" (a derivative-free algorithm).
  std::string gradients = "differences";
  std::size_t cheap_flights = 0;  ///< the superposition model's response flights
  std::size_t setup_flights = 0;  ///< the multi-element adaptation's flights
  std::vector<surrogate::ElementRecord> elements;  ///< multi-element partition
  std::size_t total_flights() const {
    return result.flights + check_flights + comparison_flights + cheap_flights + setup_flights;
  }
};

/// Runs the design. Numerical trouble (an optimiser stopped early, an
/// infeasible design, surrogate and check disagreeing) is in the report; a
/// design whose estimates cannot be computed at all (failed flights,
/// identification) is returned with `failure` set.
/// @throws std::invalid_argument for an invalid spec.
struct DesignRun {
  std::optional<DesignReport> report;
  std::string failure;  ///< why there is no report
};
DesignRun run_design(const DesignSpec& spec);

}  // namespace gsashape::design
