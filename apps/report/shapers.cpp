// Report section "Shapers": the impulses of every shaper (table and stems)
// and their sensitivity curves V(f).
#include <algorithm>
#include <sstream>

#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"
#include "dynamics/shaper.hpp"

namespace gsashape::app::report {
namespace {

void impulses_figure(ReportDir& out, const std::vector<ReportShaper>& shapers,
                     double max_duration) {
  const std::size_t ns = shapers.size();
  const int cols = ns > 1 ? 2 : 1;
  const int rows = static_cast<int>((ns + cols - 1) / cols);
  std::ostringstream gp;
  gp << gp_preamble("figures/impulses.png", 1000, 230 * rows) << "set multiplot layout " << rows
     << "," << cols << " title 'Impulse sequences (stems: amplitude A_i at time T_i)'\n"
     << "set xlabel 'T [s]'\nset ylabel 'A'\nset xrange [-0.1:" << max_duration + 0.2
     << "]\nset yrange [0:*]\nunset key\n";
  std::vector<std::string> data;
  for (std::size_t i = 0; i < ns; ++i) {
    const std::string f = "data/shaper_" + shapers[i].key + ".csv";
    data.push_back(f);
    gp << "set title " << gp_quote(shapers[i].label + ": " + shaper_summary(shapers[i].shaper))
       << " noenhanced\n"
       << "plot " << gp_quote(f) << " using 1:2 with impulses lw 3 lc rgb '" << colour(i)
       << "', '' using 1:2 with points pt 7 ps 0.8 lc rgb '" << colour(i) << "'\n";
  }
  gp << "unset multiplot\n";
  out.draw("impulses", gp.str(), {"figures/impulses.png", "Impulse stems of every shaper.", data});
}

void sensitivity_figure(ReportDir& out, const ReportInput& in, const design::ReportData& data) {
  const auto& c = data.sensitivity;
  const auto& shapers = in.shapers;
  const std::size_t ns = shapers.size();
  std::vector<std::vector<double>> rows(c.frequency_hz.size());
  std::vector<std::string> cols{"frequency_hz"};
  for (std::size_t i = 0; i < ns; ++i) cols.push_back("vibration_pct_" + shapers[i].key);
  for (std::size_t p = 0; p < rows.size(); ++p) {
    rows[p].push_back(c.frequency_hz[p]);
    for (std::size_t i = 0; i < ns; ++i) rows[p].push_back(c.vibration[i][p]);
  }
  out.write_csv("data/sensitivity.csv", cols, rows);
  const auto& lb = data.sensitivity.length;
  std::ostringstream gp;
  gp << gp_preamble("figures/sensitivity.png", 1000, 460)
     << "set title 'Residual vibration V(f) of a mode with ζ = " << fixed(c.damping_ratio)
     << "; shaded: simple-pendulum √(g/L)/2π over L = " << fixed(lb.lo, 2) << " to "
     << fixed(lb.hi, 2) << " m'\n"
     << "set xlabel 'mode frequency f [Hz]'\nset ylabel 'residual vibration V [%]'\n"
     << "set xrange [" << c.frequency_hz.front() << ":" << c.frequency_hz.back()
     << "]\nset yrange [0:105]\n"
     << "set object 1 rect from " << c.pendulum_lo_hz << ", graph 0 to " << c.pendulum_hi_hz
     << ", graph 1 fc rgb '#eeeeee' fs solid 1.0 noborder behind\n"
     << "set key outside right\n";
  for (std::size_t k = 0; k < in.modes.modes.size(); ++k) {
    gp << "set arrow " << k + 1 << " from " << in.modes.modes[k].frequency_hz << ", graph 0 to "
       << in.modes.modes[k].frequency_hz << ", graph 1 nohead dt 3 lc rgb '#888888'\n";
  }
  gp << "plot ";
  for (std::size_t i = 0; i < ns; ++i) {
    gp << (i ? ", " : "") << "'data/sensitivity.csv' using 1:" << i + 2
       << " with lines lw 2 lc rgb '" << colour(i) << "' title " << gp_quote(shapers[i].label);
  }
  gp << "\n";
  out.draw("sensitivity", gp.str(),
           {"figures/sensitivity.png",
            "Sensitivity curves V(f): residual vibration after the last impulse of a "
            "mode of frequency f (ζ of the first design mode), relative to the "
            "unshaped command. Dotted: the design modes.",
            {"data/sensitivity.csv"}});
}

}  // namespace

void shapers_section(ReportDir& out, const ReportInput& in, const design::ReportData& data) {
  const auto& shapers = in.shapers;
  Table shaper_table{"shapers",
                     "Shapers",
                     "Impulse times T_i [s] and amplitudes A_i.",
                     {"shaper", "impulses", "duration [s]", "T [s]", "A"},
                     {}};
  double max_duration = 0.0;
  for (const auto& sh : shapers) {
    const dynamics::Shaper& s = sh.shaper;
    std::vector<std::vector<double>> rows;
    std::ostringstream ts, as;
    for (std::size_t k = 0; k < s.size(); ++k) {
      rows.push_back({s.times()[k], s.amplitudes()[k]});
      ts << (k ? " " : "") << fixed(s.times()[k]);
      as << (k ? " " : "") << fixed(s.amplitudes()[k]);
    }
    out.write_csv("data/shaper_" + sh.key + ".csv", {"time_s", "amplitude"}, rows);
    shaper_table.rows.push_back({Cell::str(sh.label), Cell::num(static_cast<double>(s.size()), 0),
                                 Cell::num(s.duration()), Cell::str(ts.str()),
                                 Cell::str(as.str())});
    max_duration = std::max(max_duration, s.duration());
  }
  out.tables.push_back(shaper_table);
  impulses_figure(out, shapers, max_duration);
  sensitivity_figure(out, in, data);
}

}  // namespace gsashape::app::report
