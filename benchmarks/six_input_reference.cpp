// Quadrature reference of the six-input example (docs/uncertain-inputs.md,
// docs/examples/six-inputs.toml): mean, standard deviation and Shapley effects
// of R_alpha and R_beta [deg] over
//   mass U[0.2, 1] kg, length U[0.2, 1.8] m, controller.roll_pitch.kp U[4.8, 7.2],
//   controller.xy.kpv U[0.72, 1.08], plant.uav_mass U[2.7, 3.3] kg, reference.scale U[0.75, 1.25],
// from a tensor product of composite Gauss-Legendre rules (surrogate::TensorRule):
// in mass and length, P panels of 4 points (length's panels split at L = 0.5 m, half on each
// side: the short-cable resonance puts the kinks there); in the four other inputs, which act
// smoothly over their narrow ranges, one G-point Gauss rule. Nothing is sampled, so the
// Shapley effects sum to one, and the closed variances are exact for the rule.
//
// The rule's accuracy is stated by rerunning it coarser: --panels P/2 (kinks) and --points G-1
// (smooth inputs); the largest change is the reference's error estimate (the composite rule
// converges like h^2 on kinks, so the fine rule's error is about a quarter of the P/2 change).
//
//   six_input_reference [--panels 8] [--points 3] [--threads 0]
//                       [--shaper T1,T2,...:A1,A2,...]   (default: unshaped)
// Prints one JSON object: flights, wall time and per output mean, std, shapley.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynamics/scenario.hpp"
#include "shaping/design/flight_model.hpp"
#include "surrogate/multi_element.hpp"
#include "surrogate/polynomials.hpp"
#include "uq/batch.hpp"

namespace {

using namespace gsashape;

struct Input {
  const char* name;
  double lo, hi;
};
// The preset's six inputs, in the order gsashape gives them (mass, length, then config
// keys in key order).
const Input kInputs[] = {{"mass", 0.2, 1.0},
                         {"length", 0.2, 1.8},
                         {"controller.roll_pitch.kp", 4.8, 7.2},
                         {"controller.xy.kpv", 0.72, 1.08},
                         {"plant.uav_mass", 2.7, 3.3},
                         {"reference.scale", 0.75, 1.25}};
constexpr double kLengthBreak = 0.5;  // [m]
constexpr unsigned kPanelPoints = 4;

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stod(item));
  return v;
}

// Equal panels on [lo, hi] in germ coordinates of the input's [a, b] (z = 2 (x - a)/(b - a) - 1).
void panels(double lo, double hi, double a, double b, unsigned n, std::vector<double>& edges) {
  for (unsigned k = edges.empty() ? 0 : 1; k <= n; ++k) {
    const double x = lo + (hi - lo) * k / n;
    edges.push_back(2.0 * (x - a) / (b - a) - 1.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  unsigned n_panels = 8, n_points = 3, threads = 0;
  std::optional<dynamics::Shaper> shaper;  // none: unshaped
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--panels") {
      n_panels = static_cast<unsigned>(std::stoul(value));
    } else if (flag == "--points") {
      n_points = static_cast<unsigned>(std::stoul(value));
    } else if (flag == "--threads") {
      threads = static_cast<unsigned>(std::stoul(value));
    } else if (flag == "--shaper") {
      const auto colon = value.find(':');
      shaper = dynamics::Shaper::from_keys(parse_list(value.substr(0, colon)),
                                           parse_list(value.substr(colon + 1)));
    } else {
      std::fprintf(stderr, "six_input_reference: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  if (n_panels < 2 || n_panels % 2 != 0 || n_points < 1) {
    std::fprintf(stderr, "six_input_reference: expected --panels even >= 2, --points >= 1\n");
    return 2;
  }
  std::vector<surrogate::Rule1D> axes;
  std::vector<double> mass_edges, length_edges;
  panels(kInputs[0].lo, kInputs[0].hi, kInputs[0].lo, kInputs[0].hi, n_panels, mass_edges);
  panels(kInputs[1].lo, kLengthBreak, kInputs[1].lo, kInputs[1].hi, n_panels / 2, length_edges);
  panels(kLengthBreak, kInputs[1].hi, kInputs[1].lo, kInputs[1].hi, n_panels / 2, length_edges);
  axes.push_back(surrogate::composite_gauss_legendre(mass_edges, kPanelPoints));
  axes.push_back(surrogate::composite_gauss_legendre(length_edges, kPanelPoints));
  for (int k = 2; k < 6; ++k) axes.push_back(surrogate::composite_gauss_legendre({-1.0, 1.0}, n_points));
  const surrogate::TensorRule rule(axes);

  const Eigen::MatrixXd z = rule.nodes();
  Eigen::MatrixXd x(z.rows(), z.cols());
  std::vector<std::string> names;
  for (int k = 0; k < 6; ++k) {
    names.emplace_back(kInputs[k].name);
    x.col(k) = (kInputs[k].lo + (z.col(k).array() + 1.0) * 0.5 * (kInputs[k].hi - kInputs[k].lo))
                   .matrix();
  }
  dynamics::FlightScenario scenario;
  scenario.shaper = shaper;
  scenario.validate();
  uq::BatchOptions batch;
  batch.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  const uq::BatchResult r = uq::evaluate_batch(design::flight_model(scenario, names), x, batch);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok()) {
    std::fprintf(stderr, "six_input_reference: %zu flights failed: %s\n", r.failures.size(),
                 r.failures.front().message.c_str());
    return 1;
  }
  nlohmann::json j{{"flights", x.rows()},
                   {"panels", n_panels},
                   {"points", n_points},
                   {"wall_time_s", wall},
                   {"outputs", nlohmann::json::object()}};
  const auto& outputs = design::flight_outputs();
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const auto s = rule.statistics(r.outputs.col(static_cast<Eigen::Index>(k)));
    nlohmann::json o{{"mean", s.mean}, {"std", std::sqrt(s.variance)}};
    for (int i = 0; i < 6; ++i) o["shapley"][names[static_cast<std::size_t>(i)]] = s.shapley(i);
    j["outputs"][outputs[k]] = o;
  }
  std::cout << j.dump(1) << "\n";
  return 0;
}
