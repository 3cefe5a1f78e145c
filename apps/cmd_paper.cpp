// gsashape paper: the paper's pipeline end to end on the configured setup
// (the embedded defaults are the paper's): identification, the classic
// shapers, Monte Carlo and PCE statistics of P-PID, non-robust, robust and
// minimax, the standard and the Shapley GSA designs, then the paper's Tables
// II to VI with this project's numbers beside the paper's, and the HTML report.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_uq.hpp"
#include "apps/design_run.hpp"
#include "shaping/design/flight_model.hpp"
#include "apps/config_flight.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/progress.hpp"
#include "apps/report/report.hpp"
#include "apps/report/plot.hpp"
#include "shaping/classic.hpp"
#include "uq/sensitivity.hpp"

namespace gsashape::app::cmd_paper {
namespace {

// ---- The paper's reported numbers (shared/spec/model.md §7 and the paper's
// Tables II, IV, VI), for the side-by-side tables. Not used in any computation.
namespace paper {
/// The paper's identified modes, unrounded as its switch times imply (spec §5).
constexpr const char* kModes = "0.56294:0.033,0.49667:0.0711";
constexpr std::size_t kImpulses = 9;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
/// Table II: switch times T_0..T_8 [s] and magnitudes A_0..A_8; NaN = no impulse.
struct ShaperColumn {
  double t[kImpulses], a[kImpulses];
};
constexpr ShaperColumn kNonRobust{{0, 0.8882, 1.0067, 1.8949, kNan, kNan, kNan, kNan, kNan},
                                  {0.2923, 0.2635, 0.2336, 0.2106, kNan, kNan, kNan, kNan, kNan}};
constexpr ShaperColumn kRobust{
    {0, 0.8882, 1.0067, 1.7764, 1.8949, 2.0134, 2.7831, 2.9016, 3.7898},
    {0.0854, 0.1540, 0.1366, 0.0694, 0.2462, 0.0546, 0.1110, 0.0984, 0.0444}};
constexpr ShaperColumn kMinimax{
    {0, 0.8882, 1.0067, 1.7764, 1.8949, 2.0134, 2.7831, 2.9016, 3.7898},
    {0.0777, 0.1234, 0.1234, 0.0777, 0.1956, 0.0777, 0.1234, 0.1234, 0.0777}};
/// Table IV: the GSA shapers.
constexpr ShaperColumn kStandardGsa{
    {0, 0.6579, 1.1374, 1.4381, 1.7447, 2.1806, 2.6691, 3.1736, 3.7898},
    {0.2175, 0.1519, 0.0920, 0.0812, 0.0879, 0.1207, 0.0956, 0.0914, 0.0618}};
constexpr ShaperColumn kShapleyGsa{
    {0, 0.2994, 0.3998, 0.9713, 1.5756, 2.3869, 2.7090, 3.2766, 3.7898},
    {0.1215, 0.1067, 0.0433, 0.1839, 0.1437, 0.1543, 0.0546, 0.0896, 0.1024}};
/// Tables III and V: mu(R_a), sigma(R_a), mu(R_b), sigma(R_b) [deg] per shaper,
/// in the order P-PID, non-robust, robust, minimax, standard GSA, Shapley GSA.
constexpr double kMoments[6][4] = {
    {15.7166, 1.6721, 31.4199, 3.4905}, {9.6368, 1.4922, 17.6050, 5.5046},
    {8.9806, 1.2422, 13.1290, 5.9510},  {8.7637, 1.2303, 12.5919, 6.3497},
    {7.8303, 0.8959, 4.7433, 0.6097},   {7.9743, 0.7807, 7.6740, 2.2978}};
/// Table VI: Sh_m(R_a), Sh_L(R_a), Sh_m(R_b), Sh_L(R_b) for standard, Shapley GSA.
constexpr double kShapley[2][4] = {{0.1090, 0.8850, 0.0256, 0.9932},
                                   {0.1969, 0.8500, -0.0178, 0.9640}};
}  // namespace paper

// Default Monte Carlo base size: the paper's 10,000 flights per shaper. With
// the two designs (each 300 PCE evaluations of 100 flights and a 10,000-flight
// check) the whole run is ~160,000 flights: ~5 min on 2 cores (docs/results.md).
constexpr long kDefaultMcSamples = 2500;

struct Options {
  std::string out = "paper-out";
  std::optional<std::string> reading;
  std::optional<long> mc_samples, grid, max_evaluations;
  bool quick = false;
  unsigned threads = 0;
  UncertainFlags uncertain;  ///< --mass, --length, --uncertain (empty: the config's)
};

// The name of the reading the flight is under ("custom" if the config mixes the settings).
std::string reading_name(const dynamics::FlightScenario& f) {
  for (const auto& name : dynamics::model_reading_names()) {
    const dynamics::ModelReading r = dynamics::model_reading(name);
    if (r.swing_angles == f.plant.swing_angles && r.actuation == f.plant.actuation &&
        r.attitude_setpoint == f.controller.attitude_setpoint) {
      return name;
    }
  }
  return "custom";
}

nlohmann::json reading_json(const dynamics::FlightScenario& f) {
  return {{"name", reading_name(f)},
          {"plant.swing_angles", dynamics::to_string(f.plant.swing_angles)},
          {"plant.actuation", dynamics::to_string(f.plant.actuation)},
          {"controller.attitude_setpoint", dynamics::to_string(f.controller.attitude_setpoint)}};
}

Cell opt_num(double v, int p = 4) { return std::isnan(v) ? Cell{} : Cell::num(v, p); }

// Impulse table: rows T_0..T_n, A_0..A_n; columns (ours, paper) per shaper.
Table impulse_table(const std::string& id, const std::string& title, const std::string& note,
                    const std::vector<std::string>& names,
                    const std::vector<dynamics::Shaper>& ours,
                    const std::vector<const paper::ShaperColumn*>& theirs) {
  Table t{id, title, note, {"entry"}, {}};
  for (const auto& n : names) {
    t.columns.push_back(n + " (this project)");
    t.columns.push_back(n + " (paper)");
  }
  std::size_t rows = paper::kImpulses;
  for (const auto& s : ours) rows = std::max(rows, s.size());
  for (int part = 0; part < 2; ++part) {
    for (std::size_t k = 0; k < rows; ++k) {
      std::vector<Cell> r{
          Cell::str((part == 0 ? "T_" : "A_") + std::to_string(k) + (part == 0 ? " [s]" : ""))};
      for (std::size_t c = 0; c < ours.size(); ++c) {
        const auto& v = part == 0 ? ours[c].times() : ours[c].amplitudes();
        r.push_back(k < v.size() ? Cell::num(v[k]) : Cell{});
        const double* p = part == 0 ? theirs[c]->t : theirs[c]->a;
        r.push_back(k < paper::kImpulses ? opt_num(p[k]) : Cell{});
      }
      t.rows.push_back(r);
    }
  }
  return t;
}

const char* kStatNames[4] = {"μ(R_α)", "σ(R_α)", "μ(R_β)", "σ(R_β)"};

double moment(const design::Estimate& e, int q) {
  const auto& s = e.outputs.at(q / 2);
  return q % 2 == 0 ? s.mean : s.std;
}
double moment_half_ci(const design::Estimate& e, int q) {
  const auto& s = e.outputs.at(q / 2);
  return uq::half_width(q % 2 == 0 ? s.mean_ci : s.std_ci);
}

// The columns of our estimates: the classic flights' own Monte Carlo and the
// standard design's PCE, or for the GSA designs their independent checks
// (quadrature by default, whose band is its error estimate, not a confidence
// interval) and their own estimators (a PCE, or a composite quadrature with an
// index constraint: the `auto` choice).
struct OursColumns {
  const char* value;
  const char* band;
  const char* own;
};
constexpr OursColumns kMcColumns{"MC (this project)", "± 95 % CI", "PCE (this project)"};
constexpr OursColumns kCheckColumns{"check (this project)", "± check's band",
                                    "estimator (this project)"};

// A design's estimator, as its result JSON says: "pce, 100 flights".
std::string estimator_label(const DesignOutcome& o) {
  return o.result.value("estimator", std::string("?")) + ", " +
         std::to_string(o.result.value("flights_per_evaluation", 0L)) + " flights";
}

// A design's check kind as its result JSON says ("quadrature", "mc"; empty: none).
std::string check_kind(const DesignOutcome& o) {
  return o.result.contains("check") ? o.result["check"].value("estimator", std::string())
                                    : std::string();
}

// What a design's check was: "composite Gauss quadrature, 320 flights" or
// "Monte Carlo, 10000 flights, seed 20251215".
std::string check_label(const DesignOutcome& o) {
  const std::string kind = check_kind(o);
  if (kind.empty()) return "no check";
  const auto& c = o.result["check"];
  std::string s = kind == "mc"           ? std::string("Monte Carlo")
                  : kind == "quadrature" ? std::string("composite Gauss quadrature")
                                         : kind;
  s += ", " + std::to_string(c.value("flights", 0L)) + " flights";
  if (c.contains("seed")) s += ", seed " + c["seed"].dump();
  return s;
}

Table moments_table(const std::string& id, const std::string& title, const std::string& note,
                    const std::vector<std::string>& names, const std::vector<int>& paper_rows,
                    const std::vector<const design::Estimate*>& mc,
                    const std::vector<const design::Estimate*>& pce,
                    const OursColumns& ours = kMcColumns) {
  Table t{id, title, note, {"shaper", "statistic", "paper", ours.value, ours.band, ours.own}, {}};
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (int q = 0; q < 4; ++q) {
      t.rows.push_back({Cell::str(names[i]), Cell::str(std::string(kStatNames[q]) + " [deg]"),
                        Cell::num(paper::kMoments[paper_rows[i]][q]), Cell::num(moment(*mc[i], q)),
                        Cell::num(moment_half_ci(*mc[i], q)), Cell::num(moment(*pce[i], q))});
    }
  }
  return t;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The runs of the paper: identification, classic shapers, both designs and
// the Monte Carlo statistics (in the order of Tables III and V: P-PID,
// non-robust, robust, minimax, standard GSA, Shapley GSA).
struct PaperRuns {
  dynamics::FlightScenario flight;
  uq::JointDistribution inputs;
  IdentifiedModes modes;
  std::vector<dynamics::Shaper> ours, from_paper;           ///< classic trio
  std::vector<dynamics::Shaper> seqs;                       ///< none + ours
  unsigned nodes = 0;                                       ///< the designs' PCE grid
  std::optional<DesignOutcome> standard, constrained;
  std::vector<design::Estimate> mc, pce;
  nlohmann::json timings = nlohmann::json::object();
};

const std::vector<std::string> kKeys{"none", "nonrobust", "robust", "minimax"};
const std::vector<std::string> kLabels{"P-PID (unshaped)", "non-robust (ZV)", "robust (ZVD)",
                                       "minimax"};

std::vector<dynamics::Shaper> classic(const std::vector<shaping::Mode>& m) {
  std::vector<dynamics::Shaper> out;
  for (const auto& s : shaping::classic_set(m)) out.push_back(s.shaper);
  return out;
}

PaperRuns run_paper(const Context& ctx, const Options& opt, long mc_samples, long seed) {
  PaperRuns p{flight_scenario(ctx), uncertain_inputs(ctx, opt.uncertain), {}, {}, {}, {}, 0, {}, {},
              {}, {}, nlohmann::json::object()};
  const auto& names = p.inputs.names();
  if (names.size() < 2 || names[0] != "mass" || names[1] != "length") {
    // Tables VI and the Shapley design's constraint Sh_L(R_α) <= 0.85 name them.
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw UsageError("paper inputs = (" + list +
                     "): expected mass and length first (the paper's two), then any others");
  }
  // 1. Identification.
  auto t0 = std::chrono::steady_clock::now();
  p.flight.plant.validate();
  p.modes = identify_nominal_modes(ctx, p.flight);
  p.timings["identification_s"] = seconds_since(t0);

  // 2. Classic shapers from the identified modes, and from the paper's.
  p.ours = classic(p.modes.modes);
  p.from_paper = classic(parse_mode_list("paper modes", paper::kModes));

  // 3. The standard and the Shapley GSA designs (each also estimates the
  // classic shapers with its PCE, and checks its shaper by Monte Carlo).
  DesignRequest base;
  base.config = ctx.config.get<DesignConfig>();
  base.config.modes.clear();  // identified, as above
  base.config.check_flights = 4 * mc_samples;
  if (opt.quick) {
    base.config.nodes = 4;
    base.config.max_evaluations = 8;
  }
  if (opt.max_evaluations) base.config.max_evaluations = *opt.max_evaluations;
  base.print_text = false;
  base.threads = opt.threads;
  base.uncertain = opt.uncertain;
  p.nodes = base.config.nodes;
  DesignRequest shapley = base;
  shapley.shapley_limits = {"L:alpha:0.85"};
  shapley.comparison = false;
  t0 = std::chrono::steady_clock::now();
  if (ctx.progress) ctx.err << "gsashape paper: standard GSA design\n";
  p.standard = run_design(ctx, base);
  p.timings["standard_design_s"] = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (ctx.progress) ctx.err << "gsashape paper: Shapley GSA design (Sh_L(R_α) <= 0.85)\n";
  p.constrained = run_design(ctx, shapley);
  p.timings["shapley_design_s"] = seconds_since(t0);

  // 4. Monte Carlo statistics of the unshaped and classic flights (the GSA
  // shapers' are their designs' independent checks).
  t0 = std::chrono::steady_clock::now();
  const auto model = design::shaped_flight_model(p.flight, p.inputs.names());
  p.seqs = {dynamics::Shaper()};  // unshaped
  p.seqs.insert(p.seqs.end(), p.ours.begin(), p.ours.end());
  for (std::size_t i = 0; i < 4; ++i) {
    p.mc.push_back(
        mc_statistics(ctx, model, p.inputs, p.seqs[i], kLabels[i], mc_samples, seed, opt.threads));
    p.pce.push_back(p.standard->table.at(i).second);  // same order: none, nonrobust, robust, minimax
  }
  p.mc.push_back(*p.standard->check);
  p.mc.push_back(*p.constrained->check);
  p.pce.push_back(p.standard->design.estimate);
  p.pce.push_back(p.constrained->design.estimate);
  p.timings["monte_carlo_s"] = seconds_since(t0);
  return p;
}

// "standard: <label of the standard design>; Shapley: <of the Shapley design>".
template <class Label>
std::string per_design(const PaperRuns& p, Label&& label) {
  return "standard: " + label(*p.standard) + "; Shapley: " + label(*p.constrained);
}

Table shapley_table(const PaperRuns& p) {
  Table t{"table_VI",
          "Table VI: Shapley effects of the GSA shapers",
          "Sh_m: payload mass, Sh_L: cable length (the paper's two inputs; any other is named by "
          "its key and has no paper value). Check: the designs' independent checks (" +
              per_design(p, check_label) + "); estimator: the design's own (" +
              per_design(p, estimator_label) +
              "), analytic from its coefficients or weights. The Shapley design's constraint is "
              "Sh_L(R_α) <= 0.85.",
          {"shaper", "effect", "paper", kCheckColumns.value, kCheckColumns.band,
           kCheckColumns.own},
          {}};
  const auto& names = p.inputs.names();
  auto symbol = [&](std::size_t in) {
    return in == 0 ? std::string("m") : in == 1 ? std::string("L") : names[in];
  };
  for (int d = 0; d < 2; ++d) {
    const auto& m = p.mc[4 + d];
    const auto& e = p.pce[4 + d];
    for (std::size_t o = 0; o < 2; ++o) {
      for (std::size_t in = 0; in < names.size(); ++in) {
        const double half = m.outputs[o].shapley_ci.size() > in
                                ? 0.5 * m.outputs[o].shapley_ci[in].width()
                                : std::numeric_limits<double>::quiet_NaN();
        const std::string name = "Sh_" + symbol(in) + (o == 0 ? "(R_α)" : "(R_β)");
        // kShapley's columns: Sh_m(R_α), Sh_L(R_α), Sh_m(R_β), Sh_L(R_β).
        t.rows.push_back({Cell::str(d == 0 ? "standard GSA" : "Shapley GSA"), Cell::str(name),
                          in < 2 ? Cell::num(paper::kShapley[d][2 * o + in]) : Cell{},
                          Cell::num(m.outputs[o].shapley[in]), opt_num(half),
                          Cell::num(e.outputs[o].shapley[in])});
      }
    }
  }
  return t;
}

Table designs_table(const Context& ctx, const PaperRuns& p) {
  Table t{"designs",
          "The two design runs",
          "Objective E[R_α] + E[R_β] by the design's estimator; "
          "constraint values by it and by the independent check (quadrature by default).",
          {"design", "status", "evaluations", "flights", "wall time [s]", "objective (estimator)",
           "objective (check)", "constraint Sh_L(R_α) (estimator)", "(check)", "holds"},
          {}};
  for (const auto* d : {&*p.standard, &*p.constrained}) {
    const bool standard = d == &*p.standard;
    const auto& j = d->result;
    const bool has_c = !j["constraints"].empty();
    t.rows.push_back(
        {Cell::str(standard ? "standard GSA" : "Shapley GSA"),
         Cell::str(j["status"].get<std::string>()), Cell::num(j["iterations"].get<double>(), 0),
         Cell::num(j["flights"].get<double>(), 0), Cell::num(j["wall_time_s"].get<double>(), 1),
         Cell::num(j["objective"]["value"].get<double>()),
         Cell::num(j["check"]["objective"].get<double>()),
         has_c ? Cell::num(j["constraints"][0]["surrogate"].get<double>()) : Cell{},
         has_c ? Cell::num(j["constraints"][0]["check"].get<double>()) : Cell{},
         Cell::str(has_c ? (j["constraints"][0]["satisfied"].get<bool>() ? "yes" : "NO") : "-")});
    if (!d->design.converged || !d->design.feasible) {
      // The status says which test stopped it ("stopped: ...", "converged: ...").
      const bool c = d->design.converged, f = d->design.feasible;
      ctx.err << "gsashape paper: warning: the " << (standard ? "standard" : "Shapley")
              << " design " << (f ? "" : c ? "is infeasible" : "is infeasible and ")
              << (c ? "" : "did not converge") << " (" << d->design.status << ")\n";
    }
  }
  return t;
}

// The paper's Tables II to VI and the design runs, beside the paper's numbers.
std::vector<Table> paper_tables(const Context& ctx, const PaperRuns& p, long mc_samples,
                                long seed) {
  const auto& mc = p.mc;
  const auto& pce = p.pce;
  const std::size_t runs =
      uq::model_runs(static_cast<std::size_t>(mc_samples), p.inputs.dimension(), true);
  const std::string mc_note = "MC: N = " + std::to_string(mc_samples) + " (" +
                              std::to_string(runs) + " flights per shaper), pick-freeze";
  std::vector<Table> tables;
  tables.push_back(impulse_table(
      "table_II", "Table II: classic shapers from the paper's modes",
      std::string("This project's shapers built from the paper's modes ") + paper::kModes +
          " (f [Hz]:ζ) beside the paper's printed values. The shapers flown below use this "
          "model's identified modes instead (see Shapers).",
      {"non-robust", "robust", "minimax"}, p.from_paper,
      {&paper::kNonRobust, &paper::kRobust, &paper::kMinimax}));
  tables.push_back(moments_table(
      "table_III", "Table III: mean and standard deviation, P-PID and classic shapers",
      mc_note + ", seed " + std::to_string(seed) + "; PCE: the design's " +
          std::to_string(p.nodes) + "x" + std::to_string(p.nodes) +
          " Gauss grid. Shapers from this model's identified modes.",
      {"P-PID", "non-robust", "robust", "minimax"}, {0, 1, 2, 3}, {&mc[0], &mc[1], &mc[2], &mc[3]},
      {&pce[0], &pce[1], &pce[2], &pce[3]}));
  tables.push_back(impulse_table(
      "table_IV", "Table IV: the GSA shapers",
      "t_f = this model's robust duration (" + Cell::num(p.ours[1].duration()).format() +
          " s; the paper's 3.7898 s comes from its modes).",
      {"standard GSA", "Shapley GSA"}, {p.standard->design.shaper, p.constrained->design.shaper},
      {&paper::kStandardGsa, &paper::kShapleyGsa}));
  tables.push_back(moments_table(
      "table_V", "Table V: mean and standard deviation, GSA shapers",
      "Check: each design's independent check on nodes apart from its own (" +
          per_design(p, check_label) + "); estimator: the design's own at its optimum (" +
          per_design(p, estimator_label) + ").",
      {"standard GSA", "Shapley GSA"}, {4, 5}, {&mc[4], &mc[5]}, {&pce[4], &pce[5]},
      kCheckColumns));
  tables.push_back(shapley_table(p));
  tables.push_back(designs_table(ctx, p));
  return tables;
}

// The report of the paper's run (its own MC for none/classic is not repeated: given).
ReportInput report_input(const PaperRuns& p, const Options& opt, std::vector<Table> tables,
                         long mc_samples, long seed) {
  ReportInput in{p.flight, p.inputs, p.modes, {}, {}, std::move(tables), {},
                 nlohmann::json::object()};
  for (std::size_t i = 0; i < 4; ++i) in.shapers.push_back({kKeys[i], kLabels[i], p.seqs[i]});
  in.shapers.push_back({"gsa", "standard GSA", p.standard->design.shaper});
  in.shapers.push_back({"gsa_shapley", "Shapley GSA", p.constrained->design.shaper});
  for (std::size_t i = 0; i < 4; ++i) {
    in.given.push_back({p.mc[i], p.pce[i],
                        "N = " + std::to_string(mc_samples) + ", seed " + std::to_string(seed),
                        "standard design's PCE"});
  }
  for (const DesignOutcome* o : {&*p.standard, &*p.constrained}) {
    const std::size_t i = in.given.size();
    // The tables' estimator names: "quadrature check" and "PCE" or "quadrature".
    const std::string check = check_kind(*o);
    const std::string own = o->result.value("estimator", std::string("pce"));
    in.given.push_back({p.mc[i], p.pce[i], "design check: " + check_label(*o),
                        "the design's estimator: " + estimator_label(*o),
                        (check == "mc" ? std::string(design::kMcName) : check) + " check",
                        own == "pce" ? std::string(design::kPceName) : own});
  }
  const std::string reading =
      "model reading " + reading_name(p.flight) +
      ": plant.swing_angles = " + dynamics::to_string(p.flight.plant.swing_angles) +
      ", plant.actuation = " + dynamics::to_string(p.flight.plant.actuation) +
      ", controller.attitude_setpoint = " +
      dynamics::to_string(p.flight.controller.attitude_setpoint) + "; docs/results.md";
  in.lead_html =
      "<p>The paper's pipeline on its setup (" + reading + "): "
      "modes identified from the nominal flight, classic shapers, Monte Carlo and PCE "
      "statistics, the standard and the Shapley GSA designs. The summary tables put the "
      "paper's printed numbers beside this project's. " +
      std::string(opt.quick ? "<strong>Quick run: tiny samples, the numbers are not "
                              "meaningful.</strong>"
                            : "") +
      "</p>\n";
  nlohmann::json paper_numbers{
      {"modes", paper::kModes},
      {"moments_order", {"P-PID", "nonrobust", "robust", "minimax", "standard_gsa", "shapley_gsa"}},
      {"moments", paper::kMoments},
      {"shapley", paper::kShapley}};
  in.extra["paper_reported"] = paper_numbers;
  in.extra["designs"] = {{"standard", p.standard->result}, {"shapley", p.constrained->result}};
  return in;
}

void print_text(std::ostream& o, const Options& opt, const PaperRuns& p,
                const ReportResult& report, const nlohmann::json& j) {
  o << "gsashape paper" << (opt.quick ? " (--quick: tiny samples, not meaningful)" : "")
    << "\n\nModel reading " << reading_name(p.flight)
    << ": plant.swing_angles = " << dynamics::to_string(p.flight.plant.swing_angles)
    << ", plant.actuation = " << dynamics::to_string(p.flight.plant.actuation)
    << ", controller.attitude_setpoint = "
    << dynamics::to_string(p.flight.controller.attitude_setpoint) << "\n\nModes " << p.modes.source
    << ":\n";
  for (const auto& m : p.modes.modes) {
    o << "  f = " << Cell::num(m.frequency_hz).format()
      << " Hz, zeta = " << Cell::num(m.damping_ratio).format() << "\n";
  }
  o << "\n";
  for (const auto& t : report.tables) o << t.text() << "\n";
  o << "timings [s]:";
  for (auto it = p.timings.begin(); it != p.timings.end(); ++it) {
    o << " " << it.key() << " " << Cell::num(it.value().get<double>(), 1).format();
  }
  o << "\nwritten: " << opt.out << "/results.json, " << opt.out << "/data/*.csv, "
    << j["index"].get<std::string>() << "\n";
}

// The config with --reading's three settings over the file's (flags override the config).
AppConfig reading_config(const AppConfig& config, const std::string& name) {
  dynamics::ModelReading reading;
  try {
    reading = dynamics::model_reading(name);
  } catch (const std::invalid_argument&) {
    throw UsageError("--reading = \"" + name + "\": expected spec, literal or level");
  }
  dynamics::PlantParams plant = config.get<dynamics::PlantParams>();
  dynamics::ControllerParams controller = config.get<dynamics::ControllerParams>();
  dynamics::apply_reading(reading, plant, controller);
  return config.with(plant).with(controller);
}

int run_study(const Context& ctx, const Options& opt);

int run(const Context& base, const Options& opt) {
  if (!opt.reading) return run_study(base, opt);
  const AppConfig config = reading_config(base.config, *opt.reading);
  return run_study(Context{config, base.json, base.progress, base.out, base.err, base.config_path},
                   opt);
}

int run_study(const Context& ctx, const Options& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  require_gnuplot();  // the report needs it: fail before the long run
  check_output_dir("--out", opt.out, {{"--config", ctx.config_path}});
  const long mc_samples = opt.mc_samples.value_or(opt.quick ? 16 : kDefaultMcSamples);
  if (mc_samples < 2) {
    throw UsageError("--mc-samples = " + std::to_string(mc_samples) + ": expected >= 2");
  }
  check_mc_fits("--mc-samples", mc_samples);
  if (opt.grid) check_report_grid("--grid", *opt.grid);
  const long seed = static_cast<long>(ctx.config.get<McConfig>().seed);
  PaperRuns p = run_paper(ctx, opt, mc_samples, seed);
  std::vector<Table> tables = paper_tables(ctx, p, mc_samples, seed);

  // 6. The report.
  const auto t0 = std::chrono::steady_clock::now();
  ReportOptions ro;
  ro.title = "gsashape paper: uncertainty-aware input shaping, the paper's study";
  ro.mc_samples = mc_samples;
  ro.mc_seed = seed;
  ro.pce_nodes = p.nodes;
  ro.grid = opt.grid.value_or(opt.quick ? 4 : 15);
  ro.threads = opt.threads;
  ReportResult report =
      write_report(ctx, report_input(p, opt, tables, mc_samples, seed), ro, opt.out);
  p.timings["report_s"] = seconds_since(t0);
  p.timings["total_s"] = seconds_since(t_start);

  nlohmann::json j = report.json;
  j["reading"] = reading_json(p.flight);
  j["quick"] = opt.quick;
  j["mc_samples"] = mc_samples;
  j["timings"] = p.timings;
  j["out"] = opt.out;
  j["index"] = (std::filesystem::path(opt.out) / "index.html").string();
  nlohmann::json jt = nlohmann::json::object();
  for (const auto& t : tables) jt[t.id] = t.json();
  j["paper_tables"] = jt;
  write_file_atomic((std::filesystem::path(report.staged->path()) / "results.json").string(),
                    j.dump(2) + "\n");
  report.staged->commit();
  if (ctx.json) {
    ctx.out << j.dump(2) << "\n";
  } else {
    print_text(ctx.out, opt, p, report, j);
  }
  return kExitSuccess;
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--out", opt->out,
                 "Output directory (default paper-out/): results.json, every table as CSV, the "
                 "HTML report (index.html)");
  sub.add_option("--mc-samples", opt->mc_samples,
                 "Monte Carlo base size N of the statistics tables: N 2^d flights per shaper (4N for "
                 "the paper's two inputs; default 2500 = 10,000 flights, as the paper), and of the "
                 "designs' independent check when it is Monte Carlo ([design] check = \"mc\"; the "
                 "default check is a composite Gauss quadrature of 320 flights)");
  sub.add_option("--grid", opt->grid, "Heat-map points per input (default 15)");
  sub.add_option("--reading", opt->reading,
                 "Model reading: spec (rx_ry, thrust, tracking), literal (ry_rx, inertial_force, "
                 "tracking) or level (ry_rx, inertial_force, level); sets plant.swing_angles, "
                 "plant.actuation and controller.attitude_setpoint over the config's (default: "
                 "the config's, i.e. spec; docs/results.md)");
  sub.add_option("--max-evaluations", opt->max_evaluations,
                 "Estimator evaluations of each design (default [design] max_evaluations, 300)");
  sub.add_option("--threads", opt->threads,
                 "Worker threads of the flights (default 0 = all cores)");
  add_uncertain_flags(sub, opt->uncertain);
  sub.add_flag("--quick", opt->quick,
               "A much smaller run for smoke tests: 4x4 PCE grid, 8 design evaluations, "
               "N = 16, 4x4 heat maps; the numbers are not meaningful");
  return [opt](const Context& ctx) { return run(ctx, *opt); };
}

const CommandRegistrar kReg{
    {"paper",
     "Run the paper's study end to end: modes, shapers, MC and PCE statistics, GSA "
     "designs, Tables II-VI beside the paper's, HTML report",
     "Examples:\n"
     "  gsashape paper                      # the full study, ~5 min on 2 cores\n"
     "  gsashape paper --quick --out smoke  # seconds; numbers not meaningful\n"
     "  gsashape paper --mc-samples 1000 --json > paper.json\n"
     "  gsashape paper --reading literal --out paper-literal\n"
     "  gsashape paper --uncertain plant.uav_mass=uniform:2.7:3.3 --out paper-uav  # a third input\n"
     "Needs gnuplot (Debian: gnuplot-nox) for the report's figures.\n",
     5, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_paper
