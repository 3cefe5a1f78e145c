#include "apps/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <numbers>
#include <ostream>
#include <sstream>

#include "apps/design_run.hpp"
#include "shaping/design/flight_model.hpp"
#include "apps/io.hpp"
#include "apps/progress.hpp"
#include "apps/report_plot.hpp"
#include "apps/stats_json.hpp"
#include "shaping/analysis.hpp"
#include "shaping/identify.hpp"
#include "shaping/shaper.hpp"
#include "uq/batch.hpp"

namespace gsashape::app {

// ---------------------------------------------------------------- tables --

Cell Cell::num(double v, int precision) {
  Cell c;
  c.number = v;
  c.precision = precision;
  return c;
}

Cell Cell::str(std::string s) {
  Cell c;
  c.text = std::move(s);
  return c;
}

std::string Cell::format() const {
  if (!number) return text.empty() ? "-" : text;
  if (!std::isfinite(*number)) return "nan";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << *number;
  return s.str();
}

namespace {

// Display width in code points (UTF-8 continuation bytes do not count).
std::size_t display_width(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Table::text() const {
  std::vector<std::size_t> width(columns.size(), 0);
  for (std::size_t j = 0; j < columns.size(); ++j) width[j] = display_width(columns[j]);
  for (const auto& r : rows) {
    for (std::size_t j = 0; j < r.size() && j < width.size(); ++j) {
      width[j] = std::max(width[j], display_width(r[j].format()));
    }
  }
  std::ostringstream s;
  s << title << "\n";
  if (!note.empty()) s << "  " << note << "\n";
  auto line = [&](const std::vector<std::string>& cells, const std::vector<bool>& right) {
    s << " ";
    for (std::size_t j = 0; j < cells.size(); ++j) {
      const std::size_t pad = width[j] - display_width(cells[j]);
      s << " ";
      if (right[j]) s << std::string(pad, ' ');
      s << cells[j];
      if (!right[j]) s << std::string(pad, ' ');
    }
    s << "\n";
  };
  std::vector<bool> numeric(columns.size(), false);
  for (std::size_t j = 0; j < columns.size(); ++j) {
    numeric[j] = !rows.empty() && std::all_of(rows.begin(), rows.end(), [&](const auto& r) {
      return j < r.size() && (r[j].number || r[j].text == "-" || r[j].text.empty());
    });
  }
  line(columns, numeric);
  for (const auto& r : rows) {
    std::vector<std::string> cells;
    for (std::size_t j = 0; j < columns.size(); ++j) {
      cells.push_back(j < r.size() ? r[j].format() : "-");
    }
    line(cells, numeric);
  }
  return s.str();
}

std::string Table::csv() const {
  std::ostringstream s;
  for (std::size_t j = 0; j < columns.size(); ++j) s << (j ? "," : "") << csv_field(columns[j]);
  s << "\n" << std::setprecision(17);
  for (const auto& r : rows) {
    for (std::size_t j = 0; j < r.size(); ++j) {
      s << (j ? "," : "");
      if (r[j].number)
        s << *r[j].number;
      else
        s << csv_field(r[j].text);
    }
    s << "\n";
  }
  return s.str();
}

std::string Table::html() const {
  std::ostringstream s;
  s << "<table id=\"" << html_escape(id) << "\">\n<caption>" << html_escape(title);
  if (!note.empty()) s << "<br><span class=\"note\">" << html_escape(note) << "</span>";
  s << "</caption>\n<thead><tr>";
  for (const auto& c : columns) s << "<th>" << html_escape(c) << "</th>";
  s << "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    s << "<tr>";
    for (const auto& c : r) {
      s << (c.number ? "<td class=\"num\">" : "<td>") << html_escape(c.format()) << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</tbody></table>\n<p class=\"files\">data: <a href=\"data/" << html_escape(id) << ".csv\">"
    << html_escape(id) << ".csv</a></p>\n";
  return s.str();
}

nlohmann::json Table::json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json jr = nlohmann::json::array();
    for (const auto& c : r) {
      if (c.number)
        jr.push_back(std::isfinite(*c.number) ? nlohmann::json(*c.number) : nlohmann::json());
      else
        jr.push_back(c.text);
    }
    rs.push_back(jr);
  }
  return {{"id", id}, {"title", title}, {"note", note}, {"columns", columns}, {"rows", rs}};
}

std::string output_label(std::size_t output) { return output == 0 ? "R_α" : "R_β"; }

std::string shaper_summary(const dynamics::ImpulseSequence& s) {
  std::ostringstream o;
  const std::size_t n = s.times.empty() ? 1 : s.times.size();
  o << n << (n == 1 ? " impulse, " : " impulses, ") << std::fixed << std::setprecision(4)
    << s.duration() << " s";
  return o.str();
}

// ---------------------------------------------------------------- report --

namespace {

namespace fs = std::filesystem;

std::string fixed(double v, int p = 4) { return Cell::num(v, p).format(); }

// Figure colours: one per shaper, in order (colour-blind-safe Okabe-Ito).
const std::vector<std::string> kColours = {"#000000", "#E69F00", "#56B4E9", "#009E73",
                                           "#D55E00", "#CC79A7", "#0072B2", "#F0E442"};
std::string colour(std::size_t i) { return kColours[i % kColours.size()]; }

struct Bounds {
  double lo, hi;
};

// The plotted range of an input: its support, or its central 99 % if unbounded.
Bounds plot_bounds(const uq::Distribution& d) {
  const double lo = std::isfinite(d.lower()) ? d.lower() : d.quantile(0.005);
  const double hi = std::isfinite(d.upper()) ? d.upper() : d.quantile(0.995);
  return {lo, hi};
}

shaping::Shaper as_shaper(const dynamics::ImpulseSequence& s) {
  return shaping::from_impulse_sequence(s);
}

struct Figure {
  std::string file;               // figures/x.png
  std::string caption;            // HTML-escaped already
  std::vector<std::string> data;  // data/*.csv it was drawn from
};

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

const char* kCss =
    R"(body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.7em;margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:1em 0 .3em;font-size:.9em}caption{text-align:left;font-weight:600;padding:.3em 0}
.note{font-weight:normal;color:#555;font-size:.92em}th,td{border:1px solid #ccc;padding:.25em .55em}
th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}
tbody tr:nth-child(even){background:#fafafa}figure{margin:1.2em 0}img{max-width:100%;border:1px solid #eee}
figcaption{color:#444;font-size:.9em}.files{font-size:.85em;color:#666;margin-top:0}
nav ul{columns:2}code{background:#f4f4f4;padding:0 .2em})";

}  // namespace

design::Estimate mc_statistics(const Context& ctx, const design::ShapedModel& model,
                                const uq::JointDistribution& inputs,
                                const dynamics::ImpulseSequence& shaper, const std::string& label,
                                long samples, long seed) {
  if (samples < 2) {
    throw UsageError("--mc-samples = " + std::to_string(samples) + ": expected >= 2");
  }
  uq::SensitivityOptions so;
  so.samples = static_cast<std::size_t>(samples);
  so.seed = static_cast<std::uint64_t>(seed);
  so.shapley = true;
  Progress pm(ctx.err, ctx.progress, "Monte Carlo " + label,
              static_cast<long>(uq::model_runs(so.samples, inputs.dimension(), so.shapley)));
  so.batch.progress = [&pm](std::size_t done, std::size_t) { pm.update(static_cast<long>(done)); };
  const design::McEstimator est(model, inputs, so);
  design::Estimate e = est.estimate(shaper);
  pm.finish();
  if (!e.ok()) {
    throw ComputationError("Monte Carlo (" + label +
                           "): " + (!e.failures.empty() ? e.failures.front().message : e.message));
  }
  return e;
}

ReportResult write_report(const Context& ctx, const ReportInput& in, const ReportOptions& opt,
                          const std::string& dir) {
  if (opt.grid < 2) throw UsageError("--grid = " + std::to_string(opt.grid) + ": expected >= 2");
  if (opt.mc_samples < 2) {
    throw UsageError("--mc-samples = " + std::to_string(opt.mc_samples) + ": expected >= 2");
  }
  if (opt.pce_nodes < 2) {
    throw UsageError("--pce-nodes = " + std::to_string(opt.pce_nodes) + ": expected >= 2");
  }
  if (in.shapers.empty()) throw UsageError("report: no shapers to show");
  if (!in.given.empty() && in.given.size() != in.shapers.size()) {
    throw UsageError("report: given statistics do not match the shapers");
  }
  if (in.inputs.dimension() != 2) {
    throw UsageError("report inputs: expected two (mass, length)");
  }
  require_gnuplot();  // before any flight: fail fast
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "data", ec);
  fs::create_directories(fs::path(dir) / "figures", ec);
  if (ec) throw UsageError("--out = \"" + dir + "\": cannot create the directory: " + ec.message());
  auto path = [&](const std::string& rel) { return (fs::path(dir) / rel).string(); };
  auto write_csv = [&](const std::string& rel, const std::vector<std::string>& cols,
                       const std::vector<std::vector<double>>& rows) {
    write_file_atomic(path(rel), csv_text(cols, rows));
  };
  const std::size_t ns = in.shapers.size();
  const auto& shapers = in.shapers;
  nlohmann::json jr = nlohmann::json::object();
  std::vector<Table> tables = in.lead_tables;
  std::vector<Figure> figures;

  // 1. Identification flight and its spectrum (spec §5).
  dynamics::FlightScenario nominal = in.flight;
  nominal.shaper = {};
  nominal.options.trace_interval = 0.01;
  const auto id = shaping::identify_flight(nominal.plant, nominal.controller, nominal.reference(),
                                           nominal.options);
  if (id.flight.status != dynamics::IntegrationStatus::kSuccess) {
    throw ComputationError("identification flight: " + id.flight.message);
  }
  const auto segment = shaping::trace_segment(id.flight.trace, id.used);
  const auto spec_a = shaping::amplitude_spectrum(segment.alpha_deg, segment.dt);
  const auto spec_b = shaping::amplitude_spectrum(segment.beta_deg, segment.dt);
  {
    std::vector<std::vector<double>> rows;
    for (std::size_t i = 0; i < spec_a.frequency_hz.size() && spec_a.frequency_hz[i] <= 3.0; ++i) {
      rows.push_back({spec_a.frequency_hz[i], spec_a.amplitude[i], spec_b.amplitude[i]});
    }
    write_csv("data/spectrum.csv", {"frequency_hz", "amplitude_alpha_deg", "amplitude_beta_deg"},
              rows);
  }
  Table modes_table{"modes",
                    "Swing modes",
                    "Identified: peak of the Hann-windowed amplitude spectrum of the nominal "
                    "unshaped flight over t = " +
                        fixed(segment.t_start, 2) + " to " + fixed(segment.t_end, 2) +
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
  tables.push_back(modes_table);
  {
    std::ostringstream gp;
    gp << gp_preamble("figures/spectrum.png", 900, 420)
       << "set title 'Amplitude spectrum of the nominal unshaped swing, t = "
       << fixed(segment.t_start, 1) << " to " << fixed(segment.t_end, 1) << " s (Hann window)'\n"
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
    run_gnuplot(dir, "spectrum", gp.str(), "figures/spectrum.png");
    figures.push_back({"figures/spectrum.png",
                       "Amplitude spectrum of α and β of the nominal unshaped flight, with the "
                       "identified peaks (dashed).",
                       {"data/spectrum.csv"}});
  }

  // 2. Impulses and sensitivity curves.
  Table shaper_table{"shapers",
                     "Shapers",
                     "Impulse times T_i [s] and amplitudes A_i.",
                     {"shaper", "impulses", "duration [s]", "T [s]", "A"},
                     {}};
  double max_duration = 0.0;
  for (std::size_t i = 0; i < ns; ++i) {
    const shaping::Shaper s = as_shaper(shapers[i].shaper);
    std::vector<std::vector<double>> rows;
    std::ostringstream ts, as;
    for (std::size_t k = 0; k < s.size(); ++k) {
      rows.push_back({s.times()[k], s.amplitudes()[k]});
      ts << (k ? " " : "") << fixed(s.times()[k]);
      as << (k ? " " : "") << fixed(s.amplitudes()[k]);
    }
    write_csv("data/shaper_" + shapers[i].key + ".csv", {"time_s", "amplitude"}, rows);
    shaper_table.rows.push_back(
        {Cell::str(shapers[i].label), Cell::num(static_cast<double>(s.size()), 0),
         Cell::num(s.duration()), Cell::str(ts.str()), Cell::str(as.str())});
    max_duration = std::max(max_duration, s.duration());
  }
  tables.push_back(shaper_table);
  {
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
    run_gnuplot(dir, "impulses", gp.str(), "figures/impulses.png");
    figures.push_back({"figures/impulses.png", "Impulse stems of every shaper.", data});
  }
  const double zeta = in.modes.modes.empty() ? 0.0 : in.modes.modes.front().damping_ratio;
  const Bounds mb = plot_bounds(in.inputs.marginal(0)), lb = plot_bounds(in.inputs.marginal(1));
  const double g = in.flight.plant.gravity;
  const double f_pend_lo = std::sqrt(g / lb.hi) / (2.0 * std::numbers::pi);
  const double f_pend_hi = std::sqrt(g / lb.lo) / (2.0 * std::numbers::pi);
  {
    constexpr int kPoints = 500;
    constexpr double kFmin = 0.05, kFmax = 2.0;  // [Hz]: the swing band and twice the notches
    std::vector<std::vector<double>> rows(kPoints);
    std::vector<std::string> cols{"frequency_hz"};
    for (std::size_t i = 0; i < ns; ++i) cols.push_back("vibration_pct_" + shapers[i].key);
    for (int p = 0; p < kPoints; ++p)
      rows[p].push_back(kFmin + (kFmax - kFmin) * p / (kPoints - 1));
    for (std::size_t i = 0; i < ns; ++i) {
      const auto curve =
          shaping::sensitivity_curve(as_shaper(shapers[i].shaper), kFmin, kFmax, kPoints, zeta);
      for (int p = 0; p < kPoints; ++p) rows[p].push_back(curve[p].vibration);
    }
    write_csv("data/sensitivity.csv", cols, rows);
    std::ostringstream gp;
    gp << gp_preamble("figures/sensitivity.png", 1000, 460)
       << "set title 'Residual vibration V(f) of a mode with ζ = " << fixed(zeta)
       << "; shaded: simple-pendulum √(g/L)/2π over L = " << fixed(lb.lo, 2) << " to "
       << fixed(lb.hi, 2) << " m'\n"
       << "set xlabel 'mode frequency f [Hz]'\nset ylabel 'residual vibration V [%]'\n"
       << "set xrange [" << kFmin << ":" << kFmax << "]\nset yrange [0:105]\n"
       << "set object 1 rect from " << f_pend_lo << ", graph 0 to " << f_pend_hi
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
    run_gnuplot(dir, "sensitivity", gp.str(), "figures/sensitivity.png");
    figures.push_back({"figures/sensitivity.png",
                       "Sensitivity curves V(f): residual vibration after the last impulse of a "
                       "mode of frequency f (ζ of the first design mode), relative to the "
                       "unshaped command. Dotted: the design modes.",
                       {"data/sensitivity.csv"}});
  }

  // 3. Nominal flights with traces.
  Table nominal_table{"nominal",
                      "Nominal flight",
                      "m = " + fixed(in.flight.plant.payload_mass, 2) +
                          " kg, L = " + fixed(in.flight.plant.cable_length, 2) + " m, " +
                          fixed(in.flight.options.duration, 1) +
                          " s; residual: range after the last impulse [deg].",
                      {"shaper", "R_α [deg]", "R_β [deg]", "residual α [deg]", "residual β [deg]",
                       "final position error [m]"},
                      {}};
  std::vector<std::string> trace_files;
  {
    Progress pr(ctx.err, ctx.progress, "nominal flights", static_cast<long>(ns));
    for (std::size_t i = 0; i < ns; ++i) {
      dynamics::FlightScenario f = in.flight;
      f.shaper = shapers[i].shaper;
      f.options.trace_interval = opt.trace_interval;
      const auto r = dynamics::simulate_flight(f.plant, f.controller, f.reference(), f.options);
      if (r.status != dynamics::IntegrationStatus::kSuccess) {
        throw ComputationError("nominal flight (" + shapers[i].label + "): " + r.message);
      }
      std::vector<std::vector<double>> rows;
      for (std::size_t k = 0; k < r.trace.size(); ++k) {
        rows.push_back({r.trace.t[k], r.trace.x[k], r.trace.y[k], r.trace.z[k],
                        r.trace.alpha_deg[k], r.trace.beta_deg[k]});
      }
      const std::string file = "data/trace_" + shapers[i].key + ".csv";
      write_csv(file, {"t_s", "x_m", "y_m", "z_m", "alpha_deg", "beta_deg"}, rows);
      trace_files.push_back(file);
      nominal_table.rows.push_back({Cell::str(shapers[i].label), Cell::num(r.range_alpha_deg),
                                    Cell::num(r.range_beta_deg), Cell::num(r.residual_alpha_deg),
                                    Cell::num(r.residual_beta_deg),
                                    Cell::num(r.final_position_error, 5)});
      pr.update(static_cast<long>(i + 1));
    }
    pr.finish();
  }
  tables.push_back(nominal_table);
  {
    std::ostringstream gp;
    gp << gp_preamble("figures/flight_path.png", 1100, 480)
       << "set multiplot layout 1,2 title 'UAV flight path, nominal payload'\n"
       << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]' rotate parallel\n"
       << "set view 62,35\nset ticslevel 0\nset key top left\n"
       << "set title '3-D path'\nsplot ";
    for (std::size_t i = 0; i < ns; ++i) {
      gp << (i ? ", " : "") << gp_quote(trace_files[i]) << " using 2:3:4 with lines lw 2 lc rgb '"
         << colour(i) << "' title " << gp_quote(shapers[i].label);
    }
    gp << "\nset xlabel 't [s]'\nset ylabel 'altitude z [m]'\nset key bottom right\n"
       << "set title 'altitude'\nplot ";
    for (std::size_t i = 0; i < ns; ++i) {
      gp << (i ? ", " : "") << gp_quote(trace_files[i]) << " using 1:4 with lines lw 2 lc rgb '"
         << colour(i) << "' title " << gp_quote(shapers[i].label);
    }
    gp << "\nunset multiplot\n";
    run_gnuplot(dir, "flight_path", gp.str(), "figures/flight_path.png");
    figures.push_back({"figures/flight_path.png",
                       "The UAV's path for each shaper: in 3-D (left) and its altitude over time "
                       "(right). Step from (0, 0, 0) to the target.",
                       trace_files});
  }
  {
    std::ostringstream gp;
    gp << gp_preamble("figures/swing.png", 1000, 210 * static_cast<int>(ns) + 40)
       << "set multiplot layout " << ns << ",1 title 'Swing angles of the nominal flight'\n"
       << "set xlabel 't [s]'\nset ylabel 'angle [deg]'\nset key outside right\n"
       << "set xrange [0:" << in.flight.options.duration << "]\n";
    for (std::size_t i = 0; i < ns; ++i) {
      gp << "set title "
         << gp_quote(shapers[i].label + ": R_α = " + nominal_table.rows[i][1].format() +
                     "°, R_β = " + nominal_table.rows[i][2].format() + "°")
         << "\nplot " << gp_quote(trace_files[i])
         << " using 1:5 with lines lw 2 lc rgb '#0072B2' title 'α', '' using 1:6 with lines lw 2 "
            "lc rgb '#D55E00' dt 4 title 'β'\n";
    }
    gp << "unset multiplot\n";
    run_gnuplot(dir, "swing", gp.str(), "figures/swing.png");
    figures.push_back(
        {"figures/swing.png", "α(t) and β(t) of the nominal flight for each shaper.", trace_files});
  }

  // 4. Heat maps over (m, L): one batch of flights for every shaper.
  const auto model = design::shaped_flight_model(in.flight, in.inputs.names());
  const long n = opt.grid;
  const std::size_t per = static_cast<std::size_t>(n * n);
  Eigen::MatrixXd points(static_cast<Eigen::Index>(ns * per), 3);
  for (std::size_t i = 0; i < ns; ++i) {
    for (long a = 0; a < n; ++a) {    // length, outer (one scan line per L)
      for (long b = 0; b < n; ++b) {  // mass, inner
        const auto row = static_cast<Eigen::Index>(i * per + a * n + b);
        points(row, 0) = static_cast<double>(i);
        points(row, 1) = mb.lo + (mb.hi - mb.lo) * b / (n - 1);
        points(row, 2) = lb.lo + (lb.hi - lb.lo) * a / (n - 1);
      }
    }
  }
  uq::BatchOptions bo;
  Progress pg(ctx.err, ctx.progress, "heat-map flights", static_cast<long>(points.rows()));
  bo.progress = [&pg](std::size_t done, std::size_t) { pg.update(static_cast<long>(done)); };
  const uq::Model grid_model = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const Eigen::VectorXd ml = x.tail(2);
    return model(shapers[static_cast<std::size_t>(x[0])].shaper, ml);
  };
  const uq::BatchResult grid = uq::evaluate_batch(grid_model, points, bo);
  pg.finish();
  if (!grid.ok()) {
    throw ComputationError("heat-map flight " + std::to_string(grid.failures.front().index) + ": " +
                           grid.failures.front().message);
  }
  double range_max[2] = {0.0, 0.0}, range_min[2] = {1e300, 1e300};
  for (Eigen::Index r = 0; r < grid.outputs.rows(); ++r) {
    for (int k = 0; k < 2; ++k) {
      range_max[k] = std::max(range_max[k], grid.outputs(r, k));
      range_min[k] = std::min(range_min[k], grid.outputs(r, k));
    }
  }
  nlohmann::json jgrid = nlohmann::json::object();
  Table grid_table{
      "heatmap_summary",
      "Swing ranges over the (m, L) grid",
      std::to_string(n) + " x " + std::to_string(n) +
          " flights per shaper, m = " + fixed(mb.lo, 2) + " to " + fixed(mb.hi, 2) +
          " kg, L = " + fixed(lb.lo, 2) + " to " + fixed(lb.hi, 2) +
          " m (grid, not a sample: "
          "the mean here weights the grid evenly).",
      {"shaper", "min R_α", "max R_α", "grid mean R_α", "min R_β", "max R_β", "grid mean R_β"},
      {}};
  for (std::size_t i = 0; i < ns; ++i) {
    std::vector<std::vector<double>> rows;
    nlohmann::json jm = nlohmann::json::array(), jl = nlohmann::json::array(),
                   ja = nlohmann::json::array(), jb = nlohmann::json::array();
    double lo[2] = {1e300, 1e300}, hi[2] = {0, 0}, sum[2] = {0, 0};
    for (std::size_t k = 0; k < per; ++k) {
      const auto r = static_cast<Eigen::Index>(i * per + k);
      rows.push_back({points(r, 1), points(r, 2), grid.outputs(r, 0), grid.outputs(r, 1)});
      jm.push_back(points(r, 1));
      jl.push_back(points(r, 2));
      ja.push_back(grid.outputs(r, 0));
      jb.push_back(grid.outputs(r, 1));
      for (int o = 0; o < 2; ++o) {
        lo[o] = std::min(lo[o], grid.outputs(r, o));
        hi[o] = std::max(hi[o], grid.outputs(r, o));
        sum[o] += grid.outputs(r, o);
      }
    }
    write_csv("data/grid_" + shapers[i].key + ".csv",
              {"mass_kg", "length_m", "range_alpha_deg", "range_beta_deg"}, rows);
    jgrid[shapers[i].key] = {
        {"mass_kg", jm}, {"length_m", jl}, {"range_alpha_deg", ja}, {"range_beta_deg", jb}};
    grid_table.rows.push_back({Cell::str(shapers[i].label), Cell::num(lo[0], 3),
                               Cell::num(hi[0], 3), Cell::num(sum[0] / per, 3), Cell::num(lo[1], 3),
                               Cell::num(hi[1], 3), Cell::num(sum[1] / per, 3)});
  }
  std::vector<Figure> heat_figures;
  for (std::size_t i = 0; i < ns; ++i) {
    const std::string f = "data/grid_" + shapers[i].key + ".csv";
    const std::string out = "figures/heatmap_" + shapers[i].key + ".png";
    std::ostringstream gp;
    gp << gp_preamble(out, 1100, 440) << "set multiplot layout 1,2 title "
       << gp_quote(shapers[i].label + ": swing ranges over payload mass and cable length (" +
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
      gp << "set title '" << output_label(o)
         << " [deg] (log colour scale, common to all shapers)'\n"
         << "set cblabel '" << output_label(o) << " [deg]'\n"
         << "set cbrange [" << std::max(range_min[o], 1e-3) << ":" << range_max[o] << "]\n"
         << "plot " << gp_quote(f) << " using 1:2:" << o + 3 << " with image\n";
    }
    gp << "unset multiplot\n";
    run_gnuplot(dir, "heatmap_" + shapers[i].key, gp.str(), out);
    heat_figures.push_back({out,
                            shapers[i].label +
                                ": R_α (left) and R_β (right) over (m, L); "
                                "circle: the nominal m and L the classic shapers were tuned at.",
                            {f}});
  }

  // 5. Statistics by Monte Carlo and PCE.
  std::vector<design::Estimate> mc(ns), pce(ns);
  std::vector<std::string> mc_note(ns), pce_note(ns);
  std::vector<std::size_t> need_pce;
  for (std::size_t i = 0; i < ns; ++i) {
    const GivenStatistics* g = in.given.empty() ? nullptr : &in.given[i];
    if (g && g->pce) {
      pce[i] = *g->pce;
      pce_note[i] = g->pce_note;
    } else {
      need_pce.push_back(i);
    }
    if (g && g->mc) {
      mc[i] = *g->mc;
      mc_note[i] = g->mc_note;
      continue;
    }
    mc[i] = mc_statistics(ctx, model, in.inputs, shapers[i].shaper, shapers[i].label,
                          opt.mc_samples, opt.mc_seed);
    mc_note[i] = "N = " + std::to_string(opt.mc_samples) + ", seed " + std::to_string(opt.mc_seed);
  }
  if (!need_pce.empty()) {
    design::PceEstimatorOptions po;
    po.nodes = static_cast<unsigned>(opt.pce_nodes);
    const long total = static_cast<long>(need_pce.size()) * opt.pce_nodes * opt.pce_nodes;
    Progress pp(ctx.err, ctx.progress, "PCE flights", total);
    po.batch.progress = [&pp](std::size_t done, std::size_t) {
      pp.update(static_cast<long>(done));
    };
    const design::PceEstimator est(model, in.inputs, po);
    std::vector<dynamics::ImpulseSequence> list;
    for (std::size_t i : need_pce) list.push_back(shapers[i].shaper);
    const auto estimates = est.estimate_many(list);
    pp.finish();
    for (std::size_t k = 0; k < need_pce.size(); ++k) {
      const std::size_t i = need_pce[k];
      pce[i] = estimates[k];
      if (!pce[i].ok()) {
        throw ComputationError("PCE (" + shapers[i].label + "): " + pce[i].message);
      }
      pce_note[i] =
          std::to_string(opt.pce_nodes) + "x" + std::to_string(opt.pce_nodes) + " Gauss grid";
    }
  }
  Table stats_table{"statistics",
                    "Mean and standard deviation of the swing ranges [deg]",
                    "Monte Carlo: pick-freeze design, ± = half width of the 95 % confidence "
                    "interval of the mean. PCE: ± = the surrogate's own error band (from its "
                    "leave-one-out error).",
                    {"shaper", "estimator", "flights", "μ(R_α)", "± μ(R_α)", "σ(R_α)", "μ(R_β)",
                     "± μ(R_β)", "σ(R_β)", "source"},
                    {}};
  Table index_table{"indices",
                    "Sobol indices and Shapley effects of the swing ranges",
                    "S: first-order Sobol index, ST: total Sobol index, Sh: Shapley effect; m: "
                    "payload mass, L: cable length.",
                    {"shaper", "estimator", "output", "S_m", "S_L", "ST_m", "ST_L", "Sh_m", "Sh_L"},
                    {}};
  std::vector<std::vector<double>> moments_rows;
  std::vector<std::vector<std::vector<double>>> index_rows(2);
  nlohmann::json jstats = nlohmann::json::object();
  for (std::size_t i = 0; i < ns; ++i) {
    const std::pair<const char*, const design::Estimate*> both[] = {{"MC", &mc[i]},
                                                                     {"PCE", &pce[i]}};
    for (const auto& [name, e] : both) {
      const auto& a = e->outputs.at(0);
      const auto& b = e->outputs.at(1);
      stats_table.rows.push_back({Cell::str(shapers[i].label), Cell::str(name),
                                  Cell::num(static_cast<double>(e->flights), 0), Cell::num(a.mean),
                                  Cell::num(0.5 * a.mean_ci.width()), Cell::num(a.std),
                                  Cell::num(b.mean), Cell::num(0.5 * b.mean_ci.width()),
                                  Cell::num(b.std),
                                  Cell::str(std::string(name) == "MC" ? mc_note[i] : pce_note[i])});
      for (std::size_t o = 0; o < 2; ++o) {
        const auto& s = e->outputs[o];
        index_table.rows.push_back(
            {Cell::str(shapers[i].label), Cell::str(name), Cell::str(output_label(o)),
             Cell::num(s.sobol_first[0]), Cell::num(s.sobol_first[1]), Cell::num(s.sobol_total[0]),
             Cell::num(s.sobol_total[1]), Cell::num(s.shapley[0]), Cell::num(s.shapley[1])});
      }
    }
    moments_rows.push_back(
        {static_cast<double>(i),       mc[i].outputs[0].mean,  mc[i].outputs[0].mean_ci.lo,
         mc[i].outputs[0].mean_ci.hi,  pce[i].outputs[0].mean, pce[i].outputs[0].mean_ci.lo,
         pce[i].outputs[0].mean_ci.hi, mc[i].outputs[0].std,   mc[i].outputs[0].std_ci.lo,
         mc[i].outputs[0].std_ci.hi,   pce[i].outputs[0].std,  pce[i].outputs[0].std_ci.lo,
         pce[i].outputs[0].std_ci.hi,  mc[i].outputs[1].mean,  mc[i].outputs[1].mean_ci.lo,
         mc[i].outputs[1].mean_ci.hi,  pce[i].outputs[1].mean, pce[i].outputs[1].mean_ci.lo,
         pce[i].outputs[1].mean_ci.hi, mc[i].outputs[1].std,   mc[i].outputs[1].std_ci.lo,
         mc[i].outputs[1].std_ci.hi,   pce[i].outputs[1].std,  pce[i].outputs[1].std_ci.lo,
         pce[i].outputs[1].std_ci.hi});
    for (std::size_t o = 0; o < 2; ++o) {
      const auto& s = mc[i].outputs[o];
      const auto& p = pce[i].outputs[o];
      index_rows[o].push_back({static_cast<double>(i), s.sobol_first[0], s.sobol_total[0],
                               s.shapley[0], p.shapley[0], s.sobol_first[1], s.sobol_total[1],
                               s.shapley[1], p.shapley[1]});
    }
    nlohmann::json js{
        {"label", shapers[i].label}, {"mc", estimate_json(mc[i])}, {"pce", estimate_json(pce[i])}};
    js["mc"]["flights"] = mc[i].flights;
    js["mc"]["source"] = mc_note[i];
    js["pce"]["flights"] = pce[i].flights;
    js["pce"]["source"] = pce_note[i];
    jstats[shapers[i].key] = js;
  }
  tables.push_back(stats_table);
  tables.push_back(index_table);
  tables.push_back(grid_table);
  write_csv("data/moments.csv",
            {"shaper_index",     "mc_mean_alpha",     "mc_mean_alpha_lo",  "mc_mean_alpha_hi",
             "pce_mean_alpha",   "pce_mean_alpha_lo", "pce_mean_alpha_hi", "mc_std_alpha",
             "mc_std_alpha_lo",  "mc_std_alpha_hi",   "pce_std_alpha",     "pce_std_alpha_lo",
             "pce_std_alpha_hi", "mc_mean_beta",      "mc_mean_beta_lo",   "mc_mean_beta_hi",
             "pce_mean_beta",    "pce_mean_beta_lo",  "pce_mean_beta_hi",  "mc_std_beta",
             "mc_std_beta_lo",   "mc_std_beta_hi",    "pce_std_beta",      "pce_std_beta_lo",
             "pce_std_beta_hi"},
            moments_rows);
  const std::vector<std::string> index_cols{"shaper_index", "S_m",  "ST_m", "Sh_m",    "Sh_m_pce",
                                            "S_L",          "ST_L", "Sh_L", "Sh_L_pce"};
  write_csv("data/indices_alpha.csv", index_cols, index_rows[0]);
  write_csv("data/indices_beta.csv", index_cols, index_rows[1]);
  std::string xtics = "set xtics (";
  for (std::size_t i = 0; i < ns; ++i) {
    xtics += (i ? ", " : "") + gp_quote(shapers[i].label) + " " + std::to_string(i);
  }
  xtics += ") noenhanced rotate by -20\n";
  {
    std::ostringstream gp;
    gp << gp_preamble("figures/pce_vs_mc.png", 1100, 760)
       << "set multiplot layout 2,2 title 'PCE against Monte Carlo: mean and standard deviation "
          "of the swing ranges (error bars: 95 % CI for MC, the surrogate error band for PCE)'\n"
       << xtics << "set xrange [-0.6:" << ns - 0.4 << "]\nset yrange [0:*]\n"
       << "set boxwidth 0.36\nset style fill solid 0.75 noborder\nset key top right\n";
    const char* names[4] = {"μ(R_α) [deg]", "σ(R_α) [deg]", "μ(R_β) [deg]", "σ(R_β) [deg]"};
    for (int q = 0; q < 4; ++q) {
      const int c = 2 + 6 * q;  // mc value column (1-based)
      gp << "set title '" << names[q] << "'\nset ylabel '" << names[q] << "'\n"
         << "plot 'data/moments.csv' using ($1-0.19):" << c
         << " with boxes lc rgb '#56B4E9' title 'Monte Carlo', '' using ($1-0.19):" << c << ":"
         << c + 1 << ":" << c + 2 << " with yerrorbars lc rgb '#000000' pt 0 notitle, "
         << "'' using ($1+0.19):" << c + 3 << " with boxes lc rgb '#E69F00' title 'PCE', "
         << "'' using ($1+0.19):" << c + 3 << ":" << c + 4 << ":" << c + 5
         << " with yerrorbars lc rgb '#000000' pt 0 notitle\n";
    }
    gp << "unset multiplot\n";
    run_gnuplot(dir, "pce_vs_mc", gp.str(), "figures/pce_vs_mc.png");
    figures.push_back({"figures/pce_vs_mc.png",
                       "Mean and standard deviation of R_α and R_β by Monte Carlo and by the "
                       "PCE surrogate, for every shaper.",
                       {"data/moments.csv"}});
  }
  {
    std::ostringstream gp;
    gp << gp_preamble("figures/indices.png", 1200, 780)
       << "set multiplot layout 2,1 title 'Sensitivity indices of the swing ranges (bars: Monte "
          "Carlo; hatched: Shapley effect by the PCE)'\n"
       << xtics << "set xrange [-0.6:" << ns - 0.4 << "]\nset yrange [-0.1:1.1]\n"
       << "set ylabel 'index'\nset boxwidth 0.1\nset key outside right\n";
    const char* names[8] = {"S_m", "ST_m", "Sh_m", "Sh_m (PCE)",
                            "S_L", "ST_L", "Sh_L", "Sh_L (PCE)"};
    const char* cols[8] = {"#F0E442", "#E69F00", "#D55E00", "#D55E00",
                           "#56B4E9", "#0072B2", "#009E73", "#009E73"};
    for (int o = 0; o < 2; ++o) {
      gp << "set title '" << output_label(o) << "'\nplot ";
      for (int k = 0; k < 8; ++k) {
        const double off = -0.35 + 0.1 * k;
        gp << (k ? ", " : "") << "'data/indices_" << (o == 0 ? "alpha" : "beta")
           << ".csv' using ($1" << (off < 0 ? "" : "+") << off << "):" << k + 2 << " with boxes "
           << ((k == 3 || k == 7) ? "fs pattern 4 border" : "fs solid 0.85 noborder") << " lc rgb '"
           << cols[k] << "' title '" << names[k] << "'";
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    run_gnuplot(dir, "indices", gp.str(), "figures/indices.png");
    figures.push_back({"figures/indices.png",
                       "First-order (S) and total (ST) Sobol indices and Shapley effects (Sh) of "
                       "payload mass m and cable length L, per shaper.",
                       {"data/indices_alpha.csv", "data/indices_beta.csv"}});
  }

  // 6. Tables as CSV, report.json, index.html.
  for (const auto& t : tables) write_file_atomic(path("data/" + t.id + ".csv"), t.csv());
  nlohmann::json jshapers = nlohmann::json::array();
  for (const auto& s : shapers) {
    const shaping::Shaper sh = as_shaper(s.shaper);
    jshapers.push_back(
        {{"key", s.key}, {"label", s.label}, {"shaper", shaper_json(sh.times(), sh.amplitudes())}});
  }
  nlohmann::json jtables = nlohmann::json::array();
  for (const auto& t : tables) jtables.push_back(t.json());
  nlohmann::json jmodes = nlohmann::json::array();
  for (const auto& m : in.modes.modes) {
    jmodes.push_back({{"frequency_hz", m.frequency_hz}, {"damping_ratio", m.damping_ratio}});
  }
  jr = {{"title", opt.title},
        {"inputs",
         {{kMassInput, in.inputs.marginal(0).describe()},
          {kLengthInput, in.inputs.marginal(1).describe()}}},
        {"modes", jmodes},
        {"modes_source", in.modes.source},
        {"shapers", jshapers},
        {"statistics", jstats},
        {"grid", jgrid},
        {"tables", jtables},
        {"options",
         {{"grid", opt.grid},
          {"mc_samples", opt.mc_samples},
          {"mc_seed", opt.mc_seed},
          {"pce_nodes", opt.pce_nodes},
          {"trace_interval_s", opt.trace_interval}}}};
  for (auto it = in.extra.begin(); it != in.extra.end(); ++it) jr[it.key()] = it.value();
  write_file_atomic(path("report.json"), jr.dump(2) + "\n");

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
    << html_escape(opt.title) << "</title>\n<style>" << kCss << "</style></head><body>\n"
    << "<h1>" << html_escape(opt.title) << "</h1>\n<p>Uncertain inputs: payload mass m ~ "
    << html_escape(in.inputs.marginal(0).describe()) << " kg, cable length L ~ "
    << html_escape(in.inputs.marginal(1).describe()) << " m. Flights of "
    << fixed(in.flight.options.duration, 1) << " s. Every number below is in <a "
    << "href=\"report.json\">report.json</a> and in the CSV files under <code>data/</code>.</p>\n"
    << in.lead_html << "<nav><h2>Contents</h2><ul>";
  const std::vector<std::pair<std::string, std::string>> sections = {
      {"lead", "Summary tables"},
      {"modes", "Swing modes"},
      {"shapers", "Shapers"},
      {"nominal", "Nominal flight"},
      {"statistics", "Statistics over (m, L)"},
      {"heatmaps", "Heat maps over (m, L)"},
      {"files", "Files"}};
  for (const auto& [anchor, name] : sections) {
    if (anchor == "lead" && in.lead_tables.empty()) continue;
    h << "<li><a href=\"#sec-" << anchor << "\">" << name << "</a></li>";
  }
  h << "</ul></nav>\n";
  auto table_by_id = [&](const std::string& tid) -> const Table& {
    for (const auto& t : tables)
      if (t.id == tid) return t;
    throw std::logic_error("report table " + tid);
  };
  auto figure_by_file = [&](const std::string& file) -> const Figure& {
    for (const auto& f : figures)
      if (f.file == file) return f;
    throw std::logic_error("report figure " + file);
  };
  if (!in.lead_tables.empty()) {
    h << "<h2 id=\"sec-lead\">Summary tables</h2>\n";
    for (const auto& t : in.lead_tables) h << t.html();
  }
  h << "<h2 id=\"sec-modes\">Swing modes</h2>\n"
    << table_by_id("modes").html() << figure_html(figure_by_file("figures/spectrum.png"))
    << "<h2 id=\"sec-shapers\">Shapers</h2>\n"
    << table_by_id("shapers").html() << figure_html(figure_by_file("figures/impulses.png"))
    << figure_html(figure_by_file("figures/sensitivity.png"))
    << "<h2 id=\"sec-nominal\">Nominal flight</h2>\n"
    << table_by_id("nominal").html() << figure_html(figure_by_file("figures/flight_path.png"))
    << figure_html(figure_by_file("figures/swing.png"))
    << "<h2 id=\"sec-statistics\">Statistics over (m, L)</h2>\n"
    << table_by_id("statistics").html() << figure_html(figure_by_file("figures/pce_vs_mc.png"))
    << table_by_id("indices").html() << figure_html(figure_by_file("figures/indices.png"))
    << "<h2 id=\"sec-heatmaps\">Heat maps over (m, L)</h2>\n"
    << table_by_id("heatmap_summary").html();
  for (const auto& f : heat_figures) h << figure_html(f);
  h << "<h2 id=\"sec-files\">Files</h2>\n<ul>\n<li><a href=\"report.json\">report.json</a></li>\n";
  for (const auto& t : tables) {
    h << "<li><a href=\"data/" << t.id << ".csv\">data/" << t.id << ".csv</a> — "
      << html_escape(t.title) << "</li>\n";
  }
  h << "</ul>\n<p class=\"files\">Figures drawn by gnuplot; each script is in "
       "<code>gnuplot/</code> and reruns from this directory.</p>\n</body></html>\n";
  write_file_atomic(path("index.html"), h.str());

  ReportResult result;
  result.json = std::move(jr);
  result.tables = std::move(tables);
  result.mc = std::move(mc);
  result.pce = std::move(pce);
  return result;
}

}  // namespace gsashape::app
