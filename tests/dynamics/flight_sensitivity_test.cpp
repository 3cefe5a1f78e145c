#include "dynamics/flight_sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "test_support.hpp"

using namespace gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::invalid_argument_message;

namespace {

// ZVD at (f [Hz], ζ): (1, 2K, K²)/(1 + K)² at 0, T/2, T (damped half periods).
Shaper zvd(double f, double zeta, double t0 = 0.0) {
  const double k = std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta));
  const double d = (1 + k) * (1 + k);
  const double half = 1.0 / (2 * f * std::sqrt(1 - zeta * zeta));
  return Shaper{{t0, t0 + half, t0 + 2 * half}, {1 / d, 2 * k / d, k * k / d}};
}

// Their convolution (impulse times sorted; the paper's robust shaper is ZVD ⊗ ZVD at its
// two identified modes: 9 impulses, two of them 0.6 ms apart).
Shaper convolve(const Shaper& a, const Shaper& b) {
  std::vector<std::pair<double, double>> imp;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      imp.emplace_back(a.times()[i] + b.times()[j], a.amplitudes()[i] * b.amplitudes()[j]);
    }
  }
  std::sort(imp.begin(), imp.end());
  std::vector<double> t, A;
  for (const auto& [ti, ai] : imp) t.push_back(ti), A.push_back(ai);
  return Shaper(t, A);
}

Shaper robust() { return convolve(zvd(0.5615, 0.0318), zvd(0.5619, 0.0278)); }

FlightOptions tight(double tol) {
  FlightOptions o;
  o.integrator.rtol = tol;
  o.integrator.atol = tol;
  o.record_extremes = true;
  return o;
}

PlantParams plant_at(double m, double L) {
  PlantParams p;
  p.payload_mass = m;
  p.cable_length = L;
  return p;
}

// A feasible direction in (T, A): its entries, and the shaper moved along it by h.
struct Direction {
  std::vector<double> dT, dA;
  std::string name;
  Shaper moved(const Shaper& s, double h) const {
    std::vector<double> t = s.times(), a = s.amplitudes();
    for (std::size_t i = 0; i < t.size(); ++i) t[i] += h * dT[i], a[i] += h * dA[i];
    return Shaper(t, a);
  }
  double along(const Eigen::VectorXd& g) const {
    const std::size_t n = dT.size();
    double d = 0.0;
    for (std::size_t i = 0; i < n; ++i) d += g[static_cast<Eigen::Index>(i)] * dT[i];
    for (std::size_t i = 0; i < n; ++i) d += g[static_cast<Eigen::Index>(n + i)] * dA[i];
    return d;
  }
};

// Every T_i alone (i >= 1, or from 0 when T_0 > 0), and every move of amplitude from A_0
// to A_i (i >= 1): the design's parameters.
std::vector<Direction> directions(const Shaper& s) {
  const std::size_t n = s.size();
  std::vector<Direction> out;
  for (std::size_t i = s.times()[0] > 0.0 ? 0 : 1; i < n; ++i) {
    Direction d{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0), "T_" + std::to_string(i)};
    d.dT[i] = 1.0;
    out.push_back(d);
  }
  for (std::size_t i = 1; i < n; ++i) {
    Direction d{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0),
                "A_" + std::to_string(i) + " - A_0"};
    d.dA[i] = 1.0;
    d.dA[0] = -1.0;
    out.push_back(d);
  }
  return out;
}

double range_of(const FlightResult& r, int angle) {
  return angle == 0 ? r.range_alpha_deg : r.range_beta_deg;
}

// The interior extremum of `flight` matching `e` (same kind, nearest in time, within dt), or
// nullptr.
const Extremum* match(const std::vector<Extremum>& in, const Extremum& e, double dt) {
  const Extremum* best = nullptr;
  for (const Extremum& x : in) {
    if (x.kind != e.kind || std::abs(x.t - e.t) > dt) continue;
    if (!best || std::abs(x.t - e.t) < std::abs(best->t - e.t)) best = &x;
  }
  return best;
}

}  // namespace

TEST_CASE("flight sensitivity: the nominal flight is simulate_flight's, bit for bit",
          "[dynamics][flight_sensitivity]") {
  for (const double L : {0.2, 1.0, 1.8}) {
    for (const Shaper& s : {Shaper(), zvd(0.56, 0.03), robust()}) {
      const PlantParams p = plant_at(0.6, L);
      const Reference r = Reference::paper_step(s);
      const FlightOptions o = tight(2e-9);
      const FlightResult plain = simulate_flight(p, ControllerParams{}, r, o);
      const FlightSensitivity sens = simulate_flight_sensitivity(p, ControllerParams{}, r, o);
      const FlightResult& f = sens.flight;
      REQUIRE(f.status == IntegrationStatus::kSuccess);
      CHECK(f.range_alpha_deg == plain.range_alpha_deg);
      CHECK(f.range_beta_deg == plain.range_beta_deg);
      CHECK(f.alpha_min_deg == plain.alpha_min_deg);
      CHECK(f.beta_max_deg == plain.beta_max_deg);
      CHECK(f.residual_alpha_deg == plain.residual_alpha_deg);
      CHECK(f.max_tilt_deg == plain.max_tilt_deg);
      CHECK(f.final_position == plain.final_position);
      CHECK(f.steps == plain.steps);
      CHECK(f.rejected_steps == plain.rejected_steps);
      CHECK(f.rhs_evaluations == plain.rhs_evaluations);
      for (int angle = 0; angle < 2; ++angle) {
        const auto& a = angle == 0 ? f.alpha_extremes : f.beta_extremes;
        const auto& b = angle == 0 ? plain.alpha_extremes : plain.beta_extremes;
        const auto& g = angle == 0 ? sens.alpha_extremes_gradient : sens.beta_extremes_gradient;
        REQUIRE(a.size() == b.size());
        REQUIRE(g.size() == a.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
          CHECK(a[i].t == b[i].t);
          CHECK(a[i].value_deg == b[i].value_deg);
          CHECK(a[i].kind == b[i].kind);
          CHECK(g[i].size() == static_cast<Eigen::Index>(2 * s.size()));
          CHECK(g[i].allFinite());
        }
      }
      CHECK(sens.range_alpha_gradient.allFinite());
      CHECK(sens.range_beta_gradient.allFinite());
    }
  }
}

// Tolerances. The central difference (v(θ + hδ) − v(θ − hδ)) / 2h of a flight output v
// differs from its derivative by (a) truncation, c h² (estimated by the difference to the
// central difference at 2h, which is 4 c h²: |CD(2h) − CD(h)| = 3 c h², so 1 x that is a
// bound with 3x margin of c h²), and (b) the flights' integration error δ, amplified to δ/h.
// δ: R at rtol = atol = 1e-11 is within kDelta of R at 1e-13 (checked below). The
// sensitivities carry the directional differences' error: sqrt(eps) relative per
// evaluation, accumulated over ~1000 steps and amplified by the dynamics. Measured at the
// hardest point (m = 0.2 kg, L = 0.2 m, a fast lightly damped swing): changing ε by 0.6 %
// moved dR_α/d(A_1 − A_0) by 2e-5 of its value, and the worst gap seen is 1.1e-5 |g|;
// kSensRel = 1e-5 of |g| covers it together with (a) and (b) (the worst uses half).
constexpr double kTol = 1e-11;
constexpr double kDelta = 2e-9;  // [deg]
constexpr double kSensRel = 1e-5;

TEST_CASE("flight sensitivity: gradients agree with central differences of full flights",
          "[dynamics][flight_sensitivity]") {
  struct Case {
    double m, L;
    Shaper s;
    double h;  // difference step, [s] for times and [-] for amplitudes
  };
  // The robust shaper's two impulses 0.6 ms apart bound its step (times stay ordered).
  const std::vector<Case> cases{{0.6, 1.0, zvd(0.56, 0.03), 1e-3},
                                {0.2, 0.2, robust(), 1e-4},
                                {1.0, 1.8, robust(), 1e-4},
                                {0.3, 0.5, zvd(0.56, 0.03, 0.4), 1e-3}};
  const ControllerParams c;
  double worst_rel = 0.0, worst_ratio = 0.0;
  int compared = 0;
  for (const Case& k : cases) {
    const PlantParams p = plant_at(k.m, k.L);
    const FlightOptions o = tight(kTol);
    const FlightSensitivity sens = simulate_flight_sensitivity(p, c, Reference::paper_step(k.s), o);
    REQUIRE(sens.flight.status == IntegrationStatus::kSuccess);
    {
      const FlightResult ref = simulate_flight(p, c, Reference::paper_step(k.s), tight(1e-13));
      CHECK(std::abs(ref.range_alpha_deg - sens.flight.range_alpha_deg) <= kDelta);
      CHECK(std::abs(ref.range_beta_deg - sens.flight.range_beta_deg) <= kDelta);
    }
    for (const Direction& d : directions(k.s)) {
      std::array<FlightResult, 4> f;  // at -2h, -h, h, 2h
      const double steps[4] = {-2 * k.h, -k.h, k.h, 2 * k.h};
      for (int j = 0; j < 4; ++j) {
        f[j] = simulate_flight(p, c, Reference::paper_step(d.moved(k.s, steps[j])), o);
        REQUIRE(f[j].status == IntegrationStatus::kSuccess);
      }
      // Outputs: R_α, R_β, and every interior extremum of α and β above 0.05° in size
      // (matched by kind and time in the moved flights).
      for (int angle = 0; angle < 2; ++angle) {
        const auto& ex = angle == 0 ? sens.flight.alpha_extremes : sens.flight.beta_extremes;
        const auto& gx = angle == 0 ? sens.alpha_extremes_gradient : sens.beta_extremes_gradient;
        struct Output {
          std::string what;
          double g;
          std::array<double, 4> v;
          bool ok = true;
        };
        std::vector<Output> outputs;
        {
          Output r{angle == 0 ? "R_alpha" : "R_beta",
                   d.along(angle == 0 ? sens.range_alpha_gradient : sens.range_beta_gradient),
                   {}};
          for (int j = 0; j < 4; ++j) r.v[j] = range_of(f[j], angle);
          outputs.push_back(r);
        }
        for (std::size_t i = 0; i < ex.size(); ++i) {
          if (ex[i].kind == 0 || std::abs(ex[i].value_deg) < 0.05) continue;
          Output e{(angle == 0 ? "alpha extremum at t = " : "beta extremum at t = ") +
                       std::to_string(ex[i].t),
                   d.along(gx[i]),
                   {}};
          for (int j = 0; j < 4; ++j) {
            const auto& moved = angle == 0 ? f[j].alpha_extremes : f[j].beta_extremes;
            const Extremum* m = match(moved, ex[i], 0.05);
            e.ok = e.ok && m != nullptr;
            e.v[j] = m ? m->value_deg : 0.0;
          }
          if (e.ok) outputs.push_back(e);
        }
        for (const Output& out : outputs) {
          const double cd1 = (out.v[2] - out.v[1]) / (2 * k.h);
          const double cd2 = (out.v[3] - out.v[0]) / (4 * k.h);
          const double tol =
              std::abs(cd2 - cd1) + 2 * kDelta / k.h + kSensRel * std::abs(out.g) + 1e-12;
          INFO("m = " << k.m << ", L = " << k.L << ", " << d.name << ", " << out.what
                      << ": gradient " << out.g << ", central differences " << cd1
                      << " (2h: " << cd2 << "), tolerance " << tol);
          CHECK(std::isfinite(out.g));
          CHECK(std::abs(out.g - cd1) <= tol);  // false on NaN
          worst_ratio = std::max(worst_ratio, std::abs(out.g - cd1) / tol);
          if (std::abs(cd1) > 1e-3)
            worst_rel = std::max(worst_rel, std::abs(out.g - cd1) / std::abs(cd1));
          ++compared;
        }
      }
    }
  }
  WARN("compared " << compared << " derivatives; worst relative gap " << worst_rel
                   << ", worst gap / tolerance " << worst_ratio);
  CHECK(compared > 100);
}

constexpr double kShiftRel = 1e-5;

TEST_CASE("flight sensitivity: moving every impulse together moves no interior extremum",
          "[dynamics][flight_sensitivity]") {
  // With the payload at the controller's nominal mass, the all-zero state is an equilibrium
  // until the first impulse (thrust m_c g holds M + m), and the closed loop is autonomous on
  // [T_0, ∞): shifting every T_i by τ (T_0 > 0 stays >= 0) shifts the flight by τ. Each
  // interior extremum keeps its value, so Σ_i ∂v/∂T_i = 0 (exactly, up to the
  // sensitivities' own error).
  const ControllerParams c;
  for (const double L : {0.3, 1.5}) {
    const PlantParams p = plant_at(c.nominal_payload_mass, L);
    const Shaper s = convolve(zvd(0.5615, 0.0318, 0.5), zvd(0.5619, 0.0278));
    const FlightSensitivity sens =
        simulate_flight_sensitivity(p, c, Reference::paper_step(s), tight(1e-10));
    REQUIRE(sens.flight.status == IntegrationStatus::kSuccess);
    const auto n = static_cast<Eigen::Index>(s.size());
    // The flight's scale: the largest ∂v/∂T_i of any interior extremum.
    double scale = 0.0;
    for (const auto* gx : {&sens.alpha_extremes_gradient, &sens.beta_extremes_gradient}) {
      for (const auto& g : *gx) scale = std::max(scale, g.head(n).cwiseAbs().maxCoeff());
    }
    REQUIRE(scale > 1.0);  // [deg/s]
    int checked = 0;
    double worst = 0.0;
    for (int angle = 0; angle < 2; ++angle) {
      const auto& ex = angle == 0 ? sens.flight.alpha_extremes : sens.flight.beta_extremes;
      const auto& gx = angle == 0 ? sens.alpha_extremes_gradient : sens.beta_extremes_gradient;
      for (std::size_t i = 0; i < ex.size(); ++i) {
        if (ex[i].kind == 0) continue;
        const double shift = gx[i].head(n).sum();
        INFO("L = " << L << ", extremum at t = " << ex[i].t << " (" << ex[i].value_deg
                    << " deg): sum " << shift << " deg/s, flight scale " << scale << " deg/s");
        CHECK(std::abs(shift) <= kShiftRel * scale);  // false on NaN
        worst = std::max(worst, std::abs(shift) / scale);
        ++checked;
      }
    }
    WARN("L = " << L << ": " << checked << " extremes, worst |sum| / scale " << worst);
    CHECK(checked > 10);
  }
}

TEST_CASE("flight sensitivity: an impulse after the horizon and an unshaped step",
          "[dynamics][flight_sensitivity]") {
  FlightOptions o;
  o.duration = 3.0;
  const Shaper s({0.0, 1.0, 4.0}, {0.5, 0.3, 0.2});
  const FlightSensitivity sens =
      simulate_flight_sensitivity(PlantParams{}, ControllerParams{}, Reference::paper_step(s), o);
  REQUIRE(sens.flight.status == IntegrationStatus::kSuccess);
  // Causality: the impulse at 4 s > 3 s moves nothing (time and, from p0 = 0, amplitude).
  CHECK(sens.range_alpha_gradient[2] == 0.0);
  CHECK(sens.range_alpha_gradient[5] == 0.0);
  CHECK(sens.range_alpha_gradient.head(2).cwiseAbs().maxCoeff() > 0.0);
  CHECK(sens.final_state_sensitivity.rows() == kStateSize);
  CHECK(sens.final_state_sensitivity.cols() == 6);
  CHECK(sens.final_state_sensitivity.allFinite());
  CHECK(sens.sensitivity_rhs_evaluations > sens.flight.rhs_evaluations);
}

TEST_CASE("flight sensitivity: a reference that is not a shaped step throws naming the field",
          "[dynamics][flight_sensitivity]") {
  const PlantParams p;
  const ControllerParams c;
  const FlightOptions o;
  CHECK_THAT(invalid_argument_message([&] {
               simulate_flight_sensitivity(
                   p, c, Reference::velocity_pulse(Eigen::Vector3d(1.0, 0.0, 0.0), 2.0), o);
             }),
             Contains("reference.pieces has 2 entries"));
  CHECK_THAT(invalid_argument_message([&] {
               simulate_flight_sensitivity(
                   p, c,
                   Reference::from_pieces(
                       Eigen::Vector3d::Zero(),
                       {Reference::Piece{0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0)}}),
                   o);
             }),
             Contains("reference.pieces[0].velocity"));
  FlightOptions bad;
  bad.duration = -1.0;
  CHECK_THAT(invalid_argument_message(
                 [&] { simulate_flight_sensitivity(p, c, Reference::paper_step(), bad); }),
             Contains("flight.duration"));
}

TEST_CASE("flight sensitivity: derivatives along given directions are the gradient times them",
          "[dynamics][flight_sensitivity]") {
  const Shaper s = robust();
  const auto n2 = static_cast<Eigen::Index>(2 * s.size());
  const PlantParams p = plant_at(0.4, 0.7);
  const ControllerParams c;
  const Reference r = Reference::paper_step(s);
  const FlightOptions o = tight(1e-10);
  const FlightSensitivity full = simulate_flight_sensitivity(p, c, r, o);
  // Three directions: T_3 alone, mass from A_0 to A_5, and a mix of all entries.
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n2, 3);
  d(3, 0) = 1.0;
  d(n2 / 2 + 5, 1) = 1.0;
  d(n2 / 2, 1) = -1.0;
  for (Eigen::Index i = 0; i < n2; ++i) d(i, 2) = std::sin(1.0 + static_cast<double>(i));
  const FlightSensitivity along = simulate_flight_sensitivity(p, c, r, o, d);
  CHECK(along.flight.range_alpha_deg == full.flight.range_alpha_deg);
  REQUIRE(along.alpha_extremes_gradient.size() == full.alpha_extremes_gradient.size());
  // Both are the same linear ODE's solution, up to the directional differences' error
  // (their ε differ), ~1e-7 of the gradients' scale: checked at 1e-5.
  const double scale = full.range_alpha_gradient.cwiseAbs().maxCoeff();
  REQUIRE(scale > 1.0);
  const Eigen::VectorXd expect = d.transpose() * full.range_alpha_gradient;
  REQUIRE(along.range_alpha_gradient.size() == 3);
  for (Eigen::Index k = 0; k < 3; ++k) {
    INFO("direction " << k << ": " << along.range_alpha_gradient[k] << " vs " << expect[k]);
    CHECK(std::abs(along.range_alpha_gradient[k] - expect[k]) <= 1e-5 * scale);  // NaN fails
  }
  for (std::size_t e = 0; e < full.beta_extremes_gradient.size(); ++e) {
    const Eigen::VectorXd want = d.transpose() * full.beta_extremes_gradient[e];
    CHECK((along.beta_extremes_gradient[e] - want).cwiseAbs().maxCoeff() <= 1e-5 * scale);
  }
  CHECK_THAT(invalid_argument_message(
                 [&] { simulate_flight_sensitivity(p, c, r, o, Eigen::MatrixXd::Zero(3, 2)); }),
             Contains("sensitivity.directions has 3 rows: expected 2N = 18"));
  Eigen::MatrixXd bad = d;
  bad(0, 0) = std::nan("");
  CHECK_THAT(invalid_argument_message([&] { simulate_flight_sensitivity(p, c, r, o, bad); }),
             Contains("sensitivity.directions"));
}
