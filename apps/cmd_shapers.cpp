// gsashape shapers: the classic closed-form shapers for a list of modes (spec §5),
// cascaded over the modes, with their residual vibration and insensitivity.
#include <filesystem>
#include <iomanip>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_flight.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"
#include "apps/modes.hpp"
#include "shaping/analysis.hpp"
#include "shaping/classic.hpp"

namespace gsashape::app::cmd_shapers {
namespace {

struct Options {
  std::string modes;
  std::optional<double> mass, length;
  FlightFlags flight;
  std::string minimax_band = "0.7:1.3";
  double ei_vtol = 5.0;
  double tolerance = 5.0;
  std::string out_dir;
  std::string analyze;
};

nlohmann::json entry_json(const dynamics::Shaper& s, const std::vector<shaping::Mode>& modes,
                          double tolerance) {
  nlohmann::json j = shaper_json(s);
  j["duration_s"] = s.duration();
  j["impulses"] = s.size();
  nlohmann::json per_mode = nlohmann::json::array();
  for (const auto& m : modes) {
    const auto band =
        shaping::insensitivity(s, m.frequency_hz, m.damping_ratio, {.tolerance = tolerance});
    per_mode.push_back({{"frequency_hz", m.frequency_hz},
                        {"damping_ratio", m.damping_ratio},
                        {"residual_vibration_percent",
                         shaping::residual_vibration(s, m.frequency_hz, m.damping_ratio)},
                        {"insensitivity",
                         {{"tolerance_percent", tolerance},
                          {"meets_tolerance", band.meets_tolerance},
                          {"width", band.width},
                          {"f_low_hz", band.f_low},
                          {"f_high_hz", band.f_high}}}});
  }
  j["modes"] = per_mode;
  return j;
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--modes", opt->modes,
                 "Modes as FREQUENCY_HZ:DAMPING_RATIO,... (damped frequency; default: identify "
                 "both swing modes from the flight)");
  sub.add_option("--mass", opt->mass, "Payload mass m [kg] of the identification flight");
  sub.add_option("--length", opt->length, "Cable length L [m] of the identification flight");
  add_flight_flags(sub, opt->flight);
  sub.add_option("--minimax-band", opt->minimax_band,
                 "Minimax band LO:HI as multiples of each mode's omega_d (default 0.7:1.3)");
  sub.add_option("--ei-vtol", opt->ei_vtol, "Tolerable vibration of the EI shaper [%] (default 5)");
  sub.add_option("--tolerance", opt->tolerance,
                 "Residual vibration tolerance of the insensitivity width [%] (default 5)");
  sub.add_option("--out", opt->out_dir,
                 "Write DIR/<name>.json per shaper (feedable to simulate --shaper-file)");
  sub.add_option("--analyze", opt->analyze,
                 "Also analyse this shaper file {\"times\", \"amplitudes\"} at the modes");

  return [opt](const Context& ctx) {
    if (!opt->out_dir.empty()) check_output_dir("--out", opt->out_dir);
    if (!std::isfinite(opt->tolerance) || !(opt->tolerance > 0.0)) {
      throw UsageError("--tolerance = " + fmt(opt->tolerance) + ": expected a vibration > 0 %");
    }
    // The EI shaper's own range (0, 0.25] as the flag's percent.
    if (!std::isfinite(opt->ei_vtol) || !(opt->ei_vtol > 0.0 && opt->ei_vtol <= 25.0)) {
      throw UsageError("--ei-vtol = " + fmt(opt->ei_vtol) + ": expected 0 < V <= 25 %");
    }
    const auto [lo, hi] = parse_bounds("--minimax-band", opt->minimax_band);
    const shaping::MinimaxBand band{lo, hi};
    band.validate();
    std::optional<dynamics::Shaper> analyzed;
    if (!opt->analyze.empty()) {
      analyzed = read_shaper_flag("--analyze", opt->analyze, ShaperMessages::kShaper);
    }

    std::vector<shaping::Mode> modes;
    std::string source = "--modes";
    if (!opt->modes.empty()) {
      modes = parse_mode_list("--modes", opt->modes);
    } else {
      dynamics::FlightScenario s = flight_scenario(ctx, opt->flight);
      if (opt->mass) s.plant.payload_mass = *opt->mass;
      if (opt->length) s.plant.cable_length = *opt->length;
      validate_plant(s.plant, opt->mass.has_value(), opt->length.has_value());
      IdentifiedModes id = identify_nominal_modes(ctx, s);
      modes = std::move(id.modes);
      source = id.source;
    }

    const double vtol = opt->ei_vtol / 100.0;
    std::vector<std::pair<std::string, dynamics::Shaper>> shapers;
    for (auto& s : shaping::classic_set(modes, band)) shapers.emplace_back(s.name, s.shaper);
    shapers.emplace_back("zvdd", shaping::cascade_modes(modes, shaping::zvdd));
    shapers.emplace_back(
        "ei", shaping::cascade_modes(modes, [&](const shaping::Mode& m) { return shaping::ei(m, vtol); }));

    nlohmann::json j;
    nlohmann::json jm = nlohmann::json::array();
    for (const auto& m : modes) {
      jm.push_back({{"frequency_hz", m.frequency_hz}, {"damping_ratio", m.damping_ratio}});
    }
    j["modes"] = jm;
    j["modes_source"] = source;
    j["minimax_band"] = {band.lower_ratio, band.upper_ratio};
    j["ei_vtol_percent"] = opt->ei_vtol;
    for (const auto& [name, s] : shapers) j[name] = entry_json(s, modes, opt->tolerance);
    if (analyzed) j["analyzed"] = entry_json(*analyzed, modes, opt->tolerance);

    if (!opt->out_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(opt->out_dir, ec);
      if (ec) throw UsageError("--out = " + opt->out_dir + ": expected a writable directory");
      for (const auto& [name, s] : shapers) {
        write_file_atomic((std::filesystem::path(opt->out_dir) / (name + ".json")).string(),
                          j[name].dump(2) + "\n");
      }
    }

    if (ctx.json) {
      ctx.out << j.dump(2) << "\n";
      return kExitSuccess;
    }
    auto& o = ctx.out;
    o << "modes (" << source << "):";
    for (const auto& m : modes) {
      o << std::fixed << std::setprecision(5) << "  " << m.frequency_hz << " Hz / zeta "
        << m.damping_ratio;
    }
    o << "\n";
    auto print = [&](const std::string& name, const dynamics::Shaper& s) {
      o << "\n"
        << name << ": " << s.size() << " impulses, duration " << std::setprecision(4)
        << s.duration() << " s\n";
      o << "  T [s]:";
      for (double t : s.times()) o << " " << std::setw(7) << t;
      o << "\n  A    :";
      for (double a : s.amplitudes()) o << " " << std::setw(7) << a;
      o << "\n";
      const nlohmann::json e = entry_json(s, modes, opt->tolerance);
      for (const auto& pm : e["modes"]) {
        o << "  at " << std::setprecision(5) << pm["frequency_hz"].get<double>()
          << " Hz: V = " << std::setprecision(3) << pm["residual_vibration_percent"].get<double>()
          << " %, insensitivity at " << std::defaultfloat << opt->tolerance << std::fixed
          << " % = " << pm["insensitivity"]["width"].get<double>() << "\n";
      }
    };
    for (const auto& [name, s] : shapers) print(name, s);
    if (analyzed) print("analyzed (" + opt->analyze + ")", *analyzed);
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{
    {"shapers", "Classic closed-form shapers (ZV, ZVD, minimax, ZVDD, EI) for the swing modes",
     "Examples:\n"
     "  gsashape shapers                            # modes identified from the nominal flight\n"
     "  gsashape shapers --modes 0.56294:0.033,0.49667:0.0711 --json   # paper Table II\n"
     "  gsashape shapers --out shapers/ && gsashape simulate --shaper-file shapers/robust.json\n",
     30, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_shapers
