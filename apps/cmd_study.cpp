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
#include "shaping/design/flight_model.hpp"
#include "apps/config_flight.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "shaping/classic.hpp"
#include "shaping/shaper.hpp"
#include "surrogate/study/study.hpp"

namespace gsashape::app {
namespace {

namespace fs = std::filesystem;

// A kink shows as a jump of the extremum's time to another swing peak; peaks
// are half a period (>= 0.45 s at the fastest mode, ~1.1 Hz) apart, while the
// time of one peak drifts by ~0.01 s between neighbouring sweep points.
constexpr double kKinkJumpSeconds = 0.2;
constexpr double kTraceInterval = 0.005;  // [s] resolution of the extremum times

struct Options {
  std::vector<std::string> shaper_files;
  std::string modes, mass, length, cache, out, figures;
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
};

struct NamedShaper {
  std::string name;
  dynamics::ImpulseSequence sequence;
};

std::string csv_escape(const std::string& s) { return s; }  // names have no commas

std::string fmt(double x) {
  if (!std::isfinite(x)) return "nan";
  std::ostringstream o;
  o << std::setprecision(17) << x;
  return o.str();
}

nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

nlohmann::json per_input(const std::vector<std::string>& names, const std::vector<double>& v) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size() && i < v.size(); ++i) j[names[i]] = number(v[i]);
  return j;
}

nlohmann::json record_json(const study::StatisticsRecord& r,
                           const std::vector<std::string>& inputs) {
  nlohmann::json j{{"mean", number(r.mean)},
                   {"std", number(r.std)},
                   {"sobol_first", per_input(inputs, r.first)},
                   {"sobol_total", per_input(inputs, r.total)},
                   {"shapley", per_input(inputs, r.shapley)}};
  if (std::isfinite(r.mean_halfwidth)) {
    j["mean_ci_halfwidth"] = r.mean_halfwidth;
    j["std_ci_halfwidth"] = r.std_halfwidth;
    j["sobol_first_ci_halfwidth"] = number(r.first_halfwidth);
    j["sobol_total_ci_halfwidth"] = number(r.total_halfwidth);
    j["shapley_ci_halfwidth"] = number(r.shapley_halfwidth);
  }
  return j;
}

struct Sweep {
  std::string input;  ///< the swept input
  double fixed = 0;   ///< value of the other input
  Eigen::VectorXd values;
  Eigen::MatrixXd outputs;                 ///< rows = points, 6 columns (sweep_model)
  std::vector<std::vector<double>> kinks;  ///< per output (alpha, beta)
};

Sweep run_sweep(const uq::Model& model, const uq::JointDistribution& inputs, std::size_t swept,
                unsigned points, unsigned threads) {
  const std::size_t other = 1 - swept;
  Sweep s;
  s.input = inputs.names()[swept];
  s.fixed = (inputs.marginal(other).lower() + inputs.marginal(other).upper()) / 2.0;
  const double lo = inputs.marginal(swept).lower(), hi = inputs.marginal(swept).upper();
  Eigen::MatrixXd x(points, 2);
  s.values.resize(points);
  for (unsigned k = 0; k < points; ++k) {
    s.values(k) = lo + (hi - lo) * k / (points - 1.0);
    x(k, static_cast<Eigen::Index>(swept)) = s.values(k);
    x(k, static_cast<Eigen::Index>(other)) = s.fixed;
  }
  uq::BatchOptions b;
  b.threads = threads;
  const auto r = uq::evaluate_batch(model, x, b);
  if (!r.ok()) {
    throw ComputationError("kink sweep over " + s.input + ": " + r.failures.front().message);
  }
  s.outputs = r.outputs;
  std::vector<double> p(s.values.data(), s.values.data() + points);
  for (int out = 0; out < 2; ++out) {
    std::vector<double> k;
    for (int col : {2 + 2 * out, 3 + 2 * out}) {
      std::vector<double> t(points);
      for (unsigned i = 0; i < points; ++i) t[i] = s.outputs(i, col);
      for (double at : study::detect_jumps(p, t, kKinkJumpSeconds)) k.push_back(at);
    }
    // The max and the min may jump in the same sweep interval: one kink.
    std::sort(k.begin(), k.end());
    k.erase(std::unique(k.begin(), k.end()), k.end());
    s.kinks.push_back(k);
  }
  return s;
}

std::string errors_csv(const std::vector<study::ErrorRow>& rows) {
  std::ostringstream o;
  o << "method,design,flights,output,replications,mean_error,std_error,sobol_first_error,"
       "sobol_total_error,shapley_error,loo_error,true_error,shapley_min,shapley_sum,degree,"
       "terms,mean,std\n";
  for (const auto& r : rows) {
    o << csv_escape(r.method) << "," << csv_escape(r.design) << "," << r.runs << ","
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
                   const std::vector<Sweep>& sweeps) {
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
      g << "set title 'sweep in " << s.input << " at the other input = " << s.fixed
        << "'\nset xlabel '" << s.input << (s.input == "mass" ? " [kg]" : " [m]")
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
                 "Flights of the mc reference (default 100000)");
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
  sub.add_option("--mass", opt->mass, "Payload mass bounds LO:HI [kg] (default [uncertainty])");
  sub.add_option("--length", opt->length, "Cable length bounds LO:HI [m] (default [uncertainty])");
  sub.add_option("--out", opt->out, "Write every error table (CSV) and the figures to DIR");
  sub.add_option("--figures", opt->figures, "Write the figures to DIR instead (needs --out)");
  sub.add_option("--threads", opt->threads, "Worker threads (default 0 = all cores)");
  sub.add_flag("--quick", opt->quick, "A tiny study for tests (seconds)");
  sub.add_option("--duration", opt->duration, "Flight horizon T_f [s] (default 15)");
  sub.add_option("--rtol", opt->rtol, "Integrator relative tolerance");
  sub.add_option("--atol", opt->atol, "Integrator absolute tolerance");

  return [opt](const Context& ctx) {
    const Options& o = *opt;
    study::StudyOptions so;
    try {
      so.reference.kind = study::parse_reference_kind(o.reference);
    } catch (const std::invalid_argument&) {
      throw UsageError("--reference = " + o.reference + ": expected quadrature or mc");
    }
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
    if (!(o.reference_tolerance > 0.0)) {
      throw UsageError("--reference-tolerance = " + std::to_string(o.reference_tolerance) +
                       ": expected > 0");
    }
    if (o.replications < 1) throw UsageError("--replications = 0: expected >= 1");
    if (o.seed < 0) throw UsageError("--seed = " + std::to_string(o.seed) + ": expected >= 0");
    if (o.sweep_points == 1) throw UsageError("--sweep-points = 1: expected 0 or >= 2");
    if (o.smolyak_level > 8) {
      throw UsageError("--smolyak-level = " + std::to_string(o.smolyak_level) + ": expected <= 8");
    }
    if (o.max_degree < 1) throw UsageError("--max-degree = 0: expected >= 1");
    for (long long n : o.sizes) {
      if (n < 4) throw UsageError("--sizes = " + std::to_string(n) + ": expected flights >= 4");
    }
    so.design_sizes.clear();
    for (long long n : o.sizes) so.design_sizes.push_back(static_cast<std::size_t>(n));
    if (o.reference_flights && *o.reference_flights < 8) {
      throw UsageError("--reference-flights = " + std::to_string(*o.reference_flights) +
                       ": expected >= 8");
    }
    if (!o.figures.empty() && o.out.empty()) {
      throw UsageError("--figures = " + o.figures + ": expected --out DIR as well");
    }
    const uq::JointDistribution inputs = uncertain_inputs(ctx, o.mass, o.length);
    const double lmin = inputs.marginal(1).lower(), lmax = inputs.marginal(1).upper();
    auto length_breaks = [&](const std::string& flag, const std::vector<double>& in) {
      std::vector<double> out;
      for (double b : in) {
        if (!(b > lmin && b < lmax)) {
          throw UsageError(flag + " = " + fmt(b) + ": expected a cable length inside (" +
                           fmt(lmin) + ", " + fmt(lmax) + ") m");
        }
        if (!out.empty() && !(b > out.back())) {
          throw UsageError(flag + " = " + fmt(b) + ": expected increasing breaks");
        }
        out.push_back(b);
      }
      return out;
    };
    const std::vector<double> split = length_breaks("--split", o.split);
    const std::vector<double> ref_breaks = length_breaks("--reference-breaks", o.reference_breaks);

    FlightFlags ff;
    ff.duration = o.duration;
    ff.rtol = o.rtol;
    ff.atol = o.atol;
    if (o.quick && !o.duration) ff.duration = 2.0;
    dynamics::FlightScenario base = flight_scenario(ctx, ff);
    base.plant.validate();

    so.tensor_points = range_from(2, o.quick ? 4 : o.max_points);
    so.smolyak_max_level = o.quick ? 2 : o.smolyak_level;
    if (o.quick) so.design_sizes = {16, 32};
    so.max_degree = o.quick ? 4 : o.max_degree;
    so.replications = o.quick ? 1 : o.replications;
    so.seed = static_cast<std::uint64_t>(o.seed);
    so.split_input = 1;
    so.split_at = split;
    so.element_points = range_from(2, o.quick ? 3 : o.element_points);
    so.reference.breaks = {{}, ref_breaks};
    so.reference.min_level = o.quick ? 0 : 1;
    so.reference.max_level = o.quick ? 1 : o.reference_level;
    so.reference.points_per_panel = o.quick ? 2 : 4;
    so.reference.tolerance = o.reference_tolerance;
    so.reference.mc_runs =
        static_cast<std::size_t>(o.reference_flights.value_or(o.quick ? 64 : 100000));
    so.batch.threads = o.threads;
    const unsigned sweep_points = o.quick ? std::min(o.sweep_points, 9u) : o.sweep_points;

    std::vector<NamedShaper> shapers;
    std::string modes_source;
    if (o.shaper_files.empty()) {
      shapers.push_back({"unshaped", {}});
      std::vector<shaping::Mode> modes;
      if (!o.modes.empty()) {
        modes = parse_mode_list("--modes", o.modes);
        modes_source = "--modes";
      } else {
        // --quick shortens the flights, not the identification flight (it needs the window).
        dynamics::FlightScenario id_setup = base;
        if (o.quick && !o.duration) id_setup.options.duration = flight_scenario(ctx).options.duration;
        IdentifiedModes id = identify_nominal_modes(ctx, id_setup);
        modes = id.modes;
        modes_source = id.source;
      }
      shapers.push_back(
          {"robust", shaping::to_impulse_sequence(shaping::cascade_modes(modes, shaping::zvd))});
    } else {
      for (const auto& f : o.shaper_files) {
        const ShaperFile sf = read_shaper_file(f);
        dynamics::ImpulseSequence seq{sf.times, sf.amplitudes};
        try {
          seq.validate();
        } catch (const std::invalid_argument& e) {
          throw UsageError("--shaper-file " + f + ": " + e.what());
        }
        shapers.push_back({fs::path(f).stem().string(), seq});
      }
    }
    if (!o.out.empty()) {
      std::error_code ec;
      fs::create_directories(o.out, ec);
      if (ec) throw UsageError("--out = " + o.out + ": expected a writable directory");
    }

    std::unique_ptr<Progress> progress;
    std::string stage;
    so.progress = [&](const std::string& s, std::size_t done, std::size_t total) {
      if (s != stage || !progress) {
        if (progress) progress->finish();
        stage = s;
        progress = std::make_unique<Progress>(ctx.err, ctx.progress, s, static_cast<long>(total));
      }
      progress->update(static_cast<long>(done));
    };

    nlohmann::json jshapers = nlohmann::json::array();
    std::size_t flights = 0, evaluated = 0, cached = 0;
    bool any_failed = false;
    for (const auto& sh : shapers) {
      dynamics::FlightScenario setup = base;
      setup.shaper = sh.sequence;
      std::unique_ptr<FileBatchCache> cache;
      if (!o.cache.empty()) {
        std::string key = flight_setup_key(setup);
        for (std::size_t i = 0; i < inputs.dimension(); ++i) {
          key += inputs.names()[i] + "=" + inputs.marginal(i).describe() + ";";
        }
        cache = std::make_unique<FileBatchCache>(o.cache + "." + sh.name, fnv1a_hex(key),
                                                 inputs.dimension(), design::flight_outputs().size());
        so.batch.cache = cache.get();
      } else {
        so.batch.cache = nullptr;
      }
      const uq::Model model = design::flight_model(setup, inputs.names());
      study::Reference ref = study::compute_reference(model, inputs, so);
      if (progress) progress->finish();
      progress.reset();
      if (!ref.ok()) throw ComputationError(sh.name + " reference: " + ref.message);
      const study::StudyResult res = study::run_study(model, inputs, so, ref);
      if (progress) progress->finish();
      progress.reset();
      flights += res.runs + res.reference.total_runs;
      std::vector<Sweep> sweeps;
      if (sweep_points >= 2) {
        const uq::Model sm = design::extremes_flight_model(setup, inputs.names(), kTraceInterval);
        sweeps.push_back(run_sweep(sm, inputs, 1, sweep_points, o.threads));
        sweeps.push_back(run_sweep(sm, inputs, 0, (sweep_points + 1) / 2, o.threads));
        flights += sweep_points + (sweep_points + 1) / 2;
      }
      evaluated += res.evaluated;
      cached += res.cached;
      const auto checks = study::check_target(res.rows, design::flight_outputs().size());

      nlohmann::json jref{
          {"method", study::to_string(ref.kind)},    {"flights", res.reference.runs},
          {"total_flights", res.reference.total_runs}, {"converged", res.reference.converged},
          {"change", number(res.reference.change)},    {"tolerance", so.reference.tolerance},
          {"outputs", nlohmann::json::object()}};
      if (ref.kind == study::ReferenceKind::kQuadrature) {
        jref["level"] = res.reference.level;
        jref["points_per_panel"] = so.reference.points_per_panel;
        jref["length_breaks"] = ref_breaks;
        nlohmann::json h = nlohmann::json::array();
        for (const auto& lv : res.reference.history) {
          nlohmann::json jl{
              {"level", lv.level}, {"flights", lv.runs}, {"change", number(lv.change)}};
          for (std::size_t j = 0; j < lv.outputs.size(); ++j) {
            jl[design::flight_outputs()[j]] = record_json(lv.outputs[j], inputs.names());
          }
          h.push_back(jl);
        }
        jref["history"] = h;
      } else {
        jref["seed"] = so.reference.mc_seed;
      }
      for (std::size_t j = 0; j < res.reference.outputs.size(); ++j) {
        jref["outputs"][design::flight_outputs()[j]] =
            record_json(res.reference.outputs[j], inputs.names());
      }
      nlohmann::json jerr = nlohmann::json::array();
      for (const auto& r : res.rows) {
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
          any_failed = true;
        }
        jerr.push_back(e);
      }
      nlohmann::json jt = nlohmann::json::array();
      bool met = false;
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
        met = met || (c.met && c.method != "mc");
      }
      nlohmann::json jk = nlohmann::json::array();
      for (const auto& s : sweeps) {
        jk.push_back({{"input", s.input},
                      {"fixed", s.fixed},
                      {"points", s.values.size()},
                      {"range_alpha_deg", s.kinks[0]},
                      {"range_beta_deg", s.kinks[1]}});
      }
      jshapers.push_back({{"name", sh.name},
                          {"shaper", shaper_json(sh.sequence.times, sh.sequence.amplitudes)},
                          {"reference", jref},
                          {"errors", jerr},
                          {"target", jt},
                          {"target_met", met},
                          {"kinks", jk}});

      if (!o.out.empty()) {
        write_file_atomic((fs::path(o.out) / ("study_" + sh.name + "_errors.csv")).string(),
                          errors_csv(res.rows));
        write_figures(o.out, o.figures.empty() ? o.out : o.figures, sh.name, res.rows, sweeps);
      }

      if (!ctx.json) {
        auto& out = ctx.out;
        out << "== " << sh.name << " ==\nreference: " << study::to_string(ref.kind) << ", "
            << res.reference.runs << " flights (" << res.reference.total_runs << " in all)";
        if (ref.kind == study::ReferenceKind::kQuadrature) {
          out << ", level " << res.reference.level << ", last change " << std::setprecision(2)
              << std::scientific << res.reference.change
              << (res.reference.converged ? " (converged)" : " (NOT converged)");
        }
        out << std::defaultfloat << "\n";
        for (std::size_t j = 0; j < res.reference.outputs.size(); ++j) {
          const auto& r = res.reference.outputs[j];
          out << "  " << std::left << std::setw(16) << design::flight_outputs()[j] << std::right
              << std::setprecision(6) << " mean " << r.mean << "  std " << r.std << "  Sh(mass) "
              << r.shapley[0] << "  Sh(length) " << r.shapley[1] << "\n";
        }
        for (const auto& s : sweeps) {
          out << "kinks along " << s.input << " (other input at " << s.fixed << "):";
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
        out << "  " << std::left << std::setw(15) << "method" << std::setw(9) << "design"
            << std::right << std::setw(8) << "flights" << std::setw(11) << "mean err"
            << std::setw(11) << "std err" << std::setw(11) << "Sh err"
            << "  met\n";
        for (const auto& c : checks) {
          out << "  " << std::left << std::setw(15) << c.method << std::setw(9) << c.design
              << std::right << std::setw(8) << c.runs << std::scientific << std::setprecision(2)
              << std::setw(11) << c.mean_error << std::setw(11) << c.std_error << std::setw(11)
              << c.shapley_error << std::defaultfloat << "  " << (c.met ? "yes" : "no") << "\n";
        }
        out << "\n";
      }
    }

    if (ctx.json) {
      nlohmann::json j{{"flights", flights},
                       {"evaluated", evaluated},
                       {"cached", cached},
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
    if (any_failed) {
      ctx.err << "gsashape: some estimates failed (see their \"message\")\n";
      return kExitComputationFailed;
    }
    return kExitSuccess;
  };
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
}  // namespace gsashape::app
