// gsashape study: how many flights a surrogate needs. For each shaper, a
// reference (adaptive composite quadrature or large Monte Carlo), then tensor,
// Smolyak, regression, Monte Carlo and multi-element estimates of mean, std,
// Sobol indices and Shapley effects of R_alpha and R_beta, their errors
// against the reference as a function of flights, LOO against true errors,
// 1-D sweeps that locate the kinks of R, and the target check.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "apps/config_uq.hpp"
#include "apps/flight_cache.hpp"
#include "apps/format.hpp"
#include "shaping/design/flight_model.hpp"
#include "apps/config_flight.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "dynamics/shaper.hpp"
#include "shaping/classic.hpp"
#include "surrogate/study/study.hpp"

namespace gsashape::app::cmd_study {
namespace {

namespace fs = std::filesystem;

// A kink shows as a jump of the extremum's time to another swing peak; peaks
// are half a period (>= 0.45 s at the fastest mode, ~1.1 Hz) apart, while the
// time of one peak drifts by ~0.01 s between neighbouring sweep points.
constexpr double kKinkJumpSeconds = 0.2;
constexpr double kTraceInterval = 0.005;  // [s] resolution of the extremum times

struct Options {
  std::vector<std::string> shaper_files;
  std::string modes, cache, out, figures;
  UncertainFlags uncertain;  ///< --mass, --length, --uncertain
  std::string reference = "quadrature";
  std::optional<long long> reference_flights;
  unsigned reference_level = 5;
  double reference_tolerance = 1e-4;
  unsigned max_points = 12, smolyak_level = 5, max_degree = 14, replications = 5;
  std::vector<long long> sizes = {16, 32, 64, 128, 256};
  std::vector<double> split = {0.5};
  std::vector<double> reference_breaks = {0.5};
  unsigned element_points = 8;
  long long seed = 1;
  unsigned sweep_points = 161;
  unsigned threads = 0;
  bool quick = false;
  std::optional<double> duration, rtol, atol;
  bool duration_alias = false;
};

struct NamedShaper {
  std::string name;
  std::optional<dynamics::Shaper> shaper;  ///< none: unshaped
};

nlohmann::json record_json(const study::StatisticsRecord& r,
                           const std::vector<std::string>& inputs) {
  nlohmann::json j{{"mean", number(r.mean)},
                   {"std", number(r.std)},
                   {"sobol_first", per_input(inputs, r.sobol_first)},
                   {"sobol_total", per_input(inputs, r.sobol_total)},
                   {"shapley", per_input(inputs, r.shapley)}};
  // Monte Carlo's intervals, each index kind by its widest (NaN when none).
  auto widest = [](const std::vector<uq::Interval>& v) {
    double h = 0.0;
    for (const auto& i : v) h = std::max(h, i.width() / 2.0);
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : h;
  };
  if (r.mean_ci && r.std_ci) {
    j["mean_ci_halfwidth"] = r.mean_ci->width() / 2.0;
    j["std_ci_halfwidth"] = r.std_ci->width() / 2.0;
    j["sobol_first_ci_halfwidth"] = number(widest(r.sobol_first_ci));
    j["sobol_total_ci_halfwidth"] = number(widest(r.sobol_total_ci));
    j["shapley_ci_halfwidth"] = number(widest(r.shapley_ci));
  }
  return j;
}

// The sweeps of the kink check, one per input: cable length (the kinks' input
// in the paper's problem) with `points`, every other input with half as many;
// the other inputs at their centre.
std::vector<study::Sweep> kink_sweeps(const dynamics::FlightScenario& setup,
                                      const uq::JointDistribution& inputs, unsigned points,
                                      unsigned threads) {
  const uq::Model model = design::extremes_flight_model(setup, inputs.names(), kTraceInterval);
  study::SweepOptions so;
  so.time_columns = {{2, 3}, {4, 5}};  // t_max, t_min of R_alpha; of R_beta
  so.jump = kKinkJumpSeconds;
  so.batch.threads = threads;
  std::vector<study::Sweep> sweeps;
  const auto& names = inputs.names();
  std::vector<std::size_t> order;  // length first, then the others in their order
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "length") order.insert(order.begin(), i);
    else order.push_back(i);
  }
  for (std::size_t input : order) {
    so.input = input;
    so.points = names[input] == "length" ? points : (points + 1) / 2;
    study::Sweep s = study::kink_sweep(model, inputs, so);
    if (!s.ok()) throw ComputationError("kink " + s.message);
    sweeps.push_back(std::move(s));
  }
  return sweeps;
}

// The values of the other inputs of a sweep, "name = value, ...".
std::string held_inputs(const study::Sweep& s, const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i == s.index) continue;
    out += (out.empty() ? "" : ", ") + names[i] + " = " + fmt(s.centre(static_cast<Eigen::Index>(i)));
  }
  return out;
}

// The index of input `name`, or none.
std::optional<std::size_t> input_index(const uq::JointDistribution& inputs, const std::string& name) {
  const auto& names = inputs.names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  return std::nullopt;
}

std::string errors_csv(const std::vector<study::ErrorRow>& rows) {
  std::ostringstream o;
  o << "method,design,flights,output,replications,mean_error,std_error,sobol_first_error,"
       "sobol_total_error,shapley_error,loo_error,true_error,shapley_min,shapley_sum,degree,"
       "terms,mean,std\n";
  for (const auto& r : rows) {
    o << r.method << "," << r.design << "," << r.runs << ","
      << design::flight_outputs()[r.output] << "," << r.replications << "," << fmt(r.mean_error) << ","
      << fmt(r.std_error) << "," << fmt(r.first_error) << "," << fmt(r.total_error) << ","
      << fmt(r.shapley_error) << "," << fmt(r.loo_error) << "," << fmt(r.true_error) << ","
      << fmt(r.shapley_min) << "," << fmt(r.shapley_sum) << "," << r.degree << "," << r.terms << ","
      << fmt(r.estimate.mean) << "," << fmt(r.estimate.std) << "\n";
  }
  return o.str();
}

// One figure per statistic group, each a pair of log-log panels (R_alpha, R_beta), one
// curve per (method, design); data files per curve under DIR/plot/.
void write_figures(const std::string& out_dir, const std::string& fig_dir,
                   const std::string& shaper, const std::vector<study::ErrorRow>& rows,
                   const std::vector<study::Sweep>& sweeps, const std::vector<std::string>& names) {
  const fs::path data = fs::path(out_dir) / "plot";
  std::error_code ec;
  fs::create_directories(data, ec);
  fs::create_directories(fig_dir, ec);
  if (ec) throw UsageError("--figures = " + fig_dir + ": expected a writable directory");
  std::vector<std::pair<std::string, std::string>> curves;
  for (const auto& r : rows) {
    const auto c = std::make_pair(r.method, r.design);
    if (std::find(curves.begin(), curves.end(), c) == curves.end()) curves.push_back(c);
  }
  auto curve_file = [&](const std::pair<std::string, std::string>& c, std::size_t out) {
    std::string d = c.second;
    std::replace(d.begin(), d.end(), ':', '_');
    return (data / (shaper + "_" + c.first + "_" + d + "_" + std::to_string(out) + ".dat"))
        .string();
  };
  for (const auto& c : curves) {
    for (std::size_t out = 0; out < 2; ++out) {
      std::ostringstream o;
      o << "# flights mean_err std_err sobol_err shapley_err loo true\n";
      for (const auto& r : rows) {
        if (r.method != c.first || r.design != c.second || r.output != out || !r.message.empty()) {
          continue;
        }
        o << r.runs << " " << fmt(r.mean_error) << " " << fmt(r.std_error) << " "
          << fmt(std::max(r.first_error, r.total_error)) << " " << fmt(r.shapley_error) << " "
          << fmt(r.loo_error) << " " << fmt(r.true_error) << "\n";
      }
      write_file_atomic(curve_file(c, out), o.str());
    }
  }
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,560 font ',10'\nset datafile missing 'nan'\n"
       "set termoption noenhanced\nset logscale xy\nset grid\nset key outside right top\n"
       "set format y '%.0e'\n";
  const std::vector<std::string> titles{"R_alpha", "R_beta"};
  struct Group {
    std::string file, column, ylabel;
  };
  const std::vector<Group> groups{
      {"mean", "2", "relative error of the mean"},
      {"std", "3", "relative error of the std"},
      {"sobol", "4", "max_i |error| of S_i and S_{Ti}"},
      {"shapley", "5", "max_i |error| of Sh_i"},
  };
  auto label = [](const std::pair<std::string, std::string>& c) {
    return c.first + " (" + c.second + ")";
  };
  for (const auto& grp : groups) {
    g << "set output '"
      << (fs::path(fig_dir) / ("accuracy_" + shaper + "_" + grp.file + ".png")).string()
      << "'\nset multiplot layout 1,2 title '" << shaper << ": " << grp.ylabel
      << " against flights'\n";
    for (std::size_t out = 0; out < 2; ++out) {
      g << "set title '" << titles[out] << "'\nset xlabel 'flights'\nset ylabel '" << grp.ylabel
        << "'\nplot ";
      for (std::size_t k = 0; k < curves.size(); ++k) {
        g << (k ? ", \\\n  " : "") << "'" << curve_file(curves[k], out)
          << "' using 1:" << grp.column << " with linespoints title '" << label(curves[k]) << "'";
      }
      g << "\n";
    }
    g << "unset multiplot\n";
  }
  // LOO against the true error (both relative mean-square errors).
  g << "set output '" << (fs::path(fig_dir) / ("accuracy_" + shaper + "_loo.png")).string()
    << "'\nset multiplot layout 1,2 title '" << shaper
    << ": leave-one-out error against the true (held-out) error'\n";
  for (std::size_t out = 0; out < 2; ++out) {
    g << "set title '" << titles[out]
      << "'\nset xlabel 'true relative mean-square error'\nset ylabel 'LOO error'\nplot x title "
         "'LOO = true' with lines dt 2 lc 'black'";
    for (const auto& c : curves) {
      if (c.first == "mc" || c.first == "smolyak") continue;
      g << ", \\\n  '" << curve_file(c, out) << "' using 7:6 with points title '" << label(c)
        << "'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  // The sweeps: R along each input with the detected kinks.
  if (!sweeps.empty()) {
    g << "set output '" << (fs::path(fig_dir) / ("accuracy_" + shaper + "_sweep.png")).string()
      << "'\nunset logscale\nset format y '%g'\nset multiplot layout 1," << sweeps.size()
      << " title '" << shaper
      << ": swing ranges along 1-D sweeps, kinks (jumps of the extremum time) marked'\n";
    for (std::size_t k = 0; k < sweeps.size(); ++k) {
      const auto& s = sweeps[k];
      const std::string f = (data / (shaper + "_sweep_" + s.input + ".dat")).string();
      std::ostringstream o;
      o << "# " << s.input << " R_alpha R_beta t_max_a t_min_a t_max_b t_min_b\n";
      for (Eigen::Index i = 0; i < s.values.size(); ++i) {
        o << fmt(s.values(i));
        for (Eigen::Index c = 0; c < s.outputs.cols(); ++c) o << " " << fmt(s.outputs(i, c));
        o << "\n";
      }
      write_file_atomic(f, o.str());
      const char* unit = s.input == "mass" ? " [kg]" : s.input == "length" ? " [m]" : "";
      g << "set title 'sweep in " << s.input << " at " << held_inputs(s, names)
        << "'\nset xlabel '" << s.input << unit
        << "'\nset ylabel 'R [deg]'\nunset arrow\n";
      for (std::size_t out = 0; out < 2; ++out) {
        for (double at : s.kinks[out]) {
          g << "set arrow from " << at << ", graph 0 to " << at << ", graph 1 nohead dt 3 lc "
            << (out ? "'blue'" : "'red'") << "\n";
        }
      }
      g << "plot '" << f
        << "' using 1:2 with lines lc 'red' title 'R_alpha', '' using 1:3 with "
           "lines lc 'blue' title 'R_beta'\n";
    }
    g << "unset multiplot\n";
  }
  const std::string script = (data / (shaper + "_figures.gp")).string();
  write_file_atomic(script, g.str());
  const std::string cmd = "gnuplot '" + script + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    throw ComputationError("gnuplot failed on " + script + " (is gnuplot-nox installed?)");
  }
}

std::vector<unsigned> range_from(unsigned lo, unsigned hi) {
  std::vector<unsigned> v;
  for (unsigned n = lo; n <= hi; ++n) v.push_back(n);
  return v;
}

// The study option behind each flag, for library messages in flag terms.
const std::pair<const char*, const char*> kFlagOfField[] = {
    {"reference.breaks", "--reference-breaks"},
    {"reference.tolerance", "--reference-tolerance"},
    {"reference.mc_runs", "--reference-flights"},
    {"reference.max_runs", "--reference-flights"},
    {"reference.max_level", "--reference-level"},
    {"tensor_points", "--max-points"},
    {"smolyak_max_level", "--smolyak-level"},
    {"design_sizes", "--sizes"},
    {"max_degree", "--max-degree"},
    {"replications", "--replications"},
    {"split_at", "--split"},
    {"element_points", "--element-points"},
};

// The flag ranges that shape the option lists (grids 2..N) or have no
// library field (the seed's sign, the sweeps, where the figures go).
void check_flags(const Options& o) {
  if (o.max_points < 2 || o.max_points > 40) {
    throw UsageError("--max-points = " + std::to_string(o.max_points) + ": expected 2 .. 40");
  }
  if (o.element_points < 2 || o.element_points > 40) {
    throw UsageError("--element-points = " + std::to_string(o.element_points) +
                     ": expected 2 .. 40");
  }
  if (o.reference_level < 1 || o.reference_level > 8) {
    throw UsageError("--reference-level = " + std::to_string(o.reference_level) +
                     ": expected 1 .. 8");
  }
  if (o.seed < 0) throw UsageError("--seed = " + std::to_string(o.seed) + ": expected >= 0");
  if (o.sweep_points == 1) throw UsageError("--sweep-points = 1: expected 0 or >= 2");
  if (o.reference_flights && *o.reference_flights < 8) {
    throw UsageError("--reference-flights = " + std::to_string(*o.reference_flights) +
                     ": expected >= 8");
  }
  if (!o.figures.empty() && o.out.empty()) {
    throw UsageError("--figures = " + o.figures + ": expected --out DIR as well");
  }
}

// The study as the flags ask for it, validated by the library (its message
// under the flag's name). @throws UsageError.
study::StudyOptions study_options(const Options& o, const uq::JointDistribution& inputs) {
  check_flags(o);
  study::StudyOptions so;
  try {
    so.reference.kind = study::parse_reference_kind(o.reference);
  } catch (const std::invalid_argument&) {
    throw UsageError("--reference = " + o.reference + ": expected quadrature or mc");
  }
  so.tensor_points = range_from(2, o.max_points);
  so.smolyak_max_level = o.smolyak_level;
  so.design_sizes.clear();
  for (long long n : o.sizes) {
    if (n < 0) throw UsageError("--sizes = " + std::to_string(n) + ": expected flights >= 4");
    so.design_sizes.push_back(static_cast<std::size_t>(n));
  }
  so.max_degree = o.max_degree;
  so.replications = o.replications;
  so.seed = static_cast<std::uint64_t>(o.seed);
  const std::size_t length = input_index(inputs, "length").value_or(0);
  so.split_input = length;
  so.split_at = o.split;
  so.element_points = range_from(2, o.element_points);
  so.reference.breaks.assign(inputs.dimension(), {});
  so.reference.breaks[length] = o.reference_breaks;
  // A level of the tensor rule beyond this many flights stops the refinement
  // (2^(l d) nodes: for more than two inputs the finest levels are out of reach).
  so.reference.max_runs = static_cast<std::size_t>(o.reference_flights.value_or(100000));
  so.reference.max_level = o.reference_level;
  so.reference.tolerance = o.reference_tolerance;
  so.reference.mc_runs = static_cast<std::size_t>(o.reference_flights.value_or(100000));
  so.batch.threads = o.threads;
  try {
    so.validate(inputs);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const auto& [field, flag] : kFlagOfField) {
      if (what.rfind(field, 0) == 0) throw UsageError(std::string(flag) + ": " + what);
    }
    throw UsageError(what);
  }
  if (o.quick) {  // a tiny study: the flags' values are checked, then shrunk
    so.tensor_points = range_from(2, 4);
    so.smolyak_max_level = 2;
    so.design_sizes = {16, 32};
    so.max_degree = 4;
    so.replications = 1;
    so.element_points = range_from(2, 3);
    so.reference.min_level = 0;
    so.reference.max_level = 1;
    so.reference.points_per_panel = 2;
    so.reference.mc_runs = static_cast<std::size_t>(o.reference_flights.value_or(64));
  }
  return so;
}

// The shapers of the study: from --shaper-file, or unshaped and the robust
// ZVD shaper of the modes (--modes, or identified on the nominal flight).
std::vector<NamedShaper> study_shapers(const Context& ctx, const Options& o,
                                       const dynamics::FlightScenario& base,
                                       std::string* modes_source) {
  std::vector<NamedShaper> shapers;
  if (!o.shaper_files.empty()) {
    for (const auto& f : o.shaper_files) {
      const dynamics::Shaper shaper = read_shaper_flag("--shaper-file", f);
      check_shaper_in_flight("--shaper-file " + f, shaper, base.options.duration);
      shapers.push_back({fs::path(f).stem().string(), shaper});
    }
    return shapers;
  }
  shapers.push_back({"unshaped", {}});
  std::vector<shaping::Mode> modes;
  if (!o.modes.empty()) {
    modes = parse_mode_list("--modes", o.modes);
    *modes_source = "--modes";
  } else {
    // --quick shortens the flights, not the identification flight (it needs the window).
    dynamics::FlightScenario id_setup = base;
    if (o.quick && !o.duration) id_setup.options.duration = flight_scenario(ctx).options.duration;
    IdentifiedModes id = identify_nominal_modes(ctx, id_setup);
    modes = id.modes;
    *modes_source = id.source;
  }
  shapers.push_back({"robust", shaping::cascade_modes(modes, shaping::zvd)});
  return shapers;
}

nlohmann::json reference_json(const study::Reference& ref, const study::StudyOptions& so,
                              const std::vector<std::string>& inputs) {
  nlohmann::json j{{"method", study::to_string(ref.kind)}, {"flights", ref.runs},
                   {"total_flights", ref.total_runs},      {"converged", ref.converged},
                   {"change", number(ref.change)},         {"tolerance", so.reference.tolerance},
                   {"outputs", nlohmann::json::object()}};
  if (ref.kind == study::ReferenceKind::kQuadrature) {
    j["level"] = ref.level;
    j["points_per_panel"] = so.reference.points_per_panel;
    j["length_breaks"] = so.reference.breaks.at(so.split_input);
    nlohmann::json h = nlohmann::json::array();
    for (const auto& lv : ref.history) {
      nlohmann::json jl{{"level", lv.level}, {"flights", lv.runs}, {"change", number(lv.change)}};
      for (std::size_t k = 0; k < lv.outputs.size(); ++k) {
        jl[design::flight_outputs()[k]] = record_json(lv.outputs[k], inputs);
      }
      h.push_back(jl);
    }
    j["history"] = h;
  } else {
    j["seed"] = so.reference.mc_seed;
  }
  for (std::size_t k = 0; k < ref.outputs.size(); ++k) {
    j["outputs"][design::flight_outputs()[k]] = record_json(ref.outputs[k], inputs);
  }
  return j;
}

nlohmann::json errors_json(const std::vector<study::ErrorRow>& rows, bool* any_failed) {
  nlohmann::json jerr = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json e{{"method", r.method},
                     {"design", r.design},
                     {"flights", r.runs},
                     {"output", design::flight_outputs()[r.output]},
                     {"replications", r.replications},
                     {"mean_error", number(r.mean_error)},
                     {"std_error", number(r.std_error)},
                     {"sobol_first_error", number(r.first_error)},
                     {"sobol_total_error", number(r.total_error)},
                     {"shapley_error", number(r.shapley_error)},
                     {"loo_error", number(r.loo_error)},
                     {"true_error", number(r.true_error)},
                     {"shapley_min", number(r.shapley_min)},
                     {"shapley_sum", number(r.shapley_sum)},
                     {"degree", r.degree},
                     {"terms", r.terms}};
    if (!r.message.empty()) {
      e["message"] = r.message;
      *any_failed = true;
    }
    jerr.push_back(e);
  }
  return jerr;
}

nlohmann::json target_json(const std::vector<study::TargetCheck>& checks, bool* met) {
  nlohmann::json jt = nlohmann::json::array();
  for (const auto& c : checks) {
    jt.push_back({{"method", c.method},
                  {"design", c.design},
                  {"flights", c.runs},
                  {"mean_error", number(c.mean_error)},
                  {"std_error", number(c.std_error)},
                  {"shapley_error", number(c.shapley_error)},
                  {"shapley_min", number(c.shapley_min)},
                  {"shapley_sum_deviation", number(c.shapley_sum_deviation)},
                  {"met", c.met}});
    *met = *met || (c.met && c.method != "mc");
  }
  return jt;
}

nlohmann::json kinks_json(const std::vector<study::Sweep>& sweeps,
                          const std::vector<std::string>& names) {
  nlohmann::json jk = nlohmann::json::array();
  for (const auto& s : sweeps) {
    nlohmann::json held = nlohmann::json::object();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (i != s.index) held[names[i]] = s.centre(static_cast<Eigen::Index>(i));
    }
    nlohmann::json js{{"input", s.input},
                      {"held", held},
                      {"points", s.values.size()},
                      {"range_alpha_deg", s.kinks[0]},
                      {"range_beta_deg", s.kinks[1]}};
    // Two inputs: the other one's value, as before "held" existed.
    if (names.size() == 2) js["fixed"] = s.centre(static_cast<Eigen::Index>(1 - s.index));
    jk.push_back(std::move(js));
  }
  return jk;
}

void print_shaper(std::ostream& out, const std::string& name, const study::StudyResult& res,
                  const std::vector<study::Sweep>& sweeps,
                  const std::vector<study::TargetCheck>& checks,
                  const std::vector<std::string>& names) {
  const auto& ref = res.reference;
  out << "== " << name << " ==\nreference: " << study::to_string(ref.kind) << ", " << ref.runs
      << " flights (" << ref.total_runs << " in all)";
  if (ref.kind == study::ReferenceKind::kQuadrature) {
    out << ", level " << ref.level << ", last change " << std::setprecision(2)
        << std::scientific << ref.change << (ref.converged ? " (converged)" : " (NOT converged)");
  }
  out << std::defaultfloat << "\n";
  for (std::size_t j = 0; j < ref.outputs.size(); ++j) {
    const auto& r = ref.outputs[j];
    out << "  " << std::left << std::setw(16) << design::flight_outputs()[j] << std::right
        << std::setprecision(6) << " mean " << r.mean << "  std " << r.std;
    for (std::size_t i = 0; i < names.size(); ++i) {
      out << "  Sh(" << names[i] << ") " << r.shapley[i];
    }
    out << "\n";
  }
  for (const auto& s : sweeps) {
    out << "kinks along " << s.input << " (at " << held_inputs(s, names) << "):";
    for (std::size_t j = 0; j < 2; ++j) {
      out << " " << design::flight_outputs()[j] << " [";
      for (std::size_t k = 0; k < s.kinks[j].size(); ++k) {
        out << (k ? " " : "") << std::setprecision(3) << s.kinks[j][k];
      }
      out << "]";
    }
    out << "\n";
  }
  out << "target (<= 100 flights: 1% mean, 1% std, 0.02 Shapley), worst output:\n";
  out << "  " << std::left << std::setw(15) << "method" << std::setw(9) << "design" << std::right
      << std::setw(8) << "flights" << std::setw(11) << "mean err" << std::setw(11) << "std err"
      << std::setw(11) << "Sh err"
      << "  met\n";
  for (const auto& c : checks) {
    out << "  " << std::left << std::setw(15) << c.method << std::setw(9) << c.design
        << std::right << std::setw(8) << c.runs << std::scientific << std::setprecision(2)
        << std::setw(11) << c.mean_error << std::setw(11) << c.std_error << std::setw(11)
        << c.shapley_error << std::defaultfloat << "  " << (c.met ? "yes" : "no") << "\n";
  }
  out << "\n";
}

struct Totals {
  std::size_t flights = 0, evaluated = 0, cached = 0;
  bool any_failed = false;
};

// One shaper: reference, estimators, sweeps, target; written and printed.
nlohmann::json study_shaper(const Context& ctx, const Options& o, study::StudyOptions so,
                            const uq::JointDistribution& inputs,
                            const dynamics::FlightScenario& base, const NamedShaper& sh,
                            Totals& totals) {
  dynamics::FlightScenario setup = base;
  setup.shaper = sh.shaper;
  std::unique_ptr<FileBatchCache> cache;
  if (!o.cache.empty()) {
    std::string key = flight_setup_key(setup);
    for (std::size_t i = 0; i < inputs.dimension(); ++i) {
      key += inputs.names()[i] + "=" + inputs.marginal(i).describe() + ";";
    }
    cache = std::make_unique<FileBatchCache>(o.cache + "." + sh.name, fnv1a_hex(key),
                                             inputs.dimension(), design::flight_outputs().size());
  }
  so.batch.cache = cache.get();
  StageProgress progress(ctx.err, ctx.progress);
  so.progress = [&progress](const std::string& s, std::size_t done, std::size_t total) {
    progress.update(s, done, total);
  };
  const uq::Model model = design::flight_model(setup, inputs.names());
  study::Reference ref = study::compute_reference(model, inputs, so);
  progress.finish();
  if (!ref.ok()) throw ComputationError(sh.name + " reference: " + ref.message);
  const study::StudyResult res = study::run_study(model, inputs, so, ref);
  progress.finish();
  totals.flights += res.runs + res.reference.total_runs;
  const unsigned sweep_points = o.quick ? std::min(o.sweep_points, 9u) : o.sweep_points;
  std::vector<study::Sweep> sweeps;
  if (sweep_points >= 2) {
    sweeps = kink_sweeps(setup, inputs, sweep_points, o.threads);
    for (const auto& sw : sweeps) totals.flights += static_cast<std::size_t>(sw.values.size());
  }
  // The cache counts every flight it answered, the reference's included (the
  // study's own count misses those: most of a resumed study's flights).
  totals.evaluated += res.evaluated;
  totals.cached += cache ? cache->hits() : res.cached;
  const auto checks = study::check_target(res.rows, design::flight_outputs().size());
  bool met = false;
  nlohmann::json j{{"name", sh.name},
                   {"shaper", shaper_json(sh.shaper)},
                   {"reference", reference_json(res.reference, so, inputs.names())},
                   {"errors", errors_json(res.rows, &totals.any_failed)},
                   {"target", target_json(checks, &met)},
                   {"kinks", kinks_json(sweeps, inputs.names())}};
  j["target_met"] = met;
  if (!o.out.empty()) {
    write_file_atomic((fs::path(o.out) / ("study_" + sh.name + "_errors.csv")).string(),
                      errors_csv(res.rows));
    write_figures(o.out, o.figures.empty() ? o.out : o.figures, sh.name, res.rows, sweeps,
                  inputs.names());
  }
  if (!ctx.json) print_shaper(ctx.out, sh.name, res, sweeps, checks, inputs.names());
  return j;
}

int run(const Context& ctx, const Options& o) {
  // Every output path before any flight.
  if (!o.out.empty()) check_output_dir("--out", o.out);
  if (!o.figures.empty()) check_output_dir("--figures", o.figures);
  const uq::JointDistribution inputs = uncertain_inputs(ctx, o.uncertain);
  if (!input_index(inputs, "length")) {
    // The multi-element split and the reference's panel breaks are in cable length.
    throw UsageError("study inputs: expected length among them (its --split and "
                     "--reference-breaks are cable lengths)");
  }
  const study::StudyOptions so = study_options(o, inputs);
  FlightFlags ff;
  ff.duration = o.duration;
  ff.duration_alias = o.duration_alias;
  ff.rtol = o.rtol;
  ff.atol = o.atol;
  if (o.quick && !o.duration) ff.duration = 2.0;
  dynamics::FlightScenario base = flight_scenario(ctx, ff);
  base.plant.validate();
  std::string modes_source;
  const std::vector<NamedShaper> shapers = study_shapers(ctx, o, base, &modes_source);
  if (!o.cache.empty()) {  // each shaper's cache file, before the first shaper's flights
    std::vector<InputPath> read{{"--config", ctx.config_path}};
    for (const auto& f : o.shaper_files) read.push_back({"--shaper-file", f});
    for (const auto& sh : shapers) check_output_file("--cache", o.cache + "." + sh.name, read);
  }
  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) throw UsageError("--out = " + o.out + ": expected a writable directory");
  }
  Totals totals;
  nlohmann::json jshapers = nlohmann::json::array();
  for (const auto& sh : shapers) {
    jshapers.push_back(study_shaper(ctx, o, so, inputs, base, sh, totals));
  }
  if (ctx.json) {
    nlohmann::json j{{"flights", totals.flights},
                     {"evaluated", totals.evaluated},
                     {"cached", totals.cached},
                     {"reference", study::to_string(so.reference.kind)},
                     {"quick", o.quick},
                     {"seed", o.seed},
                     {"replications", so.replications},
                     {"inputs", nlohmann::json::object()},
                     {"shapers", jshapers}};
    if (!modes_source.empty()) j["modes_source"] = modes_source;
    for (std::size_t i = 0; i < inputs.dimension(); ++i) {
      j["inputs"][inputs.names()[i]] = inputs.marginal(i).describe();
    }
    ctx.out << j.dump(2) << "\n";
  }
  if (totals.any_failed) {
    ctx.err << "gsashape: some estimates failed (see their \"message\")\n";
    return kExitComputationFailed;
  }
  return kExitSuccess;
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--shaper-file", opt->shaper_files,
                 "Shaper JSON to study (repeatable; default: unshaped and the robust ZVD shaper "
                 "of the modes)");
  sub.add_option("--modes", opt->modes,
                 "Modes F_HZ:ZETA,... for the default robust shaper (default: identified)");
  sub.add_option("--reference", opt->reference,
                 "Reference: quadrature (adaptive composite Gauss, default) or mc");
  sub.add_option("--reference-flights", opt->reference_flights,
                 "Flights of the mc reference; with the quadrature reference, the most "
                 "flights of one refinement level (default 100000)");
  sub.add_option("--reference-level", opt->reference_level,
                 "Finest quadrature level: 2^level panels per sub-interval (default 5)");
  sub.add_option("--reference-tolerance", opt->reference_tolerance,
                 "Relative change that stops the quadrature refinement (default 1e-4)");
  sub.add_option("--reference-breaks", opt->reference_breaks,
                 "Quadrature panel breaks in cable length [m], each sub-interval gets equally many "
                 "panels (default 0.5, the short-cable region)")
      ->delimiter(',');
  sub.add_option("--cache", opt->cache,
                 "Reuse flights from FILE.<shaper> (one file per shaper); a killed run resumes");
  sub.add_option("--max-points", opt->max_points,
                 "Largest tensor grid, points per input (grids 2..N, default 12)");
  sub.add_option("--smolyak-level", opt->smolyak_level, "Smolyak levels 1..K (default 5)");
  sub.add_option("--sizes", opt->sizes,
                 "Regression and MC flight counts (default 16 32 64 128 256)")
      ->delimiter(',');
  sub.add_option("--max-degree", opt->max_degree, "Regression degree cap (default 14)");
  sub.add_option("--replications", opt->replications,
                 "Repetitions of every random design (default 5)");
  sub.add_option("--split", opt->split,
                 "Multi-element breaks in cable length [m] (default 0.5; comma separated)")
      ->delimiter(',');
  sub.add_option("--element-points", opt->element_points,
                 "Multi-element grids 2..N points per input per element (default 8)");
  sub.add_option("--seed", opt->seed, "Seed of the random designs (default 1)");
  sub.add_option("--sweep-points", opt->sweep_points,
                 "Points of each kink sweep (default 161; 0 skips the sweeps)");
  add_uncertain_flags(sub, opt->uncertain);
  sub.add_option("--out", opt->out, "Write every error table (CSV) and the figures to DIR");
  sub.add_option("--figures", opt->figures, "Write the figures to DIR instead (needs --out)");
  sub.add_option("--threads", opt->threads, "Worker threads (default 0 = all cores)");
  sub.add_flag("--quick", opt->quick, "A tiny study for tests (seconds)");
  auto* horizon = sub.add_option("--horizon", opt->duration, "Flight horizon T_f [s] (default 15)");
  add_deprecated_alias(sub, "--duration", horizon, opt->duration, opt->duration_alias);
  sub.add_option("--rtol", opt->rtol, "Integrator relative tolerance");
  sub.add_option("--atol", opt->atol, "Integrator absolute tolerance");

  return [opt](const Context& ctx) { return run(ctx, *opt); };
}

const CommandRegistrar kReg{
    {"study",
     "Surrogate accuracy study: PCE/MC errors against a reference as a function of flights",
     "Examples:\n"
     "  gsashape study --quick --json\n"
     "  gsashape study --out study/ --figures docs/figures --cache study.cache\n"
     "  gsashape study --reference mc --reference-flights 100000 --cache mc.cache --json\n",
     90, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_study
