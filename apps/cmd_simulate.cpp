// gsashape simulate: one closed-loop flight and its observables.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_flight.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"

namespace gsashape::app::cmd_simulate {
namespace {

// Most points a trace may hold: ~100 B each in memory and ~150 B of CSV, so
// 1e6 points (a 15 s flight sampled every 15 us) stay near 250 MB.
constexpr double kMaxTracePoints = 1e6;

struct Options {
  std::optional<double> mass, length;
  FlightFlags flight;
  std::string trace_path;
  double trace_interval = 0.01;
};

std::string trace_csv(const dynamics::Trace& tr) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::vector<std::vector<double>> rows;
  rows.reserve(tr.size());
  for (std::size_t i = 0; i < tr.size(); ++i) {
    rows.push_back({tr.t[i], tr.x[i], tr.y[i], tr.z[i], tr.phi[i] * kDeg, tr.theta[i] * kDeg,
                    tr.psi[i] * kDeg, tr.alpha_deg[i], tr.beta_deg[i]});
  }
  return csv_text({"t_s", "x_m", "y_m", "z_m", "phi_deg", "theta_deg", "psi_deg", "alpha_deg",
                   "beta_deg"},
                  rows);
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--mass", opt->mass, "Payload mass m [kg] (default 0.6)");
  sub.add_option("--length", opt->length, "Cable length L [m] (default 1)");
  add_flight_flags(sub, opt->flight);
  sub.add_option("--trace", opt->trace_path,
                 "Write the time series to this CSV (t, UAV position, Euler angles, alpha, beta)");
  sub.add_option("--trace-interval", opt->trace_interval,
                 "Sampling interval of --trace [s], from the dense output (default 0.01)");

  return [opt](const Context& ctx) {
    dynamics::FlightScenario s = flight_scenario(ctx, opt->flight);
    if (opt->mass) s.plant.payload_mass = *opt->mass;
    if (opt->length) s.plant.cable_length = *opt->length;
    if (!(opt->trace_interval > 0.0) || !std::isfinite(opt->trace_interval)) {
      throw UsageError("--trace-interval = " + fmt(opt->trace_interval) +
                       ": expected a finite value > 0");
    }
    if (!opt->trace_path.empty()) {
      check_output_file("--trace", opt->trace_path,
                        {{"--config", ctx.config_path}, {"--shaper-file", opt->flight.shaper_file}});
      const double points = s.options.duration / opt->trace_interval;
      if (points > kMaxTracePoints) {
        throw UsageError("--trace-interval = " + fmt(opt->trace_interval) + ": " +
                         fmt(std::ceil(points)) + " trace points for a " + fmt(s.options.duration) +
                         " s flight: expected at most " + fmt(kMaxTracePoints) +
                         " (an interval >= " + fmt(s.options.duration / kMaxTracePoints) + " s)");
      }
      s.options.trace_interval = opt->trace_interval;
    }
    validate_plant(s.plant, opt->mass.has_value(), opt->length.has_value());
    const auto reference = s.reference();

    const auto start = std::chrono::steady_clock::now();
    const auto r = dynamics::simulate_flight(s.plant, s.controller, reference, s.options);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool ok = r.status == dynamics::IntegrationStatus::kSuccess;

    if (!opt->trace_path.empty()) write_file_atomic(opt->trace_path, trace_csv(r.trace));

    if (ctx.json) {
      nlohmann::json j{
          {"status", dynamics::to_string(r.status)},
          {"message", r.message},
          {"t_reached_s", r.t_reached},
          {"payload_mass_kg", s.plant.payload_mass},
          {"cable_length_m", s.plant.cable_length},
          {"shaper", shaper_json(s.shaper)},
          {"range_alpha_deg", r.range_alpha_deg},
          {"range_beta_deg", r.range_beta_deg},
          {"alpha_extremes_deg", {r.alpha_min_deg, r.alpha_max_deg}},
          {"beta_extremes_deg", {r.beta_min_deg, r.beta_max_deg}},
          {"final_position", r.final_position},
          {"final_position_error_m", r.final_position_error},
          {"max_tilt_deg", r.max_tilt_deg},
          {"residual_alpha_deg", r.residual_alpha_deg},
          {"residual_beta_deg", r.residual_beta_deg},
          {"steps", r.steps},
          {"rejected_steps", r.rejected_steps},
          {"rhs_evaluations", r.rhs_evaluations},
          {"wall_time_s", wall}};
      ctx.out << j.dump(2) << "\n";
    } else {
      auto& o = ctx.out;
      o << std::fixed;
      o << "flight: m = " << std::setprecision(4) << s.plant.payload_mass
        << " kg, L = " << s.plant.cable_length << " m, "
        << (s.shaper ? std::to_string(s.shaper->size()) + "-impulse shaper"
                     : std::string("unshaped"))
        << ", " << std::setprecision(2) << s.options.duration << " s\n";
      o << "status:               " << dynamics::to_string(r.status)
        << (ok ? "" : " (" + r.message + ")") << "\n";
      o << std::setprecision(6);
      o << "range alpha R_a:      " << r.range_alpha_deg << " deg\n";
      o << "range beta  R_b:      " << r.range_beta_deg << " deg\n";
      o << "residual alpha/beta:  " << r.residual_alpha_deg << " / " << r.residual_beta_deg
        << " deg (after the last command jump)\n";
      o << "max tilt:             " << r.max_tilt_deg << " deg\n";
      o << "final position:       (" << r.final_position[0] << ", " << r.final_position[1] << ", "
        << r.final_position[2] << ") m, error " << r.final_position_error << " m\n";
      o << "work:                 " << r.steps << " steps, " << r.rejected_steps << " rejected, "
        << r.rhs_evaluations << " rhs evaluations, " << std::setprecision(2) << wall * 1e3
        << " ms\n";
    }
    if (!ok) {
      ctx.err << "gsashape: integration failed: " << r.message << "\n";
      return kExitComputationFailed;
    }
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{{"simulate", "Fly one closed-loop mission and report its swing ranges",
                             "Examples:\n"
                             "  gsashape simulate                          # nominal, unshaped\n"
                             "  gsashape simulate --mass 0.3 --length 1.5 --json\n"
                             "  gsashape simulate --shaper-file robust.json --trace flight.csv\n",
                             10, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_simulate
