// bench_flight: times the nominal unshaped 15-s flight (spec §3) at the default
// tolerance, the cost of one right-hand-side evaluation, and Boost.Odeint's
// runge_kutta_dopri5 (dense output) and runge_kutta_fehlberg78 (controlled) on the
// same right-hand side at the loosest tolerance that reaches the same accuracy in R.
//
// Usage: bench_flight [repetitions=51]   full benchmark
//        bench_flight --flights N          only N default flights (for callgrind/perf)
//        bench_flight --sweep              worst |ΔR| per tolerance over the (m, L) grids
// Every time is reported as the minimum and the median of `repetitions` runs, with the
// load average before and after: on a shared machine the minimum is the least disturbed
// run and the median the typical one; ratios are taken from the same run only.
#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "dynamics/flight.hpp"

namespace gsa = gsashape::dynamics;
namespace odeint = boost::numeric::odeint;

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kDuration = 15.0;
using Clock = std::chrono::steady_clock;
using OdeState = std::array<double, gsa::kStateSize>;

struct Timing {
  double min = 0, median = 0;  // [s]
};

template <class F>
Timing time_runs(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return Timing{t.front(), t[t.size() / 2]};
}

// The first three fields of /proc/loadavg (1, 5, 15 min), or "n/a".
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "n/a";
  return a + " " + b + " " + c;
}

// The same closed-loop RHS behind odeint's std::array state, counting evaluations.
struct OdeSystem {
  const gsa::ClosedLoop* sys;
  long* count;
  void operator()(const OdeState& x, OdeState& dxdt, double t) const {
    ++*count;
    const Eigen::Map<const gsa::State> xm(x.data());
    gsa::State d;
    (*sys)(gsa::State(xm), d, t);
    Eigen::Map<gsa::State>(dxdt.data()) = d;
  }
};

struct PeerResult {
  double range_alpha_deg = 0, range_beta_deg = 0;
  long rhs = 0, steps = 0;
};

struct Range {
  double lo = 0, hi = 0;  // α, β start at 0
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// Extremes from the dopri5 dense output: a sign change of α̇ over a step is refined by
// bisection on calc_state (odeint has no component interpolation).
PeerResult run_dopri5(const gsa::ClosedLoop& cl, double tol) {
  PeerResult r;
  OdeSystem sys{&cl, &r.rhs};
  auto stepper = odeint::make_dense_output(tol, tol, odeint::runge_kutta_dopri5<OdeState>());
  OdeState x{};
  stepper.initialize(x, 0.0, 1e-4);
  Range ra, rb;
  OdeState tmp;
  while (stepper.current_time() < kDuration) {
    stepper.do_step(sys);
    ++r.steps;
    const double t0 = stepper.previous_time();
    const double t1 = std::min(stepper.current_time(), kDuration);
    for (int k : {gsa::kAlpha, gsa::kBeta}) {
      Range& rg = k == gsa::kAlpha ? ra : rb;
      const int v = gsa::kStateQd + k;
      double a = t0, b = t1, ga = stepper.previous_state()[v];
      stepper.calc_state(t1, tmp);
      double gb = tmp[v];
      rg.add(tmp[k]);
      if (ga * gb < 0) {
        for (int it = 0; it < 50; ++it) {
          const double c = 0.5 * (a + b);
          stepper.calc_state(c, tmp);
          if ((tmp[v] > 0) == (ga > 0)) {
            a = c;
            ga = tmp[v];
          } else {
            b = c;
          }
        }
        stepper.calc_state(0.5 * (a + b), tmp);
        rg.add(tmp[k]);
      }
    }
  }
  r.range_alpha_deg = (ra.hi - ra.lo) * kRadToDeg;
  r.range_beta_deg = (rb.hi - rb.lo) * kRadToDeg;
  return r;
}

// GCC 12 flags odeint's own copy of a default-constructed rkf78 stepper inside
// make_controlled as "used uninitialized" (a false positive in Boost's headers).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Extremes from a controlled rkf78 without dense output: cubic Hermite root of α̇, then
// α from the quintic Hermite interpolant (α, α̇, α̈ at both ends; O(h^6)).
PeerResult run_rkf78(const gsa::ClosedLoop& cl, double tol) {
  PeerResult r;
  OdeSystem sys{&cl, &r.rhs};
  auto stepper = odeint::make_controlled(tol, tol, odeint::runge_kutta_fehlberg78<OdeState>());
  OdeState x{}, dxdt, x_old, dxdt_old;
  double t = 0.0, dt = 1e-4;
  sys(x, dxdt, t);
  Range ra, rb;
  while (t < kDuration) {
    dt = std::min(dt, kDuration - t);
    x_old = x;
    dxdt_old = dxdt;
    const double t_old = t;
    if (stepper.try_step(sys, x, dxdt, t, dt) != odeint::success) continue;
    ++r.steps;
    sys(x, dxdt, t);
    const double h = t - t_old;
    for (int k : {gsa::kAlpha, gsa::kBeta}) {
      Range& rg = k == gsa::kAlpha ? ra : rb;
      const int v = gsa::kStateQd + k;
      rg.add(x[k]);
      const double p0 = x_old[k], p1 = x[k], v0 = x_old[v], v1 = x[v];
      const double a0 = dxdt_old[v], a1 = dxdt[v];
      if (v0 * v1 >= 0) continue;
      const auto vel = [&](double s) {  // cubic Hermite of α̇
        const double s2 = s * s, s3 = s2 * s;
        return (2 * s3 - 3 * s2 + 1) * v0 + (s3 - 2 * s2 + s) * h * a0 + (-2 * s3 + 3 * s2) * v1 +
               (s3 - s2) * h * a1;
      };
      double lo = 0, hi = 1;
      for (int it = 0; it < 50; ++it) {
        const double c = 0.5 * (lo + hi);
        ((vel(c) > 0) == (v0 > 0) ? lo : hi) = c;
      }
      const double s = 0.5 * (lo + hi), s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
      const double h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5, h1 = s - 6 * s3 + 8 * s4 - 3 * s5,
                   h2 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5), h3 = 10 * s3 - 15 * s4 + 6 * s5,
                   h4 = -4 * s3 + 7 * s4 - 3 * s5, h5 = 0.5 * (s3 - 2 * s4 + s5);
      rg.add(h0 * p0 + h1 * h * v0 + h2 * h * h * a0 + h3 * p1 + h4 * h * v1 + h5 * h * h * a1);
    }
  }
  r.range_alpha_deg = (ra.hi - ra.lo) * kRadToDeg;
  r.range_beta_deg = (rb.hi - rb.lo) * kRadToDeg;
  return r;
}
#pragma GCC diagnostic pop

// A robust-like three-impulse shaper (ZV squared at 0.56 Hz, ζ = 0.03), as in flight_test.
gsa::Shaper zv2() {
  const double k = std::exp(-0.03 * std::numbers::pi / std::sqrt(1 - 0.03 * 0.03));
  const double d = (1 + k) * (1 + k);
  const double half = 1.0 / (2 * 0.56);
  return gsa::Shaper{{0.0, half, 2 * half}, {1 / d, 2 * k / d, k * k / d}};
}

// The evidence behind the default tolerance: for each tolerance, the worst |ΔR| over a
// 5 x 17 grid of (m, L), shaped and unshaped, against the same flight at 1e-13, in the
// paper's box and in the wider one; plus the reference's own spread (1e-12 vs 1e-13).
int sweep() {
  struct Box {
    const char* name;
    double m0, m1, l0, l1;
  };
  const std::vector<double> tols{1e-7, 3e-8, 1e-8, 5e-9, 3e-9, 2e-9, 1e-9};
  const gsa::ControllerParams ctrl;
  const auto fly = [&](const gsa::PlantParams& p, const gsa::Reference& r, double tol) {
    gsa::FlightOptions o;
    if (tol > 0) o.integrator.rtol = o.integrator.atol = tol;
    return gsa::simulate_flight(p, ctrl, r, o);
  };
  const gsa::IntegratorOptions def;
  std::printf("default rtol = %.1e, atol = %.1e\n", def.rtol, def.atol);
  for (const Box& box : {Box{"paper box m [0.2, 1], L [0.2, 1.8]", 0.2, 1.0, 0.2, 1.8},
                         Box{"wide box m [0.5, 2], L [0.5, 3]", 0.5, 2.0, 0.5, 3.0}}) {
    std::vector<double> worst(tols.size(), 0.0);
    std::vector<long> rhs(tols.size(), 0);
    double worst_default = 0, ref_spread = 0;
    long rhs_default = 0;
    int points = 0;
    for (int shaped = 0; shaped < 2; ++shaped) {
      const gsa::Reference r =
          shaped ? gsa::Reference::paper_step(zv2()) : gsa::Reference::paper_step();
      for (int i = 0; i < 5; ++i) {
        for (int j = 0; j < 17; ++j) {
          gsa::PlantParams p;
          p.payload_mass = box.m0 + (box.m1 - box.m0) * i / 4.0;
          p.cable_length = box.l0 + (box.l1 - box.l0) * j / 16.0;
          const gsa::FlightResult ref = fly(p, r, 1e-13);
          const auto err = [&](const gsa::FlightResult& f) {
            // NaN-safe: a failed or non-finite flight counts as an infinite error.
            const double e = std::max(std::abs(f.range_alpha_deg - ref.range_alpha_deg),
                                      std::abs(f.range_beta_deg - ref.range_beta_deg));
            return f.status == gsa::IntegrationStatus::kSuccess && std::isfinite(e) ? e : 1e300;
          };
          ref_spread = std::max(ref_spread, err(fly(p, r, 1e-12)));
          for (std::size_t t = 0; t < tols.size(); ++t) {
            const gsa::FlightResult f = fly(p, r, tols[t]);
            worst[t] = std::max(worst[t], err(f));
            rhs[t] += f.rhs_evaluations;
          }
          const gsa::FlightResult f = fly(p, r, 0.0);
          worst_default = std::max(worst_default, err(f));
          rhs_default += f.rhs_evaluations;
          ++points;
        }
      }
    }
    std::printf("%s, %d flights (5 x 17, shaped and unshaped); reference spread %.1e deg\n",
                box.name, points, ref_spread);
    std::printf("  %9s %14s %10s %12s\n", "tol", "worst |dR|", "margin", "mean rhs");
    for (std::size_t t = 0; t < tols.size(); ++t) {
      std::printf("  %9.0e %14.2e %9.1fx %12.0f\n", tols[t], worst[t], 1e-6 / worst[t],
                  static_cast<double>(rhs[t]) / points);
    }
    std::printf("  %9s %14.2e %9.1fx %12.0f\n", "default", worst_default, 1e-6 / worst_default,
                static_cast<double>(rhs_default) / points);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const gsa::PlantParams plant;
  const gsa::ControllerParams ctrl;
  const gsa::Reference ref = gsa::Reference::paper_step();
  const gsa::ClosedLoop cl{plant, ctrl, ref.affine_on(0.0, kDuration)};

  if (argc > 1 && std::strcmp(argv[1], "--sweep") == 0) return sweep();
  if (argc > 2 && std::strcmp(argv[1], "--flights") == 0) {
    // Fixed work for instruction counting: callgrind's count per flight is this run's
    // total over N minus the setup, independent of the machine's load.
    const int n = std::atoi(argv[2]);
    const gsa::FlightOptions def;
    double sink = 0;
    long rhs = 0;
    for (int i = 0; i < n; ++i) {
      const gsa::FlightResult f = gsa::simulate_flight(plant, ctrl, ref, def);
      sink += f.range_alpha_deg;
      rhs = f.rhs_evaluations;
    }
    std::printf("%d default flights, %ld rhs evaluations each, mean R_alpha %.10f deg\n", n, rhs,
                n > 0 ? sink / n : 0.0);
    return 0;
  }
  const int reps = argc > 1 ? std::atoi(argv[1]) : 51;
  if (reps < 1) {
    std::fprintf(stderr, "bench_flight: repetitions = %s: expected an integer >= 1\n", argv[1]);
    return 2;
  }
  const std::string load_before = load_average();

  // Converged R: our integrator at 1e-13 (R changes by < 1e-12 deg below 1e-11).
  gsa::FlightOptions tight;
  tight.integrator.rtol = tight.integrator.atol = 1e-13;
  const gsa::FlightResult conv = gsa::simulate_flight(plant, ctrl, ref, tight);
  const auto r_error = [&](double ra, double rb) {
    return std::max(std::abs(ra - conv.range_alpha_deg), std::abs(rb - conv.range_beta_deg));
  };

  // 1. One RHS evaluation, at a state mid-flight.
  gsa::State x = gsa::State::Zero(), dx;
  {
    gsa::FlightOptions o;
    o.duration = 2.0;
    o.on_step = [&](double, double, const gsa::State& s) { x = s; };
    gsa::simulate_flight(plant, ctrl, ref, o);
  }
  // Short chunks, many repetitions: the minimum and median then ignore preemption.
  const int n_rhs = 5000;
  const Timing t_rhs = time_runs(201, [&] {
    for (int i = 0; i < n_rhs; ++i) {
      x[0] += 1e-300;  // defeat hoisting
      cl(x, dx, 1.0);
    }
  });

  // 2. Our flight at the default tolerance.
  const gsa::FlightOptions def;
  gsa::FlightResult ours;
  const Timing t_ours =
      time_runs(reps, [&] { ours = gsa::simulate_flight(plant, ctrl, ref, def); });
  const double e_ours = r_error(ours.range_alpha_deg, ours.range_beta_deg);

  std::printf("bench_flight: nominal unshaped 15-s paper flight, %d repetitions each\n", reps);
  std::printf("load average before: %s\n", load_before.c_str());
  std::printf("converged R_alpha = %.10f deg, R_beta = %.10f deg (DOP853 at 1e-13)\n",
              conv.range_alpha_deg, conv.range_beta_deg);
  std::printf("rhs evaluation: min %.1f ns, median %.1f ns\n", t_rhs.min / n_rhs * 1e9,
              t_rhs.median / n_rhs * 1e9);
  std::printf("%-34s %9s %9s %9s %7s %8s %11s\n", "integrator", "tol", "min [ms]", "med [ms]",
              "steps", "rhs", "|dR| [deg]");
  const auto row = [](const char* name, double tol, const Timing& t, long steps, long rhs,
                      double err, const char* note) {
    std::printf("%-34s %9.0e %9.3f %9.3f %7ld %8ld %11.2e  %s\n", name, tol, t.min * 1e3,
                t.median * 1e3, steps, rhs, err, note);
  };
  row("gsashape DOP853 (default)", def.integrator.rtol, t_ours, ours.steps, ours.rhs_evaluations,
      e_ours, "");

  // Ours at the loosest grid tolerance that still meets the 1e-6 deg contract.
  const std::vector<double> grid{1e-6,  3e-7,  1e-7,  3e-8,  1e-8,  3e-9, 1e-9,
                                 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12};
  constexpr double kContract = 1e-6;  // spec §4 [deg]
  Timing t_ours_contract;
  for (double tol : grid) {
    gsa::FlightOptions o;
    o.integrator.rtol = o.integrator.atol = tol;
    gsa::FlightResult f = gsa::simulate_flight(plant, ctrl, ref, o);
    const double e = r_error(f.range_alpha_deg, f.range_beta_deg);
    if (e > kContract) continue;
    t_ours_contract = time_runs(reps, [&] { f = gsa::simulate_flight(plant, ctrl, ref, o); });
    row("gsashape DOP853 (loosest)", tol, t_ours_contract, f.steps, f.rhs_evaluations, e,
        "(target 1.0e-06 deg)");
    break;
  }

  // 3. Peers: the loosest grid tolerance whose R error meets (a) the contract and (b) the
  // accuracy our default actually delivers.
  Timing best_same{1e300, 1e300}, best_contract{1e300, 1e300};
  const char* best_same_name = "none";
  for (int which = 0; which < 2; ++which) {
    const char* name = which == 0 ? "odeint runge_kutta_dopri5 dense" : "odeint rk_fehlberg78 ctrl";
    const auto run = [&](double tol) {
      return which == 0 ? run_dopri5(cl, tol) : run_rkf78(cl, tol);
    };
    for (const double target : {kContract, e_ours}) {
      double tol_ok = 0;
      for (double tol : grid) {
        const PeerResult pr = run(tol);
        if (r_error(pr.range_alpha_deg, pr.range_beta_deg) <= target) {
          tol_ok = tol;
          break;
        }
      }
      if (tol_ok == 0) {
        std::printf("%-34s no grid tolerance reaches %.1e deg\n", name, target);
        continue;
      }
      PeerResult pr;
      const Timing tp = time_runs(reps, [&] { pr = run(tol_ok); });
      Timing& best = target == kContract ? best_contract : best_same;
      // The best peer is the one with the lowest median; its minimum goes with it.
      if (tp.median < best.median) {
        best = tp;
        if (target != kContract) best_same_name = name;
      }
      char note[64];
      std::snprintf(note, sizeof note, "(target %.1e deg)", target);
      row(name, tol_ok, tp, pr.steps, pr.rhs, r_error(pr.range_alpha_deg, pr.range_beta_deg),
          note);
    }
  }
  std::printf("load average after: %s\n", load_average().c_str());
  std::printf("ratio ours(default) / best peer (%s) at the same accuracy (%.1e deg): "
              "median %.2f, min %.2f\n",
              best_same_name, e_ours, t_ours.median / best_same.median,
              t_ours.min / best_same.min);
  std::printf("ratio ours(loosest) / best peer at the 1e-6 deg contract: median %.2f, min %.2f\n",
              t_ours_contract.median / best_contract.median,
              t_ours_contract.min / best_contract.min);
  return 0;
}
