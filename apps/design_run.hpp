#pragma once
// The GSA design pipeline behind `gsashape design` and `gsashape paper`:
// modes -> classic shapers -> start and t_f -> estimator -> NLopt ->
// independent check (quadrature or Monte Carlo) -> classic shapers under the same bounds.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "apps/config_uq.hpp"
#include "shaping/design/optimizer.hpp"

namespace gsashape::app {

/// [design]: every setting of the design problem and its solver.
struct DesignConfig {
  long impulses = 9;
  double duration = 0.0;  ///< t_f [s]; 0 = the robust shaper's duration
  bool free_duration = false;
  double max_duration = 0.0;  ///< free t_f upper bound [s]; 0 = twice the robust duration
  std::string objective = "mean:alpha,mean:beta";
  std::vector<std::string> constraints;  ///< e.g. "shapley:length:alpha<=0.85"
  std::string estimator = "auto";
  long nodes = 10;         ///< PCE tensor Gauss points per input
  long degree = 0;         ///< PCE total degree; 0 = nodes - 1
  long mc_samples = 2500;  ///< MC estimator base size N (4N flights per evaluation)
  std::string algorithm = "auto";
  long max_evaluations = 300;
  double xtol_rel = 1e-4;
  std::string start = "classic";
  long random_starts = 2;
  std::string check = "quadrature";  ///< quadrature | mc | none
  long seed = 1;
  long check_flights = 10000;  ///< MC check flights (check = "mc"); 0 skips the check
  /// Integrator rtol/atol inside the optimisation loop (design::DesignSpec::loop_tolerance);
  /// 0 = the flights' own tolerances.
  double loop_tolerance = 1e-6;
  /// Trust region: stop, not converged, after two cycles in a row that each
  /// lower the merit by less than this fraction (design::OptimizerOptions).
  double stall_tolerance = 1e-5;
  /// Gradients of the trust region and SLSQP: sensitivity (forward sensitivities of the flights) or
  /// differences (design::DesignSpec::gradients).
  std::string gradients = "sensitivity";
  std::string modes;           ///< "f:zeta,..."; empty = identified from the nominal flight
};

/// Most impulses of a designed shaper: each adds a time and an amplitude to
/// the optimiser, and a gradient costs one estimate per parameter, so the
/// default 300-estimate budget moves at most ~150 parameters (75 impulses);
/// 64 keeps a margin. The paper's shapers have 9.
inline constexpr long kMaxDesignImpulses = 64;
/// Most PCE Gauss points per input (nodes^2 flights per estimate).
inline constexpr long kMaxDesignNodes = 64;
/// Most extra random starts (each runs its own trust region).
inline constexpr long kMaxRandomStarts = 64;

/// Checks every [design] setting; `name(key, flag)` gives the name to report
/// (the config key when reading the file, the flag for command-line values).
/// @throws UsageError naming the key or flag, the value and what was expected.
void validate_design_config(const DesignConfig& c,
                            const std::function<std::string(const char*, const char*)>& name);

/// A design request: the [design] settings plus what only flags give.
struct DesignRequest {
  DesignConfig config;
  UncertainFlags uncertain;                 ///< --mass, --length, --uncertain (empty: config)
  std::vector<std::string> constraints;     ///< "STATISTIC<=LIMIT", added to config.constraints
  std::vector<std::string> shapley_limits;  ///< "INPUT:OUTPUT:MAX"
  std::optional<double> horizon, rtol, atol;
  /// Where config.duration and config.max_duration came from, for the
  /// messages of checks that need the flight first (a flag when one was
  /// given, else the config key).
  std::string duration_name = "design.duration", max_duration_name = "design.max_duration";
  bool comparison = true;  ///< also estimate none/nonrobust/robust/minimax
  unsigned threads = 0;    ///< worker threads of the flights; 0 = all cores
  bool print_text = true;  ///< print the readable report on ctx.out (when !ctx.json)
  /// Also told every stage's progress (stage, done, total), e.g. by the Python
  /// module; calls are serialised but may come from worker threads.
  std::function<void(const std::string& stage, long done, long total)> on_progress;
};

struct DesignOutcome {
  nlohmann::json result;  ///< the result JSON (docs: `gsashape design --help`)
  design::DesignResult design;
  std::optional<design::Estimate> check;
  /// ("none", ...), ("gsa", ...): the estimator's statistics per shaper.
  std::vector<std::pair<std::string, design::Estimate>> table;
  bool consistent = true;  ///< surrogate within its stated error of the check
  int exit_code = kExitSuccess;
};

/// Runs the whole design. @throws UsageError for bad settings,
/// ComputationError when the design or its check cannot be estimated.
DesignOutcome run_design(const Context& ctx, const DesignRequest& request);

/// The "outputs" JSON shape (as `gsashape mc`) of an estimate, plus
/// loo_error, degree and terms for a PCE.
nlohmann::json estimate_json(const design::Estimate& e, const std::vector<std::string>& inputs);

}  // namespace gsashape::app
