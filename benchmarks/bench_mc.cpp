// Monte Carlo throughput: flights per second with one thread and with every
// core, the parallel speed-up, and the wall time of the paper's 10,000-flight
// Monte Carlo (unshaped paper step, (m, L) ~ U[0.2, 1] x U[0.2, 1.8], 15-s
// flights, default tolerances). Also checks that 1 and all threads give
// bit-identical outputs.
//
//   bench_mc [FLIGHTS_FOR_PAPER_MC=10000] [SUBSET_FOR_SPEEDUP=400]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "dynamics/flight.hpp"
#include "uq/batch.hpp"
#include "uq/design.hpp"
#include "uq/distribution.hpp"
#include "uq/statistics.hpp"

namespace {

using namespace gsashape;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

struct Timed {
  uq::BatchResult result;
  double seconds;
};

Timed run(const uq::Model& model, const Eigen::MatrixXd& x, unsigned threads) {
  uq::BatchOptions o;
  o.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  Timed t{uq::evaluate_batch(model, x, o), 0.0};
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t paper_n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 10000;
  const std::size_t subset = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 400;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());

  const dynamics::PlantParams plant;
  const dynamics::ControllerParams controller;
  const dynamics::FlightOptions options;
  const dynamics::Reference reference = dynamics::Reference::paper_step();
  const uq::Model model = [&](const Eigen::Ref<const Eigen::VectorXd>& x) -> Eigen::VectorXd {
    dynamics::PlantParams p = plant;
    p.payload_mass = x(0);
    p.cable_length = x(1);
    const auto r = dynamics::simulate_flight(p, controller, reference, options);
    if (r.status != dynamics::IntegrationStatus::kSuccess) throw std::runtime_error(r.message);
    return Eigen::Vector2d(r.range_alpha_deg, r.range_beta_deg);
  };
  const uq::JointDistribution inputs({"mass", "length"}, {uq::Distribution::uniform(0.2, 1.0),
                                                          uq::Distribution::uniform(0.2, 1.8)});

  std::printf("machine: %s, %u hardware threads\n", cpu_model().c_str(), cores);
  std::printf("flight: unshaped paper step, %.0f s, rtol %g, atol %g\n", options.duration,
              options.integrator.rtol, options.integrator.atol);

  // Speed-up on the same subset of the design.
  const Eigen::MatrixXd xs = inputs.from_unit_design(uq::monte_carlo_design(subset, 2, 1));
  const Timed one = run(model, xs, 1);
  const Timed all = run(model, xs, cores);
  const bool identical = one.result.outputs == all.result.outputs;
  std::printf(
      "subset of %zu flights: 1 thread %.2f s (%.1f flights/s), %u threads %.2f s "
      "(%.1f flights/s), speed-up %.2f, outputs bit-identical: %s\n",
      subset, one.seconds, subset / one.seconds, cores, all.seconds, subset / all.seconds,
      one.seconds / all.seconds, identical ? "yes" : "NO");

  // The paper's estimate: mean and std of (R_alpha, R_beta) from paper_n flights.
  const Eigen::MatrixXd x = inputs.from_unit_design(uq::monte_carlo_design(paper_n, 2, 20251214));
  const Timed paper = run(model, x, cores);
  std::printf("paper MC: %zu flights on %u threads: %.1f s wall (%.1f flights/s), %zu failed\n",
              paper_n, cores, paper.seconds, paper_n / paper.seconds, paper.result.failures.size());
  if (paper.result.ok()) {
    for (int k = 0; k < 2; ++k) {
      const auto m = uq::estimate_moments(paper.result.outputs.col(k));
      std::printf("  %s: mean %.4f [%.4f, %.4f], std %.4f [%.4f, %.4f] deg\n",
                  k == 0 ? "R_alpha" : "R_beta ", m.mean, m.mean_ci.lo, m.mean_ci.hi, m.std,
                  m.std_ci.lo, m.std_ci.hi);
    }
  }
  return identical && paper.result.ok() ? 0 : 1;
}
