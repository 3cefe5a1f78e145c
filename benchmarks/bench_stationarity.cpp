// The design's first-order measure at a given shaper, against the forward-difference
// step and the flights' integrator tolerance (issue 13, docs/benchmarks.md "Peak steps"):
// if the peak measure settles as the step shrinks, and does not move with the tolerance,
// it is the shaper's own distance from stationarity, not the differences' error.
// The problem is the paper's standard one: E[R_alpha] + E[R_beta] on the 10 x 10 PCE,
// m ~ U[0.2, 1] kg, L ~ U[0.2, 1.8] m, the default 15-s flight.
// Usage: bench_stationarity DESIGN.json [rtol ...]
//   DESIGN.json: the output of `gsashape design --json` (its "shaper" is measured);
//   rtol: integrator tolerances of the flights (default 1e-6 2e-9, the loop's and the
//   final one). Forward-difference steps 3e-4, 1e-4, 3e-5, 1e-5 for each.
// Prints a Markdown table.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shaping/design/flight_model.hpp"
#include "shaping/design/trust_region.hpp"

namespace gs = gsashape::design;
namespace dyn = gsashape::dynamics;
namespace uq = gsashape::uq;

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_stationarity DESIGN.json [rtol ...]\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) throw std::runtime_error(std::string(argv[1]) + ": cannot open");
  const auto j = nlohmann::json::parse(in);
  const dyn::Shaper shaper(j.at("shaper").at("times").get<std::vector<double>>(),
                           j.at("shaper").at("amplitudes").get<std::vector<double>>());
  std::vector<double> tolerances;
  for (int a = 2; a < argc; ++a) tolerances.push_back(std::atof(argv[a]));
  if (tolerances.empty()) tolerances = {1e-6, 2e-9};
  const uq::JointDistribution inputs{{"mass", "length"},
                                     {uq::Distribution::uniform(0.2, 1.0),
                                      uq::Distribution::uniform(0.2, 1.8)}};
  gs::DesignProblem problem;
  problem.impulses = shaper.size();
  problem.duration = shaper.times().back();
  using K = gs::StatisticRef::Kind;
  problem.objective = {{{K::kMean, 0}, 1.0}, {{K::kMean, 1}, 1.0}};
  std::printf("| rtol | fd step | objective | KKT residual (forward differences) | peak measure | threshold |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (double tol : tolerances) {
    dyn::FlightScenario scenario;
    scenario.options.integrator.rtol = scenario.options.integrator.atol = tol;
    gs::PceEstimatorOptions po;
    po.nodes = 10;
    const gs::PceEstimator estimator(gs::shaped_flight_model(scenario, inputs.names()), inputs, po);
    const auto peaks = gs::shaped_peaks_model(scenario, inputs.names());
    for (double fd : {3e-4, 1e-4, 3e-5, 1e-5}) {
      gs::OptimizerOptions oo;
      oo.fd_step = fd;
      const auto st = gs::stationarity_at(problem, estimator, peaks, shaper, oo);
      std::printf("| %.0e | %.0e | %.6f | %.4f | %.4f | %.4f |\n", tol, fd, st.objective,
                  st.kkt_residual, st.peak_measure, st.threshold);
    }
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_stationarity: %s\n", e.what());
  return 1;
}
