#pragma once
// The HTML report behind `gsashape report` and `gsashape paper`. Its numbers
// come from design::build_report_data (shaping/design/report_data.hpp); this
// turns them into one self-contained directory:
//
//   DIR/index.html      inline CSS, relative links only, no network
//   DIR/report.json     every number in the report
//   DIR/data/*.csv      every table and every figure's data
//   DIR/figures/*.png   gnuplot (pngcairo)
//   DIR/gnuplot/*.gp    the scripts that drew them (rerun from DIR)
//
// One file per section under apps/report/ (modes, shapers, nominal,
// heatmaps, statistics, page), the tables in table.hpp, gnuplot in plot.hpp.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "apps/config_uq.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/report/table.hpp"
#include "shaping/design/estimator.hpp"
#include "shaping/design/report_data.hpp"
#include "uq/distribution.hpp"

namespace gsashape::app {

using design::GivenStatistics;
using design::ReportShaper;

struct ReportOptions : design::ReportDataOptions {
  std::string title = "gsashape report";
};

/// What the report shows.
struct ReportInput {
  dynamics::FlightScenario flight;  ///< the nominal flight (mission, plant, controller, options)
  uq::JointDistribution inputs;
  IdentifiedModes modes;  ///< the modes the classic shapers were built from
  std::vector<ReportShaper> shapers;
  std::vector<GivenStatistics> given;  ///< empty, or one per shaper
  /// Shown first (e.g. the paper's tables, a design's summary), and as CSV.
  std::vector<Table> lead_tables;
  std::string lead_html;  ///< an extra HTML paragraph under the title (already escaped)
  nlohmann::json extra = nlohmann::json::object();  ///< merged into report.json
};

/// What write_report computed, for the caller's own tables.
struct ReportResult {
  /// The report directory, built under a temporary name: add files to
  /// staged->path(), then staged->commit() swaps it in for DIR (the temporary
  /// tree is removed if it is never committed).
  std::shared_ptr<StagedDir> staged;
  nlohmann::json json;        ///< report.json
  std::vector<Table> tables;  ///< every table written (lead tables first)
  /// Per shaper, in input order.
  std::vector<design::Estimate> mc, pce;
};

/// Flies everything the report needs, draws the figures and writes them to a
/// staged DIR (ReportResult::staged; the caller commits it).
/// Progress on ctx.err when ctx.progress.
/// @throws UsageError for bad options or an unwritable DIR, ComputationError
/// when gnuplot is missing or a flight or an estimate fails.
ReportResult write_report(const Context& ctx, const ReportInput& input,
                          const ReportOptions& options, const std::string& dir);

/// Most heat-map points per input: grid^2 flights per shaper, 40,000 at 200
/// (minutes per shaper on 2 cores; the default is 15).
inline constexpr long kMaxReportGrid = 200;
/// Most PCE Gauss points per input of the report's statistics (nodes^d flights;
/// for more than two inputs a Sobol' regression design past 500, see
/// design::ReportDataOptions::pce_nodes).
inline constexpr long kMaxReportPceNodes = 64;

/// The library's check of the options, its message under the flags' names.
/// @throws UsageError.
void validate_report_options(const ReportOptions& options);

/// Returns `grid` if 2 <= grid <= kMaxReportGrid. @throws UsageError naming `field`.
long check_report_grid(const std::string& field, long grid);

/// design::mc_statistics with a progress line on ctx.err.
/// @throws UsageError for samples < 2, ComputationError if flights fail.
design::Estimate mc_statistics(const Context& ctx, const design::ShapedModel& model,
                               const uq::JointDistribution& inputs, const dynamics::Shaper& shaper,
                               const std::string& label, long samples, long seed,
                               unsigned threads = 0);

}  // namespace gsashape::app
