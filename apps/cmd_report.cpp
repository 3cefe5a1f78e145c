// gsashape report: a self-contained HTML report (figures by gnuplot, every
// number also as JSON and CSV) of the classic shapers over the uncertain
// inputs (mass, length and any --uncertain parameters), or of a `gsashape
// design` result for the user's own bounds.
#include <filesystem>
#include <optional>
#include <ostream>

#include "apps/cli.hpp"
#include "dynamics/scenario.hpp"
#include "apps/config_uq.hpp"
#include "apps/design_run.hpp"
#include "apps/distribution_spec.hpp"
#include "apps/config_flight.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/report/report.hpp"
#include "shaping/classic.hpp"

namespace gsashape::app::cmd_report {
namespace {

struct Options {
  std::string out = "report-out";
  std::string design, modes, title;
  UncertainFlags uncertain;
  std::optional<long> grid, mc_samples, pce_nodes, seed;
  unsigned threads = 0;
};

// Field access into a design result with one-line errors naming file and field.
struct DesignFile {
  std::string path;
  nlohmann::json j;

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw UsageError("--design = \"" + path + "\": field \"" + field + "\" " + what);
  }
  const nlohmann::json& at(const nlohmann::json& parent, const std::string& key,
                           const std::string& field) const {
    if (!parent.is_object() || !parent.contains(key)) {
      fail(field, "missing: expected a result written by gsashape design --out");
    }
    return parent.at(key);
  }
  std::vector<double> numbers(const nlohmann::json& v, const std::string& field) const {
    if (!v.is_array() || v.empty()) fail(field, "is not a non-empty array of numbers");
    if (v.size() > kMaxShaperImpulses) {
      fail(field, "has " + std::to_string(v.size()) + " entries: expected at most " +
                      std::to_string(kMaxShaperImpulses) + " impulses");
    }
    std::vector<double> out;
    for (const auto& x : v) {
      if (!x.is_number()) fail(field, "holds a non-number: expected numbers");
      out.push_back(x.get<double>());
    }
    return out;
  }
  std::string text(const nlohmann::json& v, const std::string& field) const {
    if (!v.is_string()) fail(field, "is not a string");
    return v.get<std::string>();
  }
};

dynamics::Shaper read_shaper(const DesignFile& f, const nlohmann::json& parent,
                             const std::string& field) {
  const auto& s = f.at(parent, "shaper", field);
  std::vector<double> times = f.numbers(f.at(s, "times", field + ".times"), field + ".times");
  std::vector<double> amplitudes =
      f.numbers(f.at(s, "amplitudes", field + ".amplitudes"), field + ".amplitudes");
  if (times.size() != amplitudes.size()) {
    f.fail(field, "has times and amplitudes of different lengths");
  }
  try {
    return dynamics::Shaper::from_keys(std::move(times), std::move(amplitudes));
  } catch (const std::invalid_argument& e) {
    f.fail(field, std::string("is not a valid shaper: ") + e.what());
  }
}

// Tables from the design result's own numbers (its estimator and its check),
// one Shapley column per input (Sh_m, Sh_L, then the others by key).
std::vector<Table> design_tables(const DesignFile& f, const std::vector<std::string>& inputs) {
  const auto& j = f.j;
  std::vector<Table> out;
  Table run{"design_run", "Design run", "From " + f.path + ".", {"item", "value"}, {}};
  auto add = [&](const std::string& name, const char* key) {
    if (!j.contains(key)) return;
    const auto& v = j.at(key);
    if (v.is_number())
      run.rows.push_back(
          {Cell::str(name), Cell::num(v.get<double>(), v.is_number_integer() ? 0 : 4)});
    else if (v.is_string())
      run.rows.push_back({Cell::str(name), Cell::str(v.get<std::string>())});
    else if (v.is_boolean())
      run.rows.push_back({Cell::str(name), Cell::str(v.get<bool>() ? "yes" : "no")});
  };
  add("status", "status");
  add("converged", "converged");
  add("feasible", "feasible");
  add("estimator", "estimator");
  add("algorithm", "algorithm");
  add("evaluations", "iterations");
  add("flights (design + check)", "flights");
  add("flights per evaluation", "flights_per_evaluation");
  add("wall time [s]", "wall_time_s");
  add("duration t_f [s]", "duration_s");
  if (j.contains("objective") && j["objective"].is_object()) {
    const auto& o = j["objective"];
    if (o.contains("expression") && o["expression"].is_string() && o.contains("value") &&
        o["value"].is_number()) {
      run.rows.push_back({Cell::str("objective " + o["expression"].get<std::string>()),
                          Cell::num(o["value"].get<double>())});
    }
  }
  out.push_back(run);

  std::vector<std::string> columns{"shaper", "estimator"};
  for (const char* o : {"R_α", "R_β"}) {
    columns.push_back(std::string("μ(") + o + ")");
    columns.push_back(std::string("σ(") + o + ")");
    for (const auto& name : inputs) {
      const std::string x = name == kMassInput ? "m" : name == kLengthInput ? "L" : name;
      columns.push_back("Sh_" + x + "(" + o + ")");
    }
  }
  Table stats{"design_statistics",
              "The design's own statistics [deg]",
              "As computed by gsashape design: its estimator for every shaper, and the "
              "independent check (quadrature or Monte Carlo) of the designed shaper.",
              columns,
              {}};
  auto row = [&](const std::string& name, const std::string& estimator,
                 const nlohmann::json& outputs) {
    std::vector<Cell> r{Cell::str(name), Cell::str(estimator)};
    for (const char* o : {"range_alpha_deg", "range_beta_deg"}) {
      const nlohmann::json empty = nlohmann::json::object();
      const auto& s = outputs.is_object() && outputs.contains(o) ? outputs.at(o) : empty;
      auto get = [&](const char* k) {
        return s.contains(k) && s[k].is_number() ? Cell::num(s[k].get<double>()) : Cell{};
      };
      auto sh = [&](const std::string& input) {
        return s.contains("shapley") && s["shapley"].is_object() && s["shapley"].contains(input) &&
                       s["shapley"][input].is_number()
                   ? Cell::num(s["shapley"][input].get<double>())
                   : Cell{};
      };
      r.push_back(get("mean"));
      r.push_back(get("std"));
      for (const auto& name : inputs) r.push_back(sh(name));
    }
    stats.rows.push_back(r);
  };
  const std::string est = j.contains("estimator") && j["estimator"].is_string()
                              ? j["estimator"].get<std::string>()
                              : "surrogate";
  if (j.contains("comparison") && j["comparison"].is_object()) {
    for (const char* k : {"none", "nonrobust", "robust", "minimax"}) {
      if (j["comparison"].contains(k)) row(k, est, j["comparison"][k]);
    }
  }
  if (j.contains("surrogate") && j["surrogate"].is_object() && j["surrogate"].contains("outputs")) {
    row("design", est, j["surrogate"]["outputs"]);
  }
  if (j.contains("check") && j["check"].is_object() && j["check"].contains("outputs")) {
    row("design", "mc check", j["check"]["outputs"]);
  }
  if (!stats.rows.empty()) out.push_back(stats);

  if (j.contains("constraints") && j["constraints"].is_array() && !j["constraints"].empty()) {
    Table c{"design_constraints",
            "The design's constraints",
            "Surrogate value and the "
            "independent check (holds: by the check's value, or within its CI for Monte Carlo).",
            {"constraint", "limit", "surrogate", "check", "holds"},
            {}};
    for (const auto& k : j["constraints"]) {
      if (!k.is_object()) continue;
      c.rows.push_back(
          {Cell::str(k.contains("name") && k["name"].is_string() ? k["name"].get<std::string>()
                                                                 : "?"),
           k.contains("limit") && k["limit"].is_number() ? Cell::num(k["limit"].get<double>())
                                                         : Cell{},
           k.contains("surrogate") && k["surrogate"].is_number()
               ? Cell::num(k["surrogate"].get<double>())
               : Cell{},
           k.contains("check") && k["check"].is_number() ? Cell::num(k["check"].get<double>())
                                                         : Cell{},
           Cell::str(k.contains("satisfied") && k["satisfied"].is_boolean()
                         ? (k["satisfied"].get<bool>() ? "yes" : "NO")
                         : "-")});
    }
    out.push_back(c);
  }
  return out;
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--out", opt->out,
                 "Report directory (default report-out/): index.html, "
                 "report.json, data/*.csv, figures/*.png, gnuplot/*.gp");
  sub.add_option("--design", opt->design,
                 "A result of `gsashape design --out FILE`: report its shaper against the "
                 "classic ones on its own bounds and modes");
  add_uncertain_flags(sub, opt->uncertain);  // not with --design, which has its own
  sub.add_option("--modes", opt->modes,
                 "Modes f:zeta,... of the classic shapers (default: identified, or the design's)");
  sub.add_option("--grid", opt->grid,
                 "Heat-map points per axis (default 15: 225 flights per shaper); the axes are "
                 "mass and length, or with more inputs the two largest Shapley effects");
  sub.add_option("--mc-samples", opt->mc_samples,
                 "Monte Carlo base size N per shaper (N 2^d flights for d inputs: 4N for two; "
                 "default 500)");
  sub.add_option("--pce-nodes", opt->pce_nodes,
                 "PCE Gauss points per input (default 10; nodes^d flights; for three or more "
                 "inputs a Sobol' regression design of 50 d flights when that exceeds 500)");
  sub.add_option("--seed", opt->seed, "Monte Carlo seed, one for every shaper (default 20251214)");
  sub.add_option("--title", opt->title, "Report title");
  sub.add_option("--threads", opt->threads,
                 "Worker threads of the flights (default 0 = all cores)");

  return [opt](const Context& ctx) {
    // Before the identification flight.
    check_output_dir("--out", opt->out, {{"--config", ctx.config_path}, {"--design", opt->design}});
    ReportOptions ro;
    ro.threads = opt->threads;
    if (opt->grid) ro.grid = check_report_grid("--grid", *opt->grid);
    if (opt->mc_samples) {
      ro.mc_samples = *opt->mc_samples;
      if (ro.mc_samples >= 2) check_mc_fits("--mc-samples", ro.mc_samples);
    }
    if (opt->pce_nodes) {
      ro.pce_nodes = *opt->pce_nodes;
      if (ro.pce_nodes > kMaxReportPceNodes) {
        throw UsageError("--pce-nodes = " + std::to_string(ro.pce_nodes) + ": expected 2 .. " +
                         std::to_string(kMaxReportPceNodes));
      }
    }
    if (opt->seed) ro.mc_seed = *opt->seed;
    validate_report_options(ro);  // before the identification flight
    ReportInput in{
        flight_scenario(ctx),       uncertain_inputs(ctx, opt->uncertain), {}, {}, {}, {}, {},
        nlohmann::json::object()};
    in.flight.plant.validate();
    std::optional<DesignFile> design;
    if (!opt->design.empty()) {
      if (!opt->uncertain.mass.empty() || !opt->uncertain.length.empty() ||
          !opt->uncertain.uncertain.empty()) {
        throw UsageError(
            "--mass/--length/--uncertain: expected none with --design (the design's inputs are "
            "used)");
      }
      design = DesignFile{opt->design, read_json_file("--design", opt->design)};
      if (!design->j.is_object()) design->fail("(top level)", "is not a JSON object");
      const auto gsa = read_shaper(*design, design->j, "shaper");
      const auto& inputs = design->at(design->j, "inputs", "inputs");
      // Mass and length first, as every command orders them, then the others by key.
      std::vector<std::string> names{kMassInput, kLengthInput};
      if (inputs.is_object()) {
        for (const auto& [key, value] : inputs.items()) {
          if (key != kMassInput && key != kLengthInput) names.push_back(key);
        }
      }
      std::vector<uq::Distribution> marginals;
      for (const auto& name : names) {
        const std::string field = "inputs." + name;
        const std::string spec = design->text(design->at(inputs, name, field), field);
        try {
          dynamics::canonical_parameter(name);
        } catch (const std::invalid_argument& e) {
          design->fail(field, e.what());
        }
        marginals.push_back(parse_distribution("--design " + field, spec));
      }
      in.inputs = uq::JointDistribution(names, marginals);
      if (opt->modes.empty() && design->j.contains("modes")) {
        const auto& jm = design->j["modes"];
        if (!jm.is_array() || jm.empty()) design->fail("modes", "is not a non-empty array");
        for (std::size_t k = 0; k < jm.size(); ++k) {
          const std::string field = "modes[" + std::to_string(k) + "]";
          const auto& m = jm[k];
          if (!m.is_object() || !m.contains("frequency_hz") || !m["frequency_hz"].is_number() ||
              !m.contains("damping_ratio") || !m["damping_ratio"].is_number()) {
            design->fail(field, "expected {\"frequency_hz\": number, \"damping_ratio\": number}");
          }
          shaping::Mode mode{m["frequency_hz"].get<double>(), m["damping_ratio"].get<double>()};
          try {
            mode.validate();
          } catch (const std::invalid_argument& e) {
            design->fail(field, e.what());
          }
          in.modes.modes.push_back(mode);
        }
        in.modes.source = "from " + opt->design;
      }
      in.shapers.push_back({"design", "GSA design", gsa});
      in.lead_tables = design_tables(*design, names);
      in.lead_html = "<p>Design result: <code>" + html_escape(opt->design) +
                     "</code>. Its shaper is flown here against the classic shapers built from "
                     "the same modes, on the same bounds.</p>\n";
      in.extra["design_result"] = design->j;
      if (ro.title == ReportOptions{}.title) ro.title = "gsashape design report";
    }
    if (!opt->modes.empty()) {
      in.modes = {parse_mode_list("--modes", opt->modes), "--modes"};
    } else if (in.modes.modes.empty()) {
      in.modes = identify_nominal_modes(ctx, in.flight);
    }
    const std::vector<shaping::NamedShaper> classic = shaping::classic_set(in.modes.modes);
    std::vector<ReportShaper> shapers{{"none", "P-PID (unshaped)", {}},
                                      {"nonrobust", "non-robust (ZV)", classic[0].shaper},
                                      {"robust", "robust (ZVD)", classic[1].shaper},
                                      {"minimax", "minimax", classic[2].shaper}};
    shapers.insert(shapers.end(), in.shapers.begin(), in.shapers.end());
    in.shapers = shapers;
    if (!opt->title.empty()) ro.title = opt->title;

    const ReportResult r = write_report(ctx, in, ro, opt->out);
    r.staged->commit();
    const std::string index = (std::filesystem::path(opt->out) / "index.html").string();
    if (ctx.json) {
      nlohmann::json j = r.json;
      j["out"] = opt->out;
      j["index"] = index;
      ctx.out << j.dump(2) << "\n";
    } else {
      for (const auto& t : r.tables) ctx.out << t.text() << "\n";
      ctx.out << "report written: " << index << "\n";
    }
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{
    {"report",
     "Write an HTML report with figures (gnuplot), JSON and CSV of the shapers over the "
     "uncertain inputs",
     "Examples:\n"
     "  gsashape report --out report/                  # classic shapers, default bounds\n"
     "  gsashape design --mass 0.5:2 --out result.json && gsashape report --design result.json\n"
     "  gsashape report --grid 25 --mc-samples 2500    # finer heat maps, the paper's MC size\n"
     "Needs gnuplot with the pngcairo terminal (Debian: gnuplot-nox); GSASHAPE_GNUPLOT\n"
     "overrides the program.\n",
     75, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_report
