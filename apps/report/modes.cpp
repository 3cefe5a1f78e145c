// Report section "Swing modes": the identification flight's spectrum with the
// identified peaks, and the identified and used modes.
#include <sstream>

#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"

namespace gsashape::app::report {

void modes_section(ReportDir& out, const ReportInput& in, const design::ReportData& data) {
  const auto& id = data.identification;
  out.write_csv("data/spectrum.csv", {"frequency_hz", "amplitude_alpha_deg", "amplitude_beta_deg"},
                id.spectrum);
  Table modes_table{"modes",
                    "Swing modes",
                    "Identified: peak of the Hann-windowed amplitude spectrum of the nominal "
                    "unshaped flight over t = " +
                        fixed(id.t_start, 2) + " to " + fixed(id.t_end, 2) +
                        " s; damping from the logarithmic decrement. Used: the modes the "
                        "classic shapers were built from (" +
                        in.modes.source + ").",
                    {"mode", "f [Hz]", "ζ", "source"},
                    {}};
  const std::vector<std::pair<std::string, const shaping::ModeEstimate*>> identified = {
      {"α", &id.modes.alpha}, {"β", &id.modes.beta}};
  for (const auto& [name, e] : identified) {
    modes_table.rows.push_back({Cell::str(name), e->ok ? Cell::num(e->mode.frequency_hz) : Cell{},
                                e->ok ? Cell::num(e->mode.damping_ratio) : Cell{},
                                Cell::str(e->ok ? "identified" : "failed: " + e->message)});
  }
  for (std::size_t k = 0; k < in.modes.modes.size(); ++k) {
    modes_table.rows.push_back(
        {Cell::str("used " + std::to_string(k + 1)), Cell::num(in.modes.modes[k].frequency_hz),
         Cell::num(in.modes.modes[k].damping_ratio), Cell::str(in.modes.source)});
  }
  out.tables.push_back(modes_table);

  std::ostringstream gp;
  gp << gp_preamble("figures/spectrum.png", 900, 420)
     << "set title 'Amplitude spectrum of the nominal unshaped swing, t = " << fixed(id.t_start, 1)
     << " to " << fixed(id.t_end, 1) << " s (Hann window)'\n"
     << "set xlabel 'frequency f [Hz]'\nset ylabel 'amplitude [deg]'\nset xrange [0:2.5]\n"
     << "set key top right\n";
  int tag = 1;
  for (const auto& [name, e] : identified) {
    if (!e->ok) continue;
    gp << "set arrow " << tag << " from " << e->mode.frequency_hz << ", graph 0 to "
       << e->mode.frequency_hz << ", graph 1 nohead dt 2 lc rgb '"
       << (tag == 1 ? "#0072B2" : "#D55E00") << "'\n"
       << "set label " << tag << " "
       << gp_quote(name + " peak " + fixed(e->mode.frequency_hz) + " Hz, ζ " +
                   fixed(e->mode.damping_ratio))
       << " at " << e->mode.frequency_hz << ", graph " << (tag == 1 ? 0.92 : 0.84)
       << " offset 0.5,0 tc rgb '" << (tag == 1 ? "#0072B2" : "#D55E00") << "'\n";
    ++tag;
  }
  gp << "plot 'data/spectrum.csv' using 1:2 with lines lw 2 lc rgb '#0072B2' title 'α(t)', "
        "'' using 1:3 with lines lw 2 lc rgb '#D55E00' dt 4 title 'β(t)'\n";
  out.draw("spectrum", gp.str(),
           {"figures/spectrum.png",
            "Amplitude spectrum of α and β of the nominal unshaped flight, with the "
            "identified peaks (dashed).",
            {"data/spectrum.csv"}});
}

}  // namespace gsashape::app::report
