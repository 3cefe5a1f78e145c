// The six-input example (docs/uncertain-inputs.md) by a multi-element PCE split in cable
// length with sparse regression in each element (surrogate::SplitRegression): the flights at
// its points, then mean, standard deviation and Shapley effects of R_alpha and R_beta [deg],
// in the JSON form of six_input_reference, so the two compare key by key.
//
//   six_input_split [--samples 500] [--breaks 0.5] [--shares 1,1] [--allocate equal|error]
//                   [--seed 1] [--threads 0] [--shaper T1,T2,...:A1,A2,...]   (default: unshaped)
//                   [--split-input 1]   (the input the breaks cut, by position below; 1 = length)
// --shares: the runs per element in proportion (default equal). --allocate error: half the
// samples shared by --shares, the other half by the elements' estimated error contributions
// (surrogate::allocate_by_error), every first-stage flight kept.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynamics/scenario.hpp"
#include "shaping/design/flight_model.hpp"
#include "surrogate/split_regression.hpp"
#include "uq/batch.hpp"

namespace {

using namespace gsashape;

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stod(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t samples = 500;
  std::vector<double> breaks{0.5}, shares;
  std::uint64_t seed = 1;
  unsigned threads = 0;
  std::string allocate = "equal";
  std::size_t split_input = 1;  // cable length
  std::optional<dynamics::Shaper> shaper;  // none: unshaped
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--samples") {
      samples = std::stoul(value);
    } else if (flag == "--breaks") {
      breaks = parse_list(value);
    } else if (flag == "--shares") {
      shares = parse_list(value);
    } else if (flag == "--allocate") {
      allocate = value;
    } else if (flag == "--split-input") {
      split_input = std::stoul(value);
    } else if (flag == "--seed") {
      seed = std::stoull(value);
    } else if (flag == "--threads") {
      threads = static_cast<unsigned>(std::stoul(value));
    } else if (flag == "--shaper") {
      const auto colon = value.find(':');
      shaper = dynamics::Shaper::from_keys(parse_list(value.substr(0, colon)),
                                           parse_list(value.substr(colon + 1)));
    } else {
      std::fprintf(stderr, "six_input_split: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  // The preset's six inputs, in gsashape's order (six_input_reference.cpp).
  const uq::JointDistribution inputs(
      {"mass", "length", "controller.roll_pitch.kp", "controller.xy.kpv", "plant.uav_mass",
       "reference.scale"},
      {uq::Distribution::uniform(0.2, 1.0), uq::Distribution::uniform(0.2, 1.8),
       uq::Distribution::uniform(4.8, 7.2), uq::Distribution::uniform(0.72, 1.08),
       uq::Distribution::uniform(2.7, 3.3), uq::Distribution::uniform(0.75, 1.25)});
  if (shares.empty()) shares.assign(breaks.size() + 1, 1.0);
  if (shares.size() != breaks.size() + 1) {
    std::fprintf(stderr, "six_input_split: expected one --shares entry per element\n");
    return 2;
  }
  double total = 0.0;
  for (double s : shares) total += s;
  surrogate::SplitRegressionOptions so;
  so.split_input = split_input;
  so.breaks = breaks;
  so.seed = seed;
  const bool two_stage = allocate == "error";
  const std::size_t first = two_stage ? samples / 2 : samples;
  for (double s : shares) so.runs.push_back(static_cast<std::size_t>(std::lround(first * s / total)));

  dynamics::FlightScenario scenario;
  scenario.shaper = shaper;
  scenario.validate();
  uq::BatchOptions batch;
  batch.threads = threads;
  const uq::Model model = design::flight_model(scenario, inputs.names());
  const auto t0 = std::chrono::steady_clock::now();
  auto fly = [&](const Eigen::MatrixXd& x) {
    const uq::BatchResult r = uq::evaluate_batch(model, x, batch);
    if (!r.ok()) {
      std::fprintf(stderr, "six_input_split: %zu flights failed: %s\n", r.failures.size(),
                   r.failures.front().message.c_str());
      std::exit(1);
    }
    return r.outputs;
  };
  surrogate::SplitRegression sr(inputs, so);
  Eigen::MatrixXd y = fly(sr.points());
  if (two_stage) {
    surrogate::Refinement more = surrogate::refine_by_error(inputs, sr, y, samples - first, fly);
    so = more.options;
    sr = surrogate::SplitRegression(inputs, so);
    y = std::move(more.values);
  }
  nlohmann::json j{{"flights", sr.points().rows()}, {"split_input", inputs.names()[split_input]},
                   {"breaks", breaks}, {"runs", so.runs},
                   {"outputs", nlohmann::json::object()}};
  const auto& outputs = design::flight_outputs();
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const auto fit = sr.fit(y.col(static_cast<Eigen::Index>(k)));
    const auto s = fit.expansion.sensitivity();
    nlohmann::json o{{"mean", s.mean}, {"std", std::sqrt(s.variance)}, {"loo", fit.loo_error},
                     {"degrees", fit.degrees}};
    for (std::size_t i = 0; i < inputs.dimension(); ++i) {
      o["shapley"][inputs.names()[i]] = s.shapley(static_cast<Eigen::Index>(i));
    }
    j["outputs"][outputs[k]] = o;
  }
  j["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << j.dump(1) << "\n";
  return 0;
}
