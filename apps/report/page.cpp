// The report's index.html and report.json.
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "apps/io.hpp"
#include "apps/report/sections.hpp"
#include "dynamics/shaper.hpp"

namespace gsashape::app::report {
namespace {

namespace fs = std::filesystem;

const char* kCss =
    R"(body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.7em;margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:1em 0 .3em;font-size:.9em}caption{text-align:left;font-weight:600;padding:.3em 0}
.note{font-weight:normal;color:#555;font-size:.92em}th,td{border:1px solid #ccc;padding:.25em .55em}
th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}
tbody tr:nth-child(even){background:#fafafa}figure{margin:1.2em 0}img{max-width:100%;border:1px solid #eee}
figcaption{color:#444;font-size:.9em}.files{font-size:.85em;color:#666;margin-top:0}
nav ul{columns:2}code{background:#f4f4f4;padding:0 .2em})";

std::string figure_html(const Figure& f) {
  std::ostringstream s;
  s << "<figure><img src=\"" << f.file << "\" alt=\"" << html_escape(f.caption) << "\"><figcaption>"
    << html_escape(f.caption);
  if (!f.data.empty()) {
    s << " Data:";
    for (const auto& d : f.data)
      s << " <a href=\"" << d << "\">" << fs::path(d).filename().string() << "</a>";
    const std::string gp = "gnuplot/" + fs::path(f.file).stem().string() + ".gp";
    s << "; script: <a href=\"" << gp << "\">" << fs::path(gp).filename().string() << "</a>";
  }
  s << "</figcaption></figure>\n";
  return s.str();
}

// The flights behind the statistics, in words, for more than two inputs,
// where the Monte Carlo's N 2^d and the PCE's design are worth saying.
std::string flights_text(const ReportInput& in, const ReportOptions& opt,
                         const design::ReportData& data) {
  const std::size_t d = in.inputs.dimension();
  const auto& first = data.statistics.front();
  std::string t = "Monte Carlo: base size N = " + std::to_string(opt.mc_samples) +
                  "; its Shapley effects need a block of flights for every subset of the " +
                  std::to_string(d) + " inputs, N 2^" + std::to_string(d) + " = " +
                  std::to_string(first.mc.flights) + " flights per shaper (" +
                  std::to_string(first.mc.flights * in.shapers.size()) +
                  " in all). PCE: " + first.pce_note + ", " + std::to_string(first.pce.flights) +
                  " flights per shaper.";
  for (const auto& c : data.choices) t += " Automatic choice: " + c + ".";
  return t;
}

nlohmann::json report_json(const ReportDir& out, const ReportInput& in, const ReportOptions& opt,
                           const design::ReportData& data, const nlohmann::json& statistics,
                           const HeatMaps& heat) {
  nlohmann::json jshapers = nlohmann::json::array();
  for (const auto& s : in.shapers) {
    jshapers.push_back({{"key", s.key}, {"label", s.label}, {"shaper", shaper_json(s.shaper)}});
  }
  nlohmann::json jtables = nlohmann::json::array();
  for (const auto& t : out.tables) jtables.push_back(t.json());
  nlohmann::json jmodes = nlohmann::json::array();
  for (const auto& m : in.modes.modes) {
    jmodes.push_back({{"frequency_hz", m.frequency_hz}, {"damping_ratio", m.damping_ratio}});
  }
  nlohmann::json jinputs = nlohmann::json::object();
  for (std::size_t k = 0; k < in.inputs.dimension(); ++k) {
    jinputs[in.inputs.names()[k]] = in.inputs.marginal(k).describe();
  }
  nlohmann::json jr = {{"title", opt.title},
                       {"inputs", jinputs},
                       {"input_order", in.inputs.names()},
                       {"heatmaps", heat.axes},
                       {"automatic_choices", data.choices},
                       {"modes", jmodes},
                       {"modes_source", in.modes.source},
                       {"shapers", jshapers},
                       {"statistics", statistics},
                       {"grid", heat.json},
                       {"tables", jtables},
                       {"options",
                        {{"grid", opt.grid},
                         {"mc_samples", opt.mc_samples},
                         {"mc_seed", opt.mc_seed},
                         {"pce_nodes", opt.pce_nodes},
                         {"trace_interval_s", opt.trace_interval}}}};
  // The first shaper's flights per part; every shaper's own are under
  // "statistics" (a design's given estimates may differ).
  const auto& first = data.statistics.front();
  jr["flights_per_shaper"] = {{"monte_carlo", first.mc.flights},
                              {"monte_carlo_source", first.mc_note},
                              {"pce", first.pce.flights},
                              {"pce_source", first.pce_note},
                              {"heatmap", opt.grid * opt.grid}};
  for (auto it = in.extra.begin(); it != in.extra.end(); ++it) jr[it.key()] = it.value();
  return jr;
}

// "payload mass m ~ U kg, cable length L ~ U m" and, for more inputs,
// ", KEY ~ DIST (nominal v)" for each of the others.
std::string inputs_text(const ReportInput& in, const design::ReportData& data) {
  std::string t = "payload mass m ~ " + html_escape(in.inputs.marginal(0).describe()) +
                  " kg, cable length L ~ " + html_escape(in.inputs.marginal(1).describe()) + " m";
  for (std::size_t k = 2; k < in.inputs.dimension(); ++k) {
    t += ", <code>" + html_escape(in.inputs.names()[k]) + "</code> ~ " +
         html_escape(in.inputs.marginal(k).describe()) + " (nominal " +
         fixed(data.grid.nominal[k]) + ", " +
         (data.grid.nominal_from_scenario[k] ? "the flight scenario's" : "its mean") + ")";
  }
  return t;
}

std::string index_html(const ReportDir& out, const ReportInput& in, const ReportOptions& opt,
                       const design::ReportData& data, const HeatMaps& heat) {
  const bool two = in.inputs.dimension() == 2;
  const std::string over =
      two ? std::string("(m, L)") : "the " + std::to_string(in.inputs.dimension()) + " inputs";
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
    << html_escape(opt.title) << "</title>\n<style>" << kCss << "</style></head><body>\n"
    << "<h1>" << html_escape(opt.title) << "</h1>\n<p>Uncertain inputs: " << inputs_text(in, data)
    << ". Flights of " << fixed(in.flight.options.duration, 1) << " s. Every number below is in <a "
    << "href=\"report.json\">report.json</a> and in the CSV files under <code>data/</code>.</p>\n"
    << in.lead_html << "<nav><h2>Contents</h2><ul>";
  const std::vector<std::pair<std::string, std::string>> sections = {
      {"lead", "Summary tables"},
      {"modes", "Swing modes"},
      {"shapers", "Shapers"},
      {"nominal", "Nominal flight"},
      {"statistics", "Statistics over " + over},
      {"heatmaps", heat.title},
      {"files", "Files"}};
  for (const auto& [anchor, name] : sections) {
    if (anchor == "lead" && in.lead_tables.empty()) continue;
    h << "<li><a href=\"#sec-" << anchor << "\">" << html_escape(name) << "</a></li>";
  }
  h << "</ul></nav>\n";
  if (!in.lead_tables.empty()) {
    h << "<h2 id=\"sec-lead\">Summary tables</h2>\n";
    for (const auto& t : in.lead_tables) h << t.html();
  }
  h << "<h2 id=\"sec-modes\">Swing modes</h2>\n"
    << out.table("modes").html() << figure_html(out.figure("figures/spectrum.png"))
    << "<h2 id=\"sec-shapers\">Shapers</h2>\n"
    << out.table("shapers").html() << figure_html(out.figure("figures/impulses.png"))
    << figure_html(out.figure("figures/sensitivity.png"))
    << "<h2 id=\"sec-nominal\">Nominal flight</h2>\n"
    << out.table("nominal").html() << figure_html(out.figure("figures/flight_path.png"))
    << figure_html(out.figure("figures/swing.png")) << "<h2 id=\"sec-statistics\">Statistics over "
    << html_escape(over) << "</h2>\n"
    << (two ? std::string() : "<p>" + html_escape(flights_text(in, opt, data)) + "</p>\n")
    << out.table("statistics").html() << figure_html(out.figure("figures/pce_vs_mc.png"))
    << out.table("indices").html() << figure_html(out.figure("figures/indices.png"))
    << "<h2 id=\"sec-heatmaps\">" << html_escape(heat.title) << "</h2>\n"
    << heat.html << out.table("heatmap_summary").html();
  for (const auto& f : heat.figures) h << figure_html(f);
  h << "<h2 id=\"sec-files\">Files</h2>\n<ul>\n<li><a href=\"report.json\">report.json</a></li>\n";
  for (const auto& t : out.tables) {
    h << "<li><a href=\"data/" << t.id << ".csv\">data/" << t.id << ".csv</a> — "
      << html_escape(t.title) << "</li>\n";
  }
  h << "</ul>\n<p class=\"files\">Figures drawn by gnuplot; each script is in "
       "<code>gnuplot/</code> and reruns from this directory.</p>\n</body></html>\n";
  return h.str();
}

}  // namespace

nlohmann::json write_page(const ReportDir& out, const ReportInput& in, const ReportOptions& opt,
                          const design::ReportData& data, const nlohmann::json& statistics,
                          const HeatMaps& heat) {
  for (const auto& t : out.tables) write_file_atomic(out.path("data/" + t.id + ".csv"), t.csv());
  nlohmann::json jr = report_json(out, in, opt, data, statistics, heat);
  write_file_atomic(out.path("report.json"), jr.dump(2) + "\n");
  write_file_atomic(out.path("index.html"), index_html(out, in, opt, data, heat));
  return jr;
}

}  // namespace gsashape::app::report
