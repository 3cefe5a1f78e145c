// gsashape identify: the swing modes (frequency, damping) of one flight (spec §5).
#include <iomanip>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_flight.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"
#include "shaping/identify.hpp"

namespace gsashape::app::cmd_identify {
namespace {

struct Options {
  std::optional<double> mass, length;
  FlightFlags flight;
  std::string spectrum_path;
  double window_start = shaping::FlightWindow{}.t_start;
  std::optional<double> window_end;
  std::string interpolation = "log-parabolic";
  int zero_padding = shaping::SpectrumOptions{}.zero_padding;
};

nlohmann::json mode_json(const shaping::ModeEstimate& m) {
  return {{"frequency_hz", m.mode.frequency_hz},
          {"damping_ratio", m.mode.damping_ratio},
          {"log_decrement", m.decrement.log_decrement},
          {"frequency_from_extrema_hz", m.decrement.frequency_hz},
          {"swings_used", m.decrement.extrema}};
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--mass", opt->mass, "Payload mass m [kg] (default 0.6)");
  sub.add_option("--length", opt->length, "Cable length L [m] (default 1)");
  add_flight_flags(sub, opt->flight);
  sub.add_option("--spectrum", opt->spectrum_path,
                 "Write the single-sided amplitude spectra to this CSV "
                 "(frequency_hz, amplitude_alpha_deg, amplitude_beta_deg)");
  sub.add_option("--window-start", opt->window_start,
                 "Start of the analysed part of the flight [s] (default 2: after the x-y "
                 "command transient)");
  sub.add_option("--window-end", opt->window_end, "End of the analysed part [s] (default: T_f)");
  sub.add_option("--interpolation", opt->interpolation,
                 "Spectral peak interpolation: log-parabolic (default) or dtft (golden-section "
                 "maximum of the DTFT)");
  sub.add_option("--zero-padding", opt->zero_padding,
                 "FFT length factor over the record (power of two above; default 8)");

  return [opt](const Context& ctx) {
    if (!opt->spectrum_path.empty()) {
      check_output_file("--spectrum", opt->spectrum_path,
                        {{"--config", ctx.config_path}, {"--shaper-file", opt->flight.shaper_file}});
    }
    dynamics::FlightScenario s = flight_scenario(ctx, opt->flight);
    if (opt->mass) s.plant.payload_mass = *opt->mass;
    if (opt->length) s.plant.cable_length = *opt->length;
    validate_plant(s.plant, opt->mass.has_value(), opt->length.has_value());
    shaping::IdentifyOptions id;
    if (opt->interpolation == "log-parabolic") {
      id.peak.interpolation = shaping::PeakInterpolation::kLogParabolic;
    } else if (opt->interpolation == "dtft") {
      id.peak.interpolation = shaping::PeakInterpolation::kDtftGoldenSection;
    } else {
      throw UsageError("--interpolation = \"" + opt->interpolation +
                       "\": expected log-parabolic or dtft");
    }
    id.peak.spectrum.zero_padding = opt->zero_padding;
    id.peak.spectrum.validate();
    const shaping::FlightWindow window{opt->window_start,
                                       opt->window_end.value_or(s.options.duration)};
    // A --window-end bad on its own is named as itself, not as the start.
    if (opt->window_end && !(std::isfinite(window.t_end) && window.t_end > 0.0)) {
      throw UsageError("--window-end = " + fmt(window.t_end) + ": expected a finite time > 0 s");
    }
    if (!std::isfinite(window.t_start) || window.t_start < 0.0 ||
        !(window.t_end > window.t_start)) {
      throw UsageError("--window-start = " + fmt(window.t_start) +
                       ": expected 0 <= start < end = " + fmt(window.t_end) + " s");
    }
    s.options.trace_interval = 0.01;
    const auto result =
        shaping::identify_flight(s.plant, s.controller, s.reference(), s.options, window, id);
    if (result.flight.status != dynamics::IntegrationStatus::kSuccess) {
      ctx.err << "gsashape: integration failed: " << result.flight.message << "\n";
      return kExitComputationFailed;
    }
    const auto& m = result.modes;
    if (!opt->spectrum_path.empty()) {
      const auto seg = shaping::trace_segment(result.flight.trace, window);
      const auto sa = shaping::amplitude_spectrum(seg.alpha_deg, seg.dt, id.peak.spectrum);
      const auto sb = shaping::amplitude_spectrum(seg.beta_deg, seg.dt, id.peak.spectrum);
      std::vector<std::vector<double>> rows;
      rows.reserve(sa.frequency_hz.size());
      for (std::size_t k = 0; k < sa.frequency_hz.size(); ++k) {
        rows.push_back({sa.frequency_hz[k], sa.amplitude[k], sb.amplitude[k]});
      }
      write_file_atomic(
          opt->spectrum_path,
          csv_text({"frequency_hz", "amplitude_alpha_deg", "amplitude_beta_deg"}, rows));
    }
    for (const auto* e : {&m.alpha, &m.beta}) {
      if (!e->ok) {
        throw ComputationError("identification failed: " + e->message);
      }
    }
    if (ctx.json) {
      nlohmann::json j{{"alpha", mode_json(m.alpha)},
                       {"beta", mode_json(m.beta)},
                       {"payload_mass_kg", s.plant.payload_mass},
                       {"cable_length_m", s.plant.cable_length},
                       {"window_s", {result.used.t_start, result.used.t_end}},
                       {"spectrum_window", "hann"},
                       {"zero_padding", id.peak.spectrum.zero_padding},
                       {"interpolation", opt->interpolation}};
      ctx.out << j.dump(2) << "\n";
    } else {
      auto& o = ctx.out;
      o << std::fixed << std::setprecision(4);
      o << "flight: m = " << s.plant.payload_mass << " kg, L = " << s.plant.cable_length
        << " m; window " << std::setprecision(2) << result.used.t_start << "-" << result.used.t_end
        << " s, Hann, x" << id.peak.spectrum.zero_padding << " padding, " << opt->interpolation
        << " peak\n";
      o << std::setprecision(5);
      o << "alpha: f = " << m.alpha.mode.frequency_hz
        << " Hz, zeta = " << m.alpha.mode.damping_ratio << " (extrema spacing "
        << m.alpha.decrement.frequency_hz << " Hz, " << m.alpha.decrement.extrema << " swings)\n";
      o << "beta:  f = " << m.beta.mode.frequency_hz << " Hz, zeta = " << m.beta.mode.damping_ratio
        << " (extrema spacing " << m.beta.decrement.frequency_hz << " Hz, "
        << m.beta.decrement.extrema << " swings)\n";
      o << "paper: alpha 0.563 Hz, zeta 0.0330; beta 0.497 Hz, zeta 0.0711\n";
    }
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{
    {"identify", "Identify the swing modes (frequency, damping ratio) from a flight",
     "Examples:\n"
     "  gsashape identify                          # nominal unshaped flight\n"
     "  gsashape identify --json --spectrum spectrum.csv\n"
     "  gsashape identify --length 0.5 --window-start 3\n",
     20, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_identify
