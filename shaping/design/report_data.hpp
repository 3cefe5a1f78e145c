#pragma once
// Every number of the shaper report (`gsashape report`, `gsashape paper`),
// computed: the identification flight and its spectrum, the sensitivity
// curves of the shapers, their nominal flights, a grid of flights over two of
// the uncertain inputs for the heat maps (the others held at a nominal value),
// and Monte Carlo and PCE statistics of every shaper over all of them. Plain
// values; the tables, figures and HTML are apps/'s.
//
// Failed flights are reported in ReportData::message (the first failure, with
// the flight named), never thrown.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dynamics/scenario.hpp"
#include "shaping/design/estimator.hpp"
#include "shaping/identify.hpp"
#include "uq/distribution.hpp"

namespace gsashape::design {

/// A shaper of the report. key: file-name safe ("none", "robust", "gsa").
struct ReportShaper {
  std::string key, label;
  dynamics::Shaper shaper;  ///< the identity when unshaped
};

/// Statistics already computed elsewhere (e.g. by a design run); the missing
/// ones the report computes itself.
/// The default estimator names of the report's tables.
inline constexpr const char* kMcName = "MC";
inline constexpr const char* kPceName = "PCE";

struct GivenStatistics {
  std::optional<Estimate> mc, pce;
  std::string mc_note, pce_note;  ///< where they came from (seed, flights)
  /// What estimated them, for the tables' "estimator" column: a design's
  /// independent check is "quadrature check" by default, not Monte Carlo, and a
  /// constrained design's own estimator is a quadrature, not a PCE.
  std::string mc_name = kMcName, pce_name = kPceName;
};

struct ReportDataOptions {
  long grid = 15;              ///< heat-map points per input (grid x grid flights per shaper)
  long mc_samples = 500;       ///< MC base N (4N flights) for shapers without given MC
  long mc_seed = 20251214;     ///< one seed for every shaper (common random numbers)
  /// PCE Gauss points per input; for more than two inputs, when pce_nodes^d
  /// exceeds kMaxTensorFlights (pipeline.hpp: 500), the PCE is fitted by
  /// regression on a Sobol' design of 50 d flights instead, as the design's
  /// estimator is (said in ReportData::choices).
  long pce_nodes = 10;
  double trace_interval = 0.02;  ///< [s] sampling of the nominal traces
  unsigned threads = 0;          ///< workers of every batch of flights; 0 = all cores
  /// @throws std::invalid_argument naming "grid", "mc_samples", "mc_seed" or "pce_nodes"
  /// (each expected >= 2, the seed >= 0) or "trace_interval" (unless > 0).
  void validate() const;
};

/// The plotted range of an input: its support, or its central 99 % if unbounded.
struct Bounds {
  double lo = 0.0, hi = 0.0;
};
Bounds plot_bounds(const uq::Distribution& d);

/// The nominal unshaped flight the modes are identified on, and its spectrum.
struct IdentificationData {
  double t_start = 0.0, t_end = 0.0;  ///< [s] the samples used
  shaping::SwingModes modes;          ///< identified α and β modes
  /// Rows (frequency [Hz], amplitude of α [deg], of β [deg]) up to 3 Hz.
  std::vector<std::vector<double>> spectrum;
};

/// Residual vibration V(f) [%] of every shaper for one damping ratio.
struct SensitivityCurves {
  double damping_ratio = 0.0;        ///< ζ of the first design mode (0 without modes)
  std::vector<double> frequency_hz;  ///< 500 points from 0.05 to 2 Hz
  std::vector<std::vector<double>> vibration;  ///< per shaper, per frequency
  /// The simple-pendulum band sqrt(g / L) / 2 pi over the plotted cable lengths.
  double pendulum_lo_hz = 0.0, pendulum_hi_hz = 0.0;
  Bounds length;  ///< [m] the plotted cable lengths (plot_bounds of the "length" input)
};

/// Flights on an n x n grid over two of the inputs for every shaper, the
/// others held at `nominal`.
struct GridFlights {
  long n = 0;
  /// Indices into the inputs of the x and y axes, x < y: (mass, length) for two
  /// inputs, else the two with the largest Shapley effects (see `choice`).
  std::array<std::size_t, 2> axes{0, 1};
  Bounds x, y;  ///< plot_bounds of the axes' inputs
  /// Per input: the value it is held at off the axes: the flight scenario's
  /// own value (dynamics::scenario_parameter) if inside the input's support,
  /// else the input's mean.
  std::vector<double> nominal;
  std::vector<bool> nominal_from_scenario;  ///< per input: false = the mean
  /// Per input: the Shapley effects by PCE of the first shaper, summed over
  /// both outputs, that chose the axes (empty for two inputs).
  std::vector<double> influence;
  std::string choice;  ///< one sentence: which axes and why
  /// Per shaper: rows (x, y, R_α, R_β), y outer, x inner.
  std::vector<Eigen::MatrixXd> rows;
  /// Per shaper and output (R_α, R_β): min, max and even-weight mean over the grid.
  std::vector<std::array<double, 2>> min, max, mean;
  std::array<double, 2> overall_min{}, overall_max{};  ///< over every shaper
};

/// MC and PCE statistics of one shaper, with where each came from.
struct ShaperStatistics {
  Estimate mc, pce;
  std::string mc_note, pce_note;
  std::string mc_name = kMcName, pce_name = kPceName;  ///< as GivenStatistics
};

struct ReportData {
  /// Choices made for the inputs' number (the PCE's design), one sentence each.
  std::vector<std::string> choices;
  IdentificationData identification;
  SensitivityCurves sensitivity;
  std::vector<dynamics::FlightResult> nominal;  ///< per shaper, traced
  GridFlights grid;
  std::vector<ShaperStatistics> statistics;  ///< per shaper
  std::string message;  ///< the first failure (a flight, an estimate), empty if ok
  bool ok() const { return message.empty(); }
};

/// Progress of the report's batches: (stage, done, total).
using ReportProgress =
    std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

/// Everything the report shows for `shapers` flown in `flight` over `inputs`
/// (mass, length, then any other scenario parameters), the classic shapers
/// built from `modes`.
/// @throws std::invalid_argument as ReportDataOptions::validate, for no shapers,
/// for `given` neither empty nor one per shaper, or for inputs that do not
/// start with mass and length.
ReportData build_report_data(const dynamics::FlightScenario& flight,
                             const uq::JointDistribution& inputs,
                             const std::vector<shaping::Mode>& modes,
                             const std::vector<ReportShaper>& shapers,
                             const std::vector<GivenStatistics>& given,
                             const ReportDataOptions& options, const ReportProgress& progress = {});

/// Monte Carlo pick-freeze statistics of one shaper over `inputs`, Shapley
/// effects included: base size `samples` (N 2^d flights), one seed for every
/// shaper so that shapers are compared on the same draws. Failures are in the result.
/// @throws std::invalid_argument naming "samples" (< 2).
Estimate mc_statistics(const ShapedModel& model, const uq::JointDistribution& inputs,
                       const dynamics::Shaper& shaper, std::size_t samples, std::uint64_t seed,
                       uq::BatchOptions batch = {});

}  // namespace gsashape::design
