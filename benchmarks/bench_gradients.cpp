// The design's gradients against central differences (issue 13, docs/benchmarks.md):
// for the robust classic shaper of the paper's modes, at the corners and the centre
// of the paper's (m, L) box, the derivative of R_alpha with respect to each impulse
// time T_i three ways:
//   - "model": the linearised-superposition model's own derivative (envelope theorem);
//   - "model CD": central differences of that model (step h_model): checks the formula;
//   - "flight CD": central differences of full flights (step h_flight): what the
//     optimiser really needs, so the gap to "model" is the model's error, which the
//     trust region corrects with full-flight values and Jacobians at every centre.
// Usage: bench_gradients [h_model_s] [h_flight_s]   (defaults 1e-5 and 2e-4: the robust shaper
// has two impulses 0.6 ms apart, which a larger step would reorder)
// Prints a Markdown table.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dynamics/scenario.hpp"
#include "shaping/classic.hpp"
#include "shaping/design/superposition.hpp"

namespace dyn = gsashape::dynamics;
namespace gs = gsashape::design;

namespace {

double flight_range_alpha(const dyn::FlightScenario& base, const dyn::Shaper& shaper,
                          const Eigen::VectorXd& x) {
  const auto s = base.with_shaper(shaper);
  const auto r = dyn::fly_at(s, s.reference(), {"mass", "length"}, x);
  if (r.status != dyn::IntegrationStatus::kSuccess) {
    std::fprintf(stderr, "bench_gradients: a flight failed\n");
    std::exit(1);
  }
  return r.range_alpha_deg;
}

dyn::Shaper moved(const dyn::Shaper& s, std::size_t i, double dt) {
  std::vector<double> times = s.times();
  times[i] += dt;
  return dyn::Shaper(std::move(times), s.amplitudes());
}

}  // namespace

int main(int argc, char** argv) {
  const double h_model = argc > 1 ? std::atof(argv[1]) : 1e-5;
  const double h_flight = argc > 2 ? std::atof(argv[2]) : 2e-4;
  if (!(h_model > 0.0) || !(h_flight > 0.0)) {
    std::fprintf(stderr, "bench_gradients: steps must be > 0 s\n");
    return 2;
  }
  // The paper's two identified swing modes; [1] of the classic trio is the robust shaper.
  const auto robust =
      gsashape::shaping::classic_set({{0.5615, 0.0318}, {0.5619, 0.0278}})[1].shaper;
  const dyn::FlightScenario base;  // the spec's default flight (15 s)
  Eigen::MatrixXd points(5, 2);
  points << 0.2, 0.2, 1.0, 0.2, 0.2, 1.8, 1.0, 1.8, 0.6, 1.0;
  const gs::SuperpositionModel model(base, {"mass", "length"}, points);
  if (!model.failure().empty()) {
    std::fprintf(stderr, "bench_gradients: %s\n", model.failure().c_str());
    return 1;
  }
  const auto ev = model.evaluate(robust, true);

  std::printf("| m [kg] | L [m] | i | dR_a/dT_i model | model CD | flight CD | model vs flight |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  double worst_formula = 0.0;
  for (Eigen::Index p = 0; p < points.rows(); ++p) {
    const Eigen::VectorXd x = points.row(p).transpose();
    // T_0 = 0 is fixed by the parameterisation; the others move.
    for (std::size_t i = 1; i < robust.size(); ++i) {
      const double analytic = ev.d_times[0](p, static_cast<Eigen::Index>(i));
      const auto up = model.evaluate(moved(robust, i, h_model), false).outputs(p, 0);
      const auto down = model.evaluate(moved(robust, i, -h_model), false).outputs(p, 0);
      const double model_cd = (up - down) / (2 * h_model);
      const double flight_cd = (flight_range_alpha(base, moved(robust, i, h_flight), x) -
                                flight_range_alpha(base, moved(robust, i, -h_flight), x)) /
                               (2 * h_flight);
      const double scale = std::max({std::abs(analytic), std::abs(model_cd), 1e-12});
      worst_formula = std::max(worst_formula, std::abs(analytic - model_cd) / scale);
      // +0.0 turns a printed "-0" into "0"; a zero flight derivative has no relative gap.
      char gap[32] = "– (flight CD 0)";
      if (std::abs(flight_cd) > 1e-9) {
        std::snprintf(gap, sizeof gap, "%+.1f %%", 100.0 * (analytic - flight_cd) / std::abs(flight_cd));
      }
      std::printf("| %.1f | %.1f | %zu | %.5g | %.5g | %.5g | %s |\n", x(0), x(1), i, analytic + 0.0,
                  model_cd + 0.0, flight_cd + 0.0, gap);
    }
  }
  std::printf("\nworst relative gap, model derivative vs central differences of the model: %.2e\n",
              worst_formula);
  return 0;
}
