// The design's gradients against central differences (issue 13, docs/benchmarks.md):
// for the robust classic shaper of the paper's modes, at the corners and the centre
// of the paper's (m, L) box, the derivative of R_alpha with respect to each impulse
// time T_i three ways:
//   - "model": the linearised-superposition model's own derivative (envelope theorem);
//   - "model CD": central differences of that model (step h_model): checks the formula;
//   - "flight CD": central differences of full flights (step h_flight): what the
//     optimiser really needs, so the gap to "model" is the model's error, which the
//     trust region corrects with full-flight values and Jacobians at every centre.
// Usage: bench_gradients [h_model_s] [h_flight_s] [repeats]   (defaults 1e-5, 2e-4 and 7: the
// robust shaper has two impulses 0.6 ms apart, which a larger step would reorder)
// Prints Markdown tables: the model's derivatives above; then the flight sensitivities
// (dynamics::simulate_flight_sensitivity, issue 13) against central differences of full
// flights, and the wall time of one sensitivity flight against the n + 1 plain flights of
// the forward-difference Jacobian it would replace, measured in the same run.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dynamics/flight_sensitivity.hpp"
#include "dynamics/scenario.hpp"
#include "shaping/classic.hpp"
#include "shaping/design/optimizer.hpp"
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

dyn::FlightScenario at_point(const dyn::FlightScenario& base, const Eigen::VectorXd& x,
                             double tol) {
  dyn::FlightScenario s = base;
  dyn::scenario_parameter(s, "mass") = x(0);
  dyn::scenario_parameter(s, "length") = x(1);
  if (tol > 0.0) s.options.integrator.rtol = s.options.integrator.atol = tol;
  return s;
}

dyn::FlightResult fly(const dyn::FlightScenario& s, const dyn::Shaper& shaper) {
  const auto r =
      dyn::simulate_flight(s.plant, s.controller, dyn::Reference::paper_step(shaper), s.options);
  if (r.status != dyn::IntegrationStatus::kSuccess) {
    std::fprintf(stderr, "bench_gradients: a flight failed\n");
    std::exit(1);
  }
  return r;
}

dyn::FlightSensitivity fly_sensitivity(const dyn::FlightScenario& s, const dyn::Shaper& shaper) {
  auto r = dyn::simulate_flight_sensitivity(s.plant, s.controller,
                                            dyn::Reference::paper_step(shaper), s.options);
  if (r.flight.status != dyn::IntegrationStatus::kSuccess) {
    std::fprintf(stderr, "bench_gradients: a sensitivity flight failed\n");
    std::exit(1);
  }
  return r;
}

// A feasible direction in (T, A): T_i alone (i >= 1; T_0 = 0 is fixed) or amplitude moved
// from A_0 to A_i.
struct Direction {
  std::size_t i;
  bool time;
  dyn::Shaper moved(const dyn::Shaper& s, double h) const {
    std::vector<double> t = s.times(), a = s.amplitudes();
    if (time) {
      t[i] += h;
    } else {
      a[i] += h;
      a[0] -= h;
    }
    return dyn::Shaper(std::move(t), std::move(a));
  }
  double along(const Eigen::VectorXd& g) const {
    const auto n = static_cast<Eigen::Index>(g.size() / 2);
    const auto k = static_cast<Eigen::Index>(i);
    return time ? g(k) : g(n + k) - g(n);
  }
  std::string name() const {
    return time ? "T_" + std::to_string(i) : "A_" + std::to_string(i) + "-A_0";
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The flight sensitivities against central differences of flights, and their cost.
void sensitivity_section(const dyn::FlightScenario& base, const dyn::Shaper& robust,
                         const Eigen::MatrixXd& points, int repeats) {
  constexpr double kTight = 1e-11;  // the reference flights' rtol = atol
  constexpr double kH = 1e-4;       // [s] and [-]: +-2h keeps the 0.6 ms gap ordered
  std::vector<Direction> dirs;
  for (std::size_t i = 1; i < robust.size(); ++i) dirs.push_back({i, true});
  for (std::size_t i = 1; i < robust.size(); ++i) dirs.push_back({i, false});

  std::printf("\n### Flight sensitivities against central differences of flights\n\n");
  std::printf(
      "Directions: T_i alone (i = 1..%zu) and A_i - A_0 (i = 1..%zu), %zu in all. "
      "Central differences of flights at rtol = atol = %.0e, h = %.0e (s or unit "
      "amplitude); their error bound is |CD(2h) - CD(h)| + 2 delta / h, delta = 2e-9 deg. "
      "'rel. gap' is max |g - CD| / max |CD| over the directions.\n\n",
      robust.size() - 1, robust.size() - 1, dirs.size(), kTight, kH);
  std::printf(
      "| m [kg] | L [m] | output | max abs CD | rel. gap, sens. at 2e-9 | rel. gap, sens. at "
      "1e-11 | rel. gap, sens. at 1e-6 | CD error bound (rel.) | worst direction |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  double worst_default = 0.0, worst_tight = 0.0, worst_loose = 0.0, worst_bound = 0.0;
  for (Eigen::Index p = 0; p < points.rows(); ++p) {
    const Eigen::VectorXd x = points.row(p).transpose();
    const auto tight = at_point(base, x, kTight);
    const auto s_default = fly_sensitivity(at_point(base, x, 0.0), robust);
    const auto s_tight = fly_sensitivity(tight, robust);
    const auto s_loose = fly_sensitivity(at_point(base, x, 1e-6), robust);
    std::array<std::vector<double>, 2> cd1, cd2;
    for (const Direction& d : dirs) {
      std::array<dyn::FlightResult, 4> f;
      const std::array<double, 4> hs{-2 * kH, -kH, kH, 2 * kH};
      for (int j = 0; j < 4; ++j) f[j] = fly(tight, d.moved(robust, hs[j]));
      for (int a = 0; a < 2; ++a) {
        const auto R = [a](const dyn::FlightResult& r) {
          return a == 0 ? r.range_alpha_deg : r.range_beta_deg;
        };
        cd1[a].push_back((R(f[2]) - R(f[1])) / (2 * kH));
        cd2[a].push_back((R(f[3]) - R(f[0])) / (4 * kH));
      }
    }
    for (int a = 0; a < 2; ++a) {
      const auto grad = [a](const dyn::FlightSensitivity& s) {
        return a == 0 ? s.range_alpha_gradient : s.range_beta_gradient;
      };
      double scale = 0.0, g_def = 0.0, g_tight = 0.0, g_loose = 0.0, bound = 0.0;
      std::size_t worst_dir = 0;
      for (std::size_t k = 0; k < dirs.size(); ++k) scale = std::max(scale, std::abs(cd1[a][k]));
      for (std::size_t k = 0; k < dirs.size(); ++k) {
        const double gap = std::abs(dirs[k].along(grad(s_default)) - cd1[a][k]);
        if (gap > g_def) g_def = gap, worst_dir = k;
        g_tight = std::max(g_tight, std::abs(dirs[k].along(grad(s_tight)) - cd1[a][k]));
        g_loose = std::max(g_loose, std::abs(dirs[k].along(grad(s_loose)) - cd1[a][k]));
        bound = std::max(bound, std::abs(cd2[a][k] - cd1[a][k]) + 2 * 2e-9 / kH);
      }
      const double rel = scale > 0 ? 1.0 / scale : 0.0;
      worst_default = std::max(worst_default, g_def * rel);
      worst_tight = std::max(worst_tight, g_tight * rel);
      worst_loose = std::max(worst_loose, g_loose * rel);
      worst_bound = std::max(worst_bound, bound * rel);
      std::printf("| %.1f | %.1f | %s | %.4g | %.1e | %.1e | %.1e | %.1e | %s |\n", x(0), x(1),
                  a == 0 ? "R_alpha" : "R_beta", scale, g_def * rel, g_tight * rel, g_loose * rel,
                  bound * rel, dirs[worst_dir].name().c_str());
    }
  }
  std::printf(
      "\nworst relative gap, sensitivities vs central differences of flights: %.1e "
      "(sensitivities at the default 2e-9), %.1e (at 1e-11), %.1e (at the loop's 1e-6); "
      "central differences' own error bound %.1e\n",
      worst_default, worst_tight, worst_loose, worst_bound);

  // Cost: one sensitivity flight against the design's forward-difference Jacobian, n + 1
  // flights at the box point of the robust shaper and its n probes (fd_step in the box).
  gs::DesignProblem problem;
  problem.impulses = robust.size();
  problem.duration = robust.duration();
  problem.objective = {gs::ObjectiveTerm{}};
  const gs::ShaperParameterization param(problem);
  const std::vector<double> x0 = param.from_shaper(robust);
  const std::size_t n = param.size();
  std::vector<dyn::Shaper> probes{param.to_shaper(x0)};
  for (std::size_t i = 0; i < n; ++i) {
    auto xi = x0;
    const double h = xi[i] + 1e-4 <= 1.0 ? 1e-4 : -1e-4;
    xi[i] += h;
    probes.push_back(param.to_shaper(xi));
  }
  const Eigen::MatrixXd seed = param.jacobian(x0);  // d(T, A)/dx, 2N x n
  const auto fly_box = [&](const dyn::FlightScenario& sc) {
    auto r = dyn::simulate_flight_sensitivity(
        sc.plant, sc.controller, dyn::Reference::paper_step(probes.front()), sc.options, seed);
    if (r.flight.status != dyn::IntegrationStatus::kSuccess) {
      std::fprintf(stderr, "bench_gradients: a sensitivity flight failed\n");
      std::exit(1);
    }
    return r;
  };
  std::printf("\n### Cost: one sensitivity flight against n + 1 = %zu plain flights\n\n", n + 1);
  std::printf(
      "n = %zu box parameters (9 impulses, t_f fixed at %.4f s; the design's stick-breaking "
      "map). Wall time [ms], min / median of %d repeats, the three interleaved in each repeat: "
      "the sensitivity flight along the 2N = %zu coordinates (T, A), the one along the n box "
      "directions (directions = the map's Jacobian d(T, A)/dx), and the n + 1 flights of the "
      "design's forward-difference Jacobian (fd_step 1e-4 in the box). Ratio = sensitivity "
      "/ (n + 1 flights), by the medians. RHS = right-hand-side evaluations. Accuracy of "
      "dR/dx (R_alpha and R_beta, worst over both and the n entries of max |g - g_ref| / "
      "max |g_ref|) against the box sensitivity flown at rtol = atol = 1e-11.\n\n",
      n, robust.duration(), repeats, 2 * robust.size());
  std::printf(
      "| rtol | m [kg] | L [m] | sens. 2N min / med | sens. box min / med | %zu flights min / "
      "med | ratio 2N | ratio box | RHS 2N / box / flights | error of dR/dx: sens. box | "
      "error: forward differences |\n",
      n + 1);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const double tol : {0.0, 1e-6}) {
    double ss = 0.0, sb = 0.0, sf = 0.0, worst_sens = 0.0, worst_fd = 0.0;
    for (Eigen::Index p = 0; p < points.rows(); ++p) {
      const Eigen::VectorXd x = points.row(p).transpose();
      const auto sc = at_point(base, x, tol);
      const auto ref = fly_box(at_point(base, x, kTight));
      std::vector<double> t_sens, t_box, t_fd;
      long rhs_sens = 0, rhs_box = 0, rhs_fd = 0;
      std::array<Eigen::VectorXd, 2> g_box, g_fd;
      for (int r = 0; r < repeats; ++r) {
        auto t0 = std::chrono::steady_clock::now();
        const auto sens = fly_sensitivity(sc, probes.front());
        t_sens.push_back(seconds_since(t0));
        rhs_sens = sens.flight.rhs_evaluations + sens.sensitivity_rhs_evaluations;
        t0 = std::chrono::steady_clock::now();
        const auto box = fly_box(sc);
        t_box.push_back(seconds_since(t0));
        rhs_box = box.flight.rhs_evaluations + box.sensitivity_rhs_evaluations;
        g_box = {box.range_alpha_gradient, box.range_beta_gradient};
        t0 = std::chrono::steady_clock::now();
        rhs_fd = 0;
        std::vector<dyn::FlightResult> runs;
        for (const auto& probe : probes) {
          runs.push_back(fly(sc, probe));
          rhs_fd += runs.back().rhs_evaluations;
        }
        t_fd.push_back(seconds_since(t0));
        for (int a = 0; a < 2; ++a) {
          const auto R = [a](const dyn::FlightResult& f) {
            return a == 0 ? f.range_alpha_deg : f.range_beta_deg;
          };
          g_fd[a].resize(static_cast<Eigen::Index>(n));
          for (std::size_t i = 0; i < n; ++i) {
            const double h = x0[i] + 1e-4 <= 1.0 ? 1e-4 : -1e-4;
            g_fd[a][static_cast<Eigen::Index>(i)] = (R(runs[i + 1]) - R(runs[0])) / h;
          }
        }
      }
      double e_sens = 0.0, e_fd = 0.0;
      for (int a = 0; a < 2; ++a) {
        const Eigen::VectorXd& g_ref = a == 0 ? ref.range_alpha_gradient : ref.range_beta_gradient;
        const double scale = g_ref.cwiseAbs().maxCoeff();
        e_sens = std::max(e_sens, (g_box[a] - g_ref).cwiseAbs().maxCoeff() / scale);
        e_fd = std::max(e_fd, (g_fd[a] - g_ref).cwiseAbs().maxCoeff() / scale);
      }
      worst_sens = std::max(worst_sens, e_sens);
      worst_fd = std::max(worst_fd, e_fd);
      const double ms = median(t_sens), mb = median(t_box), mf = median(t_fd);
      ss += ms, sb += mb, sf += mf;
      const auto lo = [](const std::vector<double>& v) {
        return 1e3 * *std::min_element(v.begin(), v.end());
      };
      std::printf(
          "| %s | %.1f | %.1f | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f | %.2f | %ld / %ld "
          "/ %ld | %.1e | %.1e |\n",
          tol > 0 ? "1e-6" : "2e-9", x(0), x(1), lo(t_sens), 1e3 * ms, lo(t_box), 1e3 * mb,
          lo(t_fd), 1e3 * mf, ms / mf, mb / mf, rhs_sens, rhs_box, rhs_fd, e_sens, e_fd);
    }
    std::printf("| %s | all 5 | | %.2f | %.2f | %.2f | %.2f | %.2f | | %.1e | %.1e |\n",
                tol > 0 ? "1e-6" : "2e-9", 1e3 * ss, 1e3 * sb, 1e3 * sf, ss / sf, sb / sf,
                worst_sens, worst_fd);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const double h_model = argc > 1 ? std::atof(argv[1]) : 1e-5;
  const double h_flight = argc > 2 ? std::atof(argv[2]) : 2e-4;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 7;
  if (!(h_model > 0.0) || !(h_flight > 0.0) || repeats < 1) {
    std::fprintf(stderr, "bench_gradients: steps must be > 0 s, repeats >= 1\n");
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

  std::printf(
      "| m [kg] | L [m] | i | dR_a/dT_i model | model CD | flight CD | model vs flight |\n");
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
        std::snprintf(gap, sizeof gap, "%+.1f %%",
                      100.0 * (analytic - flight_cd) / std::abs(flight_cd));
      }
      std::printf("| %.1f | %.1f | %zu | %.5g | %.5g | %.5g | %s |\n", x(0), x(1), i,
                  analytic + 0.0, model_cd + 0.0, flight_cd + 0.0, gap);
    }
  }
  std::printf("\nworst relative gap, model derivative vs central differences of the model: %.2e\n",
              worst_formula);
  sensitivity_section(base, robust, points, repeats);
  return 0;
}
