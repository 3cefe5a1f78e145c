// Report section "Heat maps over (m, L)": the swing ranges of every shaper on
// a grid of flights, one figure per shaper on a common colour scale.
#include <algorithm>
#include <sstream>

#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"

namespace gsashape::app::report {
namespace {

Figure heatmap_figure(const ReportDir& out, const ReportInput& in, const design::GridFlights& g,
                      std::size_t i) {
  const auto& sh = in.shapers[i];
  const auto& mb = g.mass;
  const auto& lb = g.length;
  const long n = g.n;
  const std::string f = "data/grid_" + sh.key + ".csv";
  const std::string png = "figures/heatmap_" + sh.key + ".png";
  std::ostringstream gp;
  gp << gp_preamble(png, 1100, 440) << "set multiplot layout 1,2 title "
     << gp_quote(sh.label + ": swing ranges over payload mass and cable length (" +
                 std::to_string(n) + "x" + std::to_string(n) + " flights)")
     << " noenhanced\n"
     << "set xlabel 'payload mass m [kg]'\nset ylabel 'cable length L [m]'\n"
     << "set xrange [" << mb.lo - 0.5 * (mb.hi - mb.lo) / (n - 1) << ":"
     << mb.hi + 0.5 * (mb.hi - mb.lo) / (n - 1) << "]\n"
     << "set yrange [" << lb.lo - 0.5 * (lb.hi - lb.lo) / (n - 1) << ":"
     << lb.hi + 0.5 * (lb.hi - lb.lo) / (n - 1) << "]\n"
     << "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21908d', 3 '#5dc963', 4 "
        "'#fde725')\nset logscale cb\nset cbtics (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, "
        "200)\nunset key\nset grid noxtics noytics\n"
     << "set label 1 at " << in.flight.plant.payload_mass << "," << in.flight.plant.cable_length
     << " point pt 6 ps 2 lc rgb 'white' front\n";
  for (int o = 0; o < 2; ++o) {
    gp << "set title '" << output_label(o) << " [deg] (log colour scale, common to all shapers)'\n"
       << "set cblabel '" << output_label(o) << " [deg]'\n"
       << "set cbrange [" << std::max(g.overall_min[o], 1e-3) << ":" << g.overall_max[o] << "]\n"
       << "plot " << gp_quote(f) << " using 1:2:" << o + 3 << " with image\n";
  }
  gp << "unset multiplot\n";
  run_gnuplot(out.dir, "heatmap_" + sh.key, gp.str(), png);
  return {png,
          sh.label +
              ": R_α (left) and R_β (right) over (m, L); "
              "circle: the nominal m and L the classic shapers were tuned at.",
          {f}};
}

}  // namespace

HeatMaps heatmap_section(const ReportDir& out, const ReportInput& in,
                         const design::ReportData& data) {
  const auto& g = data.grid;
  const auto& mb = g.mass;
  const auto& lb = g.length;
  const long n = g.n;
  HeatMaps h{{"heatmap_summary",
              "Swing ranges over the (m, L) grid",
              std::to_string(n) + " x " + std::to_string(n) +
                  " flights per shaper, m = " + fixed(mb.lo, 2) + " to " + fixed(mb.hi, 2) +
                  " kg, L = " + fixed(lb.lo, 2) + " to " + fixed(lb.hi, 2) +
                  " m (grid, not a sample: "
                  "the mean here weights the grid evenly).",
              {"shaper", "min R_α", "max R_α", "grid mean R_α", "min R_β", "max R_β",
               "grid mean R_β"},
              {}},
             nlohmann::json::object(),
             {}};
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
                  {"mass_kg", "length_m", "range_alpha_deg", "range_beta_deg"}, rows);
    h.json[in.shapers[i].key] = {{"mass_kg", cols[0]},
                                 {"length_m", cols[1]},
                                 {"range_alpha_deg", cols[2]},
                                 {"range_beta_deg", cols[3]}};
    h.table.rows.push_back({Cell::str(in.shapers[i].label), Cell::num(g.min[i][0], 3),
                            Cell::num(g.max[i][0], 3), Cell::num(g.mean[i][0], 3),
                            Cell::num(g.min[i][1], 3), Cell::num(g.max[i][1], 3),
                            Cell::num(g.mean[i][1], 3)});
  }
  for (std::size_t i = 0; i < in.shapers.size(); ++i) {
    h.figures.push_back(heatmap_figure(out, in, g, i));
  }
  return h;
}

}  // namespace gsashape::app::report
