// Report section "Heat maps": the swing ranges of every shaper on a grid of
// flights over two inputs ((m, L) for two inputs, else the two most
// influential, the others held), one figure per shaper on a common colour scale.
#include <algorithm>
#include <sstream>

#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"
#include "dynamics/scenario.hpp"

namespace gsashape::app::report {
namespace {

// "(m, L)" for two inputs, else "(x, y)" by their names.
std::string axes_text(const ReportInput& in, const design::GridFlights& g) {
  const auto& names = in.inputs.names();
  if (names.size() == 2) return "(m, L)";
  return "(" + names[g.axes[0]] + ", " + names[g.axes[1]] + ")";
}

Figure heatmap_figure(const ReportDir& out, const ReportInput& in, const design::GridFlights& g,
                      std::size_t i) {
  const auto& sh = in.shapers[i];
  const auto& names = in.inputs.names();
  const bool two = names.size() == 2;
  const std::string& nx = names[g.axes[0]];
  const std::string& ny = names[g.axes[1]];
  const auto& mb = g.x;
  const auto& lb = g.y;
  const long n = g.n;
  // The circle marks the flight scenario's own values, where the classic
  // shapers were tuned (plant.payload_mass, plant.cable_length for two inputs).
  dynamics::FlightScenario scenario = in.flight;
  const double cx = dynamics::scenario_parameter(scenario, nx);
  const double cy = dynamics::scenario_parameter(scenario, ny);
  const std::string f = "data/grid_" + sh.key + ".csv";
  const std::string png = "figures/heatmap_" + sh.key + ".png";
  const std::string over = two ? std::string("payload mass and cable length") : nx + " and " + ny;
  std::ostringstream gp;
  gp << gp_preamble(png, 1100, 440) << "set multiplot layout 1,2 title "
     << gp_quote(sh.label + ": swing ranges over " + over + " (" + std::to_string(n) + "x" +
                 std::to_string(n) + " flights" +
                 (two ? std::string() : ", the other inputs at nominal") + ")")
     << " noenhanced\n"
     << (two ? std::string("set xlabel 'payload mass m [kg]'\nset ylabel 'cable length L [m]'\n")
             : "set xlabel " + gp_quote(input_axis_label(nx)) + " noenhanced\nset ylabel " +
                   gp_quote(input_axis_label(ny)) + " noenhanced\n")
     << "set xrange [" << mb.lo - 0.5 * (mb.hi - mb.lo) / (n - 1) << ":"
     << mb.hi + 0.5 * (mb.hi - mb.lo) / (n - 1) << "]\n"
     << "set yrange [" << lb.lo - 0.5 * (lb.hi - lb.lo) / (n - 1) << ":"
     << lb.hi + 0.5 * (lb.hi - lb.lo) / (n - 1) << "]\n"
     << "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21908d', 3 '#5dc963', 4 "
        "'#fde725')\nset logscale cb\nset cbtics (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, "
        "200)\nunset key\nset grid noxtics noytics\n"
     << "set label 1 at " << cx << "," << cy << " point pt 6 ps 2 lc rgb 'white' front\n";
  for (int o = 0; o < 2; ++o) {
    gp << "set title '" << output_label(o) << " [deg] (log colour scale, common to all shapers)'\n"
       << "set cblabel '" << output_label(o) << " [deg]'\n"
       << "set cbrange [" << std::max(g.overall_min[o], 1e-3) << ":" << g.overall_max[o] << "]\n"
       << "plot " << gp_quote(f) << " using 1:2:" << o + 3 << " with image\n";
  }
  gp << "unset multiplot\n";
  run_gnuplot(out.dir, "heatmap_" + sh.key, gp.str(), png);
  const std::string caption =
      two ? sh.label +
                ": R_α (left) and R_β (right) over (m, L); "
                "circle: the nominal m and L the classic shapers were tuned at."
          : sh.label + ": R_α (left) and R_β (right) over " + axes_text(in, g) +
                ", the other inputs at their nominal values; circle: the flight scenario's " + nx +
                " and " + ny + ", where the classic shapers were tuned.";
  return {png, caption, {f}};
}

}  // namespace

HeatMaps heatmap_section(const ReportDir& out, const ReportInput& in,
                         const design::ReportData& data) {
  const auto& g = data.grid;
  const auto& names = in.inputs.names();
  const bool two = names.size() == 2;
  const std::string& nx = names[g.axes[0]];
  const std::string& ny = names[g.axes[1]];
  const auto& mb = g.x;
  const auto& lb = g.y;
  const long n = g.n;
  const std::string span = two ? "m = " + fixed(mb.lo, 2) + " to " + fixed(mb.hi, 2) +
                                     " kg, L = " + fixed(lb.lo, 2) + " to " + fixed(lb.hi, 2) + " m"
                               : nx + " = " + fixed(mb.lo, 2) + " to " + fixed(mb.hi, 2) + ", " +
                                     ny + " = " + fixed(lb.lo, 2) + " to " + fixed(lb.hi, 2) +
                                     ", the other inputs at nominal";
  HeatMaps h{
      {"heatmap_summary",
       "Swing ranges over the " + axes_text(in, g) + " grid",
       std::to_string(n) + " x " + std::to_string(n) + " flights per shaper, " + span +
           " (grid, not a sample: "
           "the mean here weights the grid evenly).",
       {"shaper", "min R_α", "max R_α", "grid mean R_α", "min R_β", "max R_β", "grid mean R_β"},
       {}},
      nlohmann::json::object(),
      nlohmann::json::object(),
      "Heat maps over " + axes_text(in, g),
      {},
      {}};
  const std::string colx = input_column(nx), coly = input_column(ny);
  for (std::size_t i = 0; i < in.shapers.size(); ++i) {
    const Eigen::MatrixXd& m = g.rows.at(i);
    std::vector<std::vector<double>> rows;
    nlohmann::json cols[4] = {nlohmann::json::array(), nlohmann::json::array(),
                              nlohmann::json::array(), nlohmann::json::array()};
    for (Eigen::Index k = 0; k < m.rows(); ++k) {
      rows.push_back({m(k, 0), m(k, 1), m(k, 2), m(k, 3)});
      for (int c = 0; c < 4; ++c) cols[c].push_back(m(k, c));
    }
    out.write_csv("data/grid_" + in.shapers[i].key + ".csv",
                  {colx, coly, "range_alpha_deg", "range_beta_deg"}, rows);
    h.json[in.shapers[i].key] = {{colx, cols[0]},
                                 {coly, cols[1]},
                                 {"range_alpha_deg", cols[2]},
                                 {"range_beta_deg", cols[3]}};
    h.table.rows.push_back({Cell::str(in.shapers[i].label), Cell::num(g.min[i][0], 3),
                            Cell::num(g.max[i][0], 3), Cell::num(g.mean[i][0], 3),
                            Cell::num(g.min[i][1], 3), Cell::num(g.max[i][1], 3),
                            Cell::num(g.mean[i][1], 3)});
  }
  // What the axes are, why, and where the other inputs are held.
  nlohmann::json nominal = nlohmann::json::object();
  std::string held;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const bool axis = k == g.axes[0] || k == g.axes[1];
    const char* from =
        g.nominal_from_scenario[k] ? "flight scenario" : "mean (the scenario's value is outside)";
    nominal[names[k]] = {{"value", g.nominal[k]}, {"source", from}, {"axis", axis}};
    if (!axis) {
      held +=
          (held.empty() ? "" : ", ") + names[k] + " = " + fixed(g.nominal[k]) + " (" + from + ")";
    }
  }
  h.axes = {{"axes", nlohmann::json::array({nx, ny})}, {"choice", g.choice}, {"nominal", nominal}};
  if (!g.influence.empty()) {
    nlohmann::json inf = nlohmann::json::object();
    for (std::size_t k = 0; k < names.size(); ++k) inf[names[k]] = g.influence[k];
    h.axes["shapley_sum_pce"] = inf;
  }
  if (!two) {
    h.html = "<p>Axes: " + html_escape(g.choice) + " Held: " + html_escape(held) + ".</p>\n";
  }
  for (std::size_t i = 0; i < in.shapers.size(); ++i) {
    h.figures.push_back(heatmap_figure(out, in, g, i));
  }
  return h;
}

}  // namespace gsashape::app::report
