#pragma once
// The HTML report behind `gsashape report` and `gsashape paper`: figure data
// from flights (nominal traces, the identification spectrum, heat maps of the
// swing ranges over (m, L)), statistics of every shaper by Monte Carlo and by
// PCE, and one self-contained directory:
//
//   DIR/index.html      inline CSS, relative links only, no network
//   DIR/report.json     every number in the report
//   DIR/data/*.csv      every table and every figure's data
//   DIR/figures/*.png   gnuplot (pngcairo)
//   DIR/gnuplot/*.gp    the scripts that drew them (rerun from DIR)
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "apps/config_uq.hpp"
#include "apps/config_flight.hpp"
#include "apps/modes.hpp"
#include "shaping/design/estimator.hpp"
#include "uq/distribution.hpp"

namespace gsashape::app {

/// One table cell: a number printed with `precision` decimals, or text.
/// A missing number is text "-" (never a fake value).
struct Cell {
  std::optional<double> number;
  std::string text;
  int precision = 4;
  static Cell num(double v, int precision = 4);
  static Cell str(std::string s);
  std::string format() const;
};

/// A table of the report, also written as DIR/data/<id>.csv.
struct Table {
  std::string id;     ///< file stem, e.g. "table_III"
  std::string title;  ///< e.g. "Table III: ..."
  std::string note;   ///< a sentence under the title (source, seeds, units)
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
  /// Aligned plain text with the title and note.
  std::string text() const;
  /// CSV: header row, numbers at full precision, text quoted when needed.
  std::string csv() const;
  /// An HTML <table> with the title as caption (numbers right-aligned).
  std::string html() const;
  /// {"id", "title", "note", "columns", "rows"} (numbers as numbers, text as strings).
  nlohmann::json json() const;
};

/// A shaper shown in the report. key: file-name safe ("none", "robust", "gsa").
struct ReportShaper {
  std::string key, label;
  dynamics::ImpulseSequence shaper;  ///< empty = unshaped
};

/// Statistics already computed elsewhere (e.g. by a design run); missing ones
/// the report computes itself.
struct GivenStatistics {
  std::optional<design::Estimate> mc, pce;
  std::string mc_note, pce_note;  ///< where they came from (seed, flights)
};

struct ReportOptions {
  std::string title = "gsashape report";
  long grid = 15;         ///< heat map points per input (grid x grid flights per shaper)
  long mc_samples = 500;  ///< MC base N (4N flights) for shapers without given MC
  long mc_seed = static_cast<long>(kDefaultMcSeed);  ///< one seed for every shaper (common numbers)
  long pce_nodes = 10;                               ///< PCE Gauss points per input
  double trace_interval = 0.02;                      ///< [s] sampling of the nominal traces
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
  nlohmann::json json;        ///< report.json
  std::vector<Table> tables;  ///< every table written (lead tables first)
  /// Per shaper, in input order.
  std::vector<design::Estimate> mc, pce;
};

/// Flies everything the report needs, draws the figures and writes DIR.
/// Progress on ctx.err when ctx.progress.
/// @throws UsageError for bad options or an unwritable DIR, ComputationError
/// when gnuplot is missing or a flight or an estimate fails.
ReportResult write_report(const Context& ctx, const ReportInput& input,
                          const ReportOptions& options, const std::string& dir);

/// Monte Carlo pick-freeze statistics of one shaper over `inputs`: base size
/// `samples` (4N flights for mass and length), one seed for every shaper so
/// that shapers are compared on the same draws. Progress line on ctx.err.
/// @throws UsageError for samples < 2, ComputationError if flights fail.
design::Estimate mc_statistics(const Context& ctx, const design::ShapedModel& model,
                                const uq::JointDistribution& inputs,
                                const dynamics::ImpulseSequence& shaper, const std::string& label,
                                long samples, long seed);

/// "range_alpha_deg" -> "R_α" style labels.
std::string output_label(std::size_t output);

/// The identity of a shaper row: "4 impulses, 1.7803 s".
std::string shaper_summary(const dynamics::ImpulseSequence& s);

/// HTML-escapes text (&, <, >, ").
std::string html_escape(const std::string& text);

}  // namespace gsashape::app
