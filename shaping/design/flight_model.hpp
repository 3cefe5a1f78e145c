#pragma once
// The flight as a model of named uncertain inputs: x (physical units, one value
// per input name, e.g. "mass" [kg], "length" [m]; see
// dynamics::scenario_parameter) -> the scenario flown with those parameters ->
// outputs (R_alpha, R_beta) [deg]. A failed flight throws, which the batch
// evaluator records as that sample's failure.
#include <string>
#include <vector>

#include "dynamics/scenario.hpp"
#include "shaping/design/estimator.hpp"
#include "uq/batch.hpp"

namespace gsashape::design {

/// Output names of flight_model() and shaped_flight_model(), in order.
const std::vector<std::string>& flight_outputs();

/// The scenario's own shaper and mission, flown at x.
/// @throws std::invalid_argument naming "input" for a name the scenario does not know.
uq::Model flight_model(const dynamics::FlightScenario& scenario, std::vector<std::string> inputs);

/// The scenario's mission shaped by the shaper given per call, flown at x.
/// @throws std::invalid_argument naming "input" for a name the scenario does not know.
ShapedModel shaped_flight_model(const dynamics::FlightScenario& scenario,
                                std::vector<std::string> inputs);

/// Candidates per side (max, min) of each swing angle in shaped_peaks_model().
inline constexpr std::size_t kPeakCandidates = 6;
/// The time [s] of a padding pair in shaped_peaks_model()'s outputs.
inline constexpr double kNoPeak = -1.0;

/// The shaped flight of shaped_flight_model() with, after (R_alpha, R_beta)
/// [deg], a block per angle (alpha, then beta) of 4 kPeakCandidates numbers:
/// kPeakCandidates pairs (t [s], value [deg]) of the largest points of the
/// angle's record (dynamics::Extremum: local maxima and end points), largest
/// first, then kPeakCandidates pairs of the smallest (local minima and end
/// points), smallest first; a short record is padded with (kNoPeak, 0). The first
/// pair of each side is the range's own max (min): R = value(max) - value(min).
/// For the design's stationarity test: R is a max minus a min, and the peaks
/// that compete for them give its one-sided gradients.
/// @throws std::invalid_argument naming "input" for a name the scenario does not know.
ShapedModel shaped_peaks_model(const dynamics::FlightScenario& scenario,
                               std::vector<std::string> inputs);

/// Columns of shaped_peaks_model()'s outputs: 2 + 8 kPeakCandidates.
inline constexpr std::size_t kPeakColumns = 2 + 8 * kPeakCandidates;

/// shaped_peaks_model() with the exact derivatives of its outputs along the k
/// columns of `directions` (2N x k: d(T_0..T_{N-1}, A_0..A_{N-1}) per direction,
/// e.g. ShaperParameterization::jacobian), from one flight with forward
/// sensitivities (dynamics::simulate_flight_sensitivity) instead of k + 1 flights.
/// Outputs: the kPeakColumns of shaped_peaks_model(), then dR_alpha and dR_beta
/// along the directions (k each), then for each of its 4 kPeakCandidates (t,
/// value) pairs in order the derivatives of the value (k each; 0 for a pad).
/// Scope: the scenario's mission must be a shaped step (dynamics::is_shaped_step).
/// @throws std::invalid_argument naming "input" for a name the scenario does not know,
/// "reference" when the mission is not a step, or as simulate_flight_sensitivity for the
/// directions (per call, when their rows are not 2N of the shaper).
ShapedModel shaped_peaks_sensitivity_model(const dynamics::FlightScenario& scenario,
                                           std::vector<std::string> inputs,
                                           Eigen::MatrixXd directions);

/// The column of shaped_peaks_sensitivity_model()'s outputs (k directions) that holds
/// the derivative of range `output` (0: R_alpha, 1: R_beta) along direction `i`.
constexpr Eigen::Index range_sensitivity_column(Eigen::Index output, Eigen::Index i,
                                                Eigen::Index k) {
  return static_cast<Eigen::Index>(kPeakColumns) + output * k + i;
}
/// The column that holds the derivative of candidate pair `slot`'s value (slot j is
/// the pair at columns 2 + 2j, 3 + 2j) along direction `i`.
constexpr Eigen::Index peak_sensitivity_column(Eigen::Index slot, Eigen::Index i, Eigen::Index k) {
  return static_cast<Eigen::Index>(kPeakColumns) + (2 + slot) * k + i;
}

/// Output names of extremes_flight_model(), in order.
const std::vector<std::string>& extremes_outputs();

/// The flight recorded every `trace_interval` [s], returning (R_alpha, R_beta
/// [deg], then the times [s] of max alpha, min alpha, max beta, min beta on
/// that record): where the swing range is decided, for kink studies.
/// @throws std::invalid_argument naming "trace_interval" unless > 0, or "input".
uq::Model extremes_flight_model(dynamics::FlightScenario scenario, std::vector<std::string> inputs,
                                double trace_interval);

}  // namespace gsashape::design
