// Report section "Nominal flight": every shaper flown at the nominal payload,
// its table, the traces, the flight path and the swing angles.
#include <sstream>

#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"

namespace gsashape::app::report {
namespace {

void flight_path_figure(ReportDir& out, const std::vector<ReportShaper>& shapers,
                        const std::vector<std::string>& traces) {
  std::ostringstream gp;
  gp << gp_preamble("figures/flight_path.png", 1100, 480)
     << "set multiplot layout 1,2 title 'UAV flight path, nominal payload'\n"
     << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]' rotate parallel\n"
     << "set view 62,35\nset ticslevel 0\nset key top left\n"
     << "set title '3-D path'\nsplot ";
  for (std::size_t i = 0; i < shapers.size(); ++i) {
    gp << (i ? ", " : "") << gp_quote(traces[i]) << " using 2:3:4 with lines lw 2 lc rgb '"
       << colour(i) << "' title " << gp_quote(shapers[i].label);
  }
  gp << "\nset xlabel 't [s]'\nset ylabel 'altitude z [m]'\nset key bottom right\n"
     << "set title 'altitude'\nplot ";
  for (std::size_t i = 0; i < shapers.size(); ++i) {
    gp << (i ? ", " : "") << gp_quote(traces[i]) << " using 1:4 with lines lw 2 lc rgb '"
       << colour(i) << "' title " << gp_quote(shapers[i].label);
  }
  gp << "\nunset multiplot\n";
  out.draw("flight_path", gp.str(),
           {"figures/flight_path.png",
            "The UAV's path for each shaper: in 3-D (left) and its altitude over time "
            "(right). Step from (0, 0, 0) to the target.",
            traces});
}

void swing_figure(ReportDir& out, const ReportInput& in, const Table& nominal,
                  const std::vector<std::string>& traces) {
  const auto& shapers = in.shapers;
  const std::size_t ns = shapers.size();
  std::ostringstream gp;
  gp << gp_preamble("figures/swing.png", 1000, 210 * static_cast<int>(ns) + 40)
     << "set multiplot layout " << ns << ",1 title 'Swing angles of the nominal flight'\n"
     << "set xlabel 't [s]'\nset ylabel 'angle [deg]'\nset key outside right\n"
     << "set xrange [0:" << in.flight.options.duration << "]\n";
  for (std::size_t i = 0; i < ns; ++i) {
    gp << "set title "
       << gp_quote(shapers[i].label + ": R_α = " + nominal.rows[i][1].format() +
                   "°, R_β = " + nominal.rows[i][2].format() + "°")
       << "\nplot " << gp_quote(traces[i])
       << " using 1:5 with lines lw 2 lc rgb '#0072B2' title 'α', '' using 1:6 with lines lw 2 "
          "lc rgb '#D55E00' dt 4 title 'β'\n";
  }
  gp << "unset multiplot\n";
  out.draw("swing", gp.str(),
           {"figures/swing.png", "α(t) and β(t) of the nominal flight for each shaper.", traces});
}

}  // namespace

void nominal_section(ReportDir& out, const ReportInput& in, const design::ReportData& data) {
  Table nominal_table{"nominal",
                      "Nominal flight",
                      "m = " + fixed(in.flight.plant.payload_mass, 2) +
                          " kg, L = " + fixed(in.flight.plant.cable_length, 2) + " m, " +
                          fixed(in.flight.options.duration, 1) +
                          " s; residual: range after the last impulse [deg].",
                      {"shaper", "R_α [deg]", "R_β [deg]", "residual α [deg]", "residual β [deg]",
                       "final position error [m]"},
                      {}};
  std::vector<std::string> traces;
  for (std::size_t i = 0; i < in.shapers.size(); ++i) {
    const auto& r = data.nominal.at(i);
    std::vector<std::vector<double>> rows;
    for (std::size_t k = 0; k < r.trace.size(); ++k) {
      rows.push_back({r.trace.t[k], r.trace.x[k], r.trace.y[k], r.trace.z[k],
                      r.trace.alpha_deg[k], r.trace.beta_deg[k]});
    }
    const std::string file = "data/trace_" + in.shapers[i].key + ".csv";
    out.write_csv(file, {"t_s", "x_m", "y_m", "z_m", "alpha_deg", "beta_deg"}, rows);
    traces.push_back(file);
    nominal_table.rows.push_back({Cell::str(in.shapers[i].label), Cell::num(r.range_alpha_deg),
                                  Cell::num(r.range_beta_deg), Cell::num(r.residual_alpha_deg),
                                  Cell::num(r.residual_beta_deg),
                                  Cell::num(r.final_position_error, 5)});
  }
  out.tables.push_back(nominal_table);
  flight_path_figure(out, in.shapers, traces);
  swing_figure(out, in, nominal_table, traces);
}

}  // namespace gsashape::app::report
