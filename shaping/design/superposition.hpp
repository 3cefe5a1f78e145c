#pragma once
// A cheap model of the shaped flight for the optimiser's inner iterations:
// linearised superposition. At each design point the closed loop is flown
// once with a small step (a fraction `step_fraction` of the mission); its
// swing response y(t), divided by that fraction, is the unit response. A
// shaper (T_i, A_i) then predicts alpha(t) = sum_i A_i y(t - T_i), and
// R = max_t alpha - min_t alpha on a uniform grid, with exact derivatives of
// this model: dR/dA_i = y(t+ - T_i) - y(t- - T_i) and dR/dT_i =
// -A_i (y'(t+ - T_i) - y'(t- - T_i)) at the grid extremes t+ and t- (the
// envelope theorem). Measured against full flights of the ZV, ZVD and
// minimax cascades at the corners of the paper's box (2026-12-15): within
// 0.5-25 % for L >= 1 m, 10-15 % at L = 0.3 m with m = 0.2 kg, and up to 2x
// off at L = 0.3 m with m = 1 kg (the short heavy pendulum is far from
// linear), so the optimiser only ever uses it corrected by full flights
// (value and Jacobian at the trust-region centre).
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dynamics/scenario.hpp"
#include "uq/batch.hpp"

namespace gsashape::design {

struct SuperpositionOptions {
  /// The small step as a fraction of the mission: small enough that the
  /// closed loop stays linear, large enough that y is well above the
  /// integrator's error (y ~ 1e-2 of the full swing, error ~ 1e-8 deg).
  double step_fraction = 0.01;
  /// Grid of the response and of the max/min search [s]. The swing (~0.5 Hz)
  /// peak is missed by at most (2 pi f dt)^2 / 8 ~ 2e-4 of its amplitude at
  /// 10 ms: far below the model's own error, which the full flights correct.
  double sample_interval = 0.01;
  uq::BatchOptions batch;  ///< threads of the response flights
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// Predicted outputs and their derivatives for one shaper at every point.
struct SuperpositionEvaluation {
  Eigen::MatrixXd outputs;  ///< rows = points, cols = (R_alpha, R_beta) [deg]
  /// Per output: rows = points, cols = impulses; d output / d T_i [deg/s] and d / d A_i [deg].
  std::vector<Eigen::MatrixXd> d_times, d_amplitudes;
};

class SuperpositionModel {
 public:
  /// Flies the small-step response at every row of `points` (physical units,
  /// one column per input name). A failed flight is recorded in failure().
  /// @throws std::invalid_argument for invalid options, scenario or input names.
  SuperpositionModel(const dynamics::FlightScenario& scenario,
                     const std::vector<std::string>& inputs, const Eigen::MatrixXd& points,
                     SuperpositionOptions options = {});
  /// Design points; one small-step response flight was flown at each, so this
  /// is also the model's flight count.
  std::size_t points() const { return alpha_.size(); }
  /// Why the model cannot be used (a response flight failed); empty if it can.
  const std::string& failure() const { return failure_; }
  /// @throws std::invalid_argument if failure() is set.
  SuperpositionEvaluation evaluate(const dynamics::Shaper& shaper, bool derivatives) const;

 private:
  SuperpositionOptions options_;
  double horizon_ = 0.0;
  std::vector<Eigen::VectorXd> alpha_, beta_;  // unit responses on the grid [deg]
  std::string failure_;
};

}  // namespace gsashape::design
