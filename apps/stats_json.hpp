#pragma once
// The shared "outputs" block of every study's --json (mc, pce, design), so
// their results compare key by key:
//   "outputs": {"range_alpha_deg": {"mean": .., "std": .., "mean_ci": [lo, hi],
//                                   "std_ci": [lo, hi],
//                                   "sobol_first": {"mass": .., "length": ..},
//                                   "sobol_total": {...}, "shapley": {...},
//                                   "sobol_first_ci": {"mass": [lo, hi], ...}, ...},
//               "range_beta_deg": {...}}
// Absent estimates (no CI from a surrogate, no Shapley) are omitted, never faked.
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uq/sensitivity.hpp"

namespace gsashape::app {

/// One output's statistics with the names they are reported under. Quantiles
/// in JSON: "quantiles": {"0.05": {"value": .., "ci": [lo, hi]}, ...}.
struct OutputReport : uq::OutputStatistics {
  std::string name;                 ///< e.g. "range_alpha_deg"
  std::vector<std::string> inputs;  ///< e.g. {"mass", "length"}: the index vectors' order
};

/// Whether an output varies enough for its indices to mean something: a
/// variance above rounding of its mean, (64 eps |mean|)^2 (a fit of a constant
/// leaves coefficients of a few eps |mean|). Below it, Sobol indices and
/// Shapley effects are undefined (NaN, JSON null), in every command.
bool has_variance(double variance, double mean);

/// Reports from a Monte Carlo sensitivity result.
/// @throws std::invalid_argument if the name counts do not match the result.
std::vector<OutputReport> output_reports(const uq::SensitivityResult& result,
                                         const std::vector<std::string>& input_names,
                                         const std::vector<std::string>& output_names);

/// {"range_alpha_deg": {...}, ...}: the value of the "outputs" key.
nlohmann::json outputs_json(const std::vector<OutputReport>& reports);

/// An aligned text table of the same content, for the non-JSON mode.
/// `confidence` labels the intervals (e.g. 0.95 -> "95% CI").
void print_outputs(std::ostream& out, const std::vector<OutputReport>& reports, double confidence);
/// The same with the intervals' label given (e.g. "LOO band" for a surrogate's error band).
void print_outputs(std::ostream& out, const std::vector<OutputReport>& reports,
                   const std::string& interval_label);

}  // namespace gsashape::app
