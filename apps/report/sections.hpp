#pragma once
// Internal to the report: the directory being written and one function per
// section, each adding its tables and figures.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/report/report.hpp"
#include "apps/report/table.hpp"
#include "shaping/design/report_data.hpp"

namespace gsashape::app::report {

/// A figure: the PNG, its caption (plain text) and the CSV files it was drawn from.
struct Figure {
  std::string file;               // figures/x.png
  std::string caption;
  std::vector<std::string> data;  // data/*.csv it was drawn from
};

/// The report directory with the tables and figures written so far.
struct ReportDir {
  std::string dir;
  std::vector<Table> tables;
  std::vector<Figure> figures;
  /// DIR/rel.
  std::string path(const std::string& rel) const;
  /// Writes DIR/rel as CSV. @throws UsageError if not writable.
  void write_csv(const std::string& rel, const std::vector<std::string>& columns,
                 const std::vector<std::vector<double>>& rows) const;
  /// Runs the gnuplot script (DIR/gnuplot/name.gp) that writes `png` and records the figure.
  void draw(const std::string& name, const std::string& script, Figure figure);
  const Table& table(const std::string& id) const;
  const Figure& figure(const std::string& file) const;
};

/// Figure colour of shaper i (colour-blind-safe Okabe-Ito, in order).
std::string colour(std::size_t i);
/// v with p decimals.
std::string fixed(double v, int p = 4);

/// An input's symbol in column headers and legends: "m" (mass), "L" (length),
/// else its config key (the two-input report's headers S_m, Sh_L, ... stay).
std::string input_symbol(const std::string& name);
/// An input as an axis label: "payload mass m [kg]", "cable length L [m]", else its key.
std::string input_axis_label(const std::string& name);
/// An input's CSV and JSON column: "mass_kg", "length_m", else its key.
std::string input_column(const std::string& name);

/// Swing modes: the identification spectrum and the modes table.
void modes_section(ReportDir& out, const ReportInput& in, const design::ReportData& data);
/// Shapers: impulses table and stems, sensitivity curves.
void shapers_section(ReportDir& out, const ReportInput& in, const design::ReportData& data);
/// Nominal flights: table, traces, flight path and swing figures.
void nominal_section(ReportDir& out, const ReportInput& in, const design::ReportData& data);

/// Heat maps over two inputs (m, L for two): the summary table, per-shaper
/// grids and figures.
struct HeatMaps {
  Table table;
  nlohmann::json json;  ///< report.json's "grid": per shaper, the grid's columns
  /// report.json's "heatmaps": the axes, why, and every input's held value.
  nlohmann::json axes;
  std::string title;  ///< the section's title: "Heat maps over (m, L)" for two inputs
  std::string html;   ///< a paragraph on the choice of axes (empty for two inputs)
  std::vector<Figure> figures;
};
HeatMaps heatmap_section(const ReportDir& out, const ReportInput& in,
                         const design::ReportData& data);

/// Statistics: MC and PCE tables, moments and indices figures; returns the
/// per-shaper JSON of report.json's "statistics".
nlohmann::json statistics_section(ReportDir& out, const ReportInput& in,
                                  const design::ReportData& data);

/// report.json (returned and written) and index.html.
nlohmann::json write_page(const ReportDir& out, const ReportInput& in, const ReportOptions& opt,
                          const design::ReportData& data, const nlohmann::json& statistics,
                          const HeatMaps& heat);

}  // namespace gsashape::app::report
