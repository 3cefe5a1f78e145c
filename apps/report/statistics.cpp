// Report section "Statistics": mean, standard deviation, Sobol indices and
// Shapley effects of every shaper over every input, by Monte Carlo and by PCE.
#include <algorithm>
#include <iterator>
#include <limits>
#include <sstream>
#include <tuple>

#include "apps/design_run.hpp"
#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"

namespace gsashape::app::report {
namespace {

// Drawn as a gap: every design estimator gives its moments a band.
const uq::Interval kNoInterval{std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::quiet_NaN()};

using design::ShaperStatistics;

Table statistics_table(const std::vector<ReportShaper>& shapers,
                       const std::vector<ShaperStatistics>& stats) {
  Table t{"statistics",
          "Mean and standard deviation of the swing ranges [deg]",
          "Monte Carlo: pick-freeze design, ± = half width of the 95 % confidence "
          "interval of the mean. PCE: ± = the surrogate's own error band (from its "
          "leave-one-out error). A quadrature (a design's check or estimator): ± = its "
          "error estimate from the coarser rule.",
          {"shaper", "estimator", "flights", "μ(R_α)", "± μ(R_α)", "σ(R_α)", "μ(R_β)", "± μ(R_β)",
           "σ(R_β)", "source"},
          {}};
  for (std::size_t i = 0; i < shapers.size(); ++i) {
    const std::tuple<const std::string&, const design::Estimate*, const std::string&> both[] = {
        {stats[i].mc_name, &stats[i].mc, stats[i].mc_note},
        {stats[i].pce_name, &stats[i].pce, stats[i].pce_note}};
    for (const auto& [name, e, source] : both) {
      const auto& a = e->outputs.at(0);
      const auto& b = e->outputs.at(1);
      t.rows.push_back({Cell::str(shapers[i].label), Cell::str(name),
                        Cell::num(static_cast<double>(e->flights), 0), Cell::num(a.mean),
                        Cell::num(uq::half_width(a.mean_ci)), Cell::num(a.std), Cell::num(b.mean),
                        Cell::num(uq::half_width(b.mean_ci)), Cell::num(b.std), Cell::str(source)});
    }
  }
  return t;
}

// The index of input k, or an empty cell if the estimate has none (a given
// estimate of fewer inputs).
Cell index_cell(const std::vector<double>& v, std::size_t k) {
  return k < v.size() ? Cell::num(v[k]) : Cell{};
}

double index_value(const std::vector<double>& v, std::size_t k) {
  return k < v.size() ? v[k] : std::numeric_limits<double>::quiet_NaN();
}

Table index_table(const std::vector<ReportShaper>& shapers,
                  const std::vector<ShaperStatistics>& stats,
                  const std::vector<std::string>& inputs) {
  std::string note =
      "S: first-order Sobol index, ST: total Sobol index, Sh: Shapley effect; m: "
      "payload mass, L: cable length";
  note += inputs.size() > 2 ? ", the others by their keys." : ".";
  std::vector<std::string> columns{"shaper", "estimator", "output"};
  for (const char* kind : {"S_", "ST_", "Sh_"}) {
    for (const auto& name : inputs) columns.push_back(kind + input_symbol(name));
  }
  Table t{"indices", "Sobol indices and Shapley effects of the swing ranges", note, columns, {}};
  for (std::size_t i = 0; i < shapers.size(); ++i) {
    const std::pair<const std::string&, const design::Estimate*> both[] = {
        {stats[i].mc_name, &stats[i].mc}, {stats[i].pce_name, &stats[i].pce}};
    for (const auto& [name, e] : both) {
      for (std::size_t o = 0; o < 2; ++o) {
        const auto& s = e->outputs[o];
        std::vector<Cell> row{Cell::str(shapers[i].label), Cell::str(name),
                              Cell::str(output_label(o))};
        for (const auto* v : {&s.sobol_first, &s.sobol_total, &s.shapley}) {
          for (std::size_t k = 0; k < inputs.size(); ++k) row.push_back(index_cell(*v, k));
        }
        t.rows.push_back(std::move(row));
      }
    }
  }
  return t;
}

// data/moments.csv: per shaper, for R_α then R_β: mean and std (value, lo, hi) by MC and PCE.
void write_moments(const ReportDir& out, const std::vector<ShaperStatistics>& stats) {
  std::vector<std::string> cols{"shaper_index"};
  std::vector<std::vector<double>> rows;
  for (const char* o : {"alpha", "beta"}) {
    for (const char* m : {"mean", "std"}) {
      for (const char* e : {"mc", "pce"}) {
        const std::string c = std::string(e) + "_" + m + "_" + o;
        cols.insert(cols.end(), {c, c + "_lo", c + "_hi"});
      }
    }
  }
  for (std::size_t i = 0; i < stats.size(); ++i) {
    std::vector<double> r{static_cast<double>(i)};
    for (std::size_t o = 0; o < 2; ++o) {
      const auto& mc = stats[i].mc.outputs[o];
      const auto& pce = stats[i].pce.outputs[o];
      const uq::Interval mm = mc.mean_ci.value_or(kNoInterval), ms = mc.std_ci.value_or(kNoInterval);
      const uq::Interval pm = pce.mean_ci.value_or(kNoInterval), ps = pce.std_ci.value_or(kNoInterval);
      r.insert(r.end(), {mc.mean, mm.lo, mm.hi, pce.mean, pm.lo, pm.hi, mc.std, ms.lo, ms.hi, pce.std,
                         ps.lo, ps.hi});
    }
    rows.push_back(std::move(r));
  }
  out.write_csv("data/moments.csv", cols, rows);
}

// data/indices_{alpha,beta}.csv: per shaper, per input: S, ST, Sh by MC and Sh by PCE.
void write_indices(const ReportDir& out, const std::vector<ShaperStatistics>& stats,
                   const std::vector<std::string>& inputs) {
  std::vector<std::string> cols{"shaper_index"};
  for (const auto& name : inputs) {
    const std::string x = input_symbol(name);
    cols.insert(cols.end(), {"S_" + x, "ST_" + x, "Sh_" + x, "Sh_" + x + "_pce"});
  }
  for (std::size_t o = 0; o < 2; ++o) {
    std::vector<std::vector<double>> rows;
    for (std::size_t i = 0; i < stats.size(); ++i) {
      const auto& s = stats[i].mc.outputs[o];
      const auto& p = stats[i].pce.outputs[o];
      std::vector<double> r{static_cast<double>(i)};
      for (std::size_t k = 0; k < inputs.size(); ++k) {
        r.insert(r.end(), {index_value(s.sobol_first, k), index_value(s.sobol_total, k),
                           index_value(s.shapley, k), index_value(p.shapley, k)});
      }
      rows.push_back(std::move(r));
    }
    out.write_csv(o == 0 ? "data/indices_alpha.csv" : "data/indices_beta.csv", cols, rows);
  }
}

std::string xtics(const std::vector<ReportShaper>& shapers) {
  std::string x = "set xtics (";
  for (std::size_t i = 0; i < shapers.size(); ++i) {
    x += (i ? ", " : "") + gp_quote(shapers[i].label) + " " + std::to_string(i);
  }
  return x + ") noenhanced rotate by -20\n";
}

// `mixed`: some shaper's statistics come from other estimators (a design's
// quadrature check and estimator), so the legend says so.
void moments_figure(ReportDir& out, const std::vector<ReportShaper>& shapers, bool mixed) {
  const char* reference = mixed ? "Monte Carlo; a GSA design: its check" : "Monte Carlo";
  const char* surrogate = mixed ? "PCE; a GSA design: its estimator" : "PCE";
  std::ostringstream gp;
  gp << gp_preamble("figures/pce_vs_mc.png", 1100, 760)
     << "set multiplot layout 2,2 title '"
     << (mixed ? "Reference against surrogate: mean and standard deviation of the swing ranges "
                 "(error bars: 95 % CI for MC, error estimates for PCE and quadrature)"
               : "PCE against Monte Carlo: mean and standard deviation of the swing ranges "
                 "(error bars: 95 % CI for MC, the surrogate error band for PCE)")
     << "'\n"
     << xtics(shapers) << "set xrange [-0.6:" << shapers.size() - 0.4 << "]\nset yrange [0:*]\n"
     << "set boxwidth 0.36\nset style fill solid 0.75 noborder\nset key top right\n";
  const char* names[4] = {"μ(R_α) [deg]", "σ(R_α) [deg]", "μ(R_β) [deg]", "σ(R_β) [deg]"};
  for (int q = 0; q < 4; ++q) {
    const int c = 2 + 6 * q;  // mc value column (1-based)
    gp << "set title '" << names[q] << "'\nset ylabel '" << names[q] << "'\n"
       << "plot 'data/moments.csv' using ($1-0.19):" << c
       << " with boxes lc rgb '#56B4E9' title '" << reference << "', '' using ($1-0.19):" << c
       << ":"
       << c + 1 << ":" << c + 2 << " with yerrorbars lc rgb '#000000' pt 0 notitle, "
       << "'' using ($1+0.19):" << c + 3 << " with boxes lc rgb '#E69F00' title '" << surrogate
       << "', "
       << "'' using ($1+0.19):" << c + 3 << ":" << c + 4 << ":" << c + 5
       << " with yerrorbars lc rgb '#000000' pt 0 notitle\n";
  }
  gp << "unset multiplot\n";
  out.draw("pce_vs_mc", gp.str(),
           {"figures/pce_vs_mc.png",
            "Mean and standard deviation of R_α and R_β by Monte Carlo and by the "
            "PCE surrogate, for every shaper.",
            {"data/moments.csv"}});
}

// Four bars per input (S, ST, Sh by MC, Sh by PCE hatched) in 0.8 of each
// shaper's slot: 0.1 wide for two inputs.
void indices_figure(ReportDir& out, const std::vector<ReportShaper>& shapers,
                    const std::vector<std::string>& inputs) {
  const std::size_t bars = 4 * inputs.size();
  const double width = 0.8 / static_cast<double>(bars);
  std::ostringstream gp;
  gp << gp_preamble("figures/indices.png", 1200, 780)
     << "set multiplot layout 2,1 title 'Sensitivity indices of the swing ranges (bars: Monte "
        "Carlo; hatched: Shapley effect by the PCE)'\n"
     << xtics(shapers) << "set xrange [-0.6:" << shapers.size() - 0.4
     << "]\nset yrange [-0.1:1.1]\n"
     << "set ylabel 'index'\nset boxwidth " << width << "\nset key outside right\n";
  // Mass and length in the two-input report's colours; any other input in one
  // colour of its own, the kinds told apart by the fill.
  const char* mass_length[2][4] = {{"#F0E442", "#E69F00", "#D55E00", "#D55E00"},
                                   {"#56B4E9", "#0072B2", "#009E73", "#009E73"}};
  const char* others[] = {"#CC79A7", "#000000", "#999999", "#882255", "#117733", "#44AA99"};
  const char* suffix[4] = {"", "", "", " (PCE)"};
  const char* kinds[4] = {"S_", "ST_", "Sh_", "Sh_"};
  for (int o = 0; o < 2; ++o) {
    gp << "set title '" << output_label(o) << "'\nplot ";
    for (std::size_t k = 0; k < bars; ++k) {
      const std::size_t input = k / 4, kind = k % 4;
      const double off = -0.4 + width * (static_cast<double>(k) + 0.5);
      const std::string colour =
          input < 2 ? mass_length[input][kind] : others[(input - 2) % std::size(others)];
      const char* fill = kind == 3   ? "fs pattern 4 border"
                         : input < 2 ? "fs solid 0.85 noborder"
                         : kind == 0 ? "fs solid 0.3 noborder"
                         : kind == 1 ? "fs solid 0.6 noborder"
                                     : "fs solid 0.85 noborder";
      gp << (k ? ", " : "") << "'data/indices_" << (o == 0 ? "alpha" : "beta") << ".csv' using ($1"
         << (off < 0 ? "" : "+") << off << "):" << k + 2 << " with boxes " << fill << " lc rgb '"
         << colour << "' title "
         << (input < 2
                 ? "'" + std::string(kinds[kind]) + input_symbol(inputs[input]) + suffix[kind] + "'"
                 : gp_quote(kinds[kind] + inputs[input] + suffix[kind]) + " noenhanced");
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  out.draw("indices", gp.str(),
           {"figures/indices.png",
            inputs.size() == 2
                ? "First-order (S) and total (ST) Sobol indices and Shapley effects (Sh) of "
                  "payload mass m and cable length L, per shaper."
                : "First-order (S) and total (ST) Sobol indices and Shapley effects (Sh) of "
                  "every input (m: payload mass, L: cable length, the others by their keys), "
                  "per shaper.",
            {"data/indices_alpha.csv", "data/indices_beta.csv"}});
}

}  // namespace

nlohmann::json statistics_section(ReportDir& out, const ReportInput& in,
                                  const design::ReportData& data) {
  const auto& stats = data.statistics;
  out.tables.push_back(statistics_table(in.shapers, stats));
  out.tables.push_back(index_table(in.shapers, stats, in.inputs.names()));
  write_moments(out, stats);
  write_indices(out, stats, in.inputs.names());
  const bool mixed = std::any_of(stats.begin(), stats.end(), [](const ShaperStatistics& s) {
    return s.mc_name != design::kMcName || s.pce_name != design::kPceName;
  });
  moments_figure(out, in.shapers, mixed);
  indices_figure(out, in.shapers, in.inputs.names());
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < in.shapers.size(); ++i) {
    const auto& s = stats[i];
    nlohmann::json js{
        {"label", in.shapers[i].label}, {"mc", estimate_json(s.mc, in.inputs.names())}, {"pce", estimate_json(s.pce, in.inputs.names())}};
    js["mc"]["flights"] = s.mc.flights;
    js["mc"]["source"] = s.mc_note;
    js["mc"]["estimator"] = s.mc_name;
    js["pce"]["estimator"] = s.pce_name;
    js["pce"]["flights"] = s.pce.flights;
    js["pce"]["source"] = s.pce_note;
    j[in.shapers[i].key] = js;
  }
  return j;
}

}  // namespace gsashape::app::report
