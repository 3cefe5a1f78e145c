// The linearised superposition model: its derivatives are those of the model
// itself, and it predicts full flights as accurately as documented.
#include "shaping/design/superposition.hpp"

#include <cmath>

#include <catch2/catch.hpp>

#include "shaping/classic.hpp"
#include "test_support.hpp"

namespace gs = gsashape::design;
namespace dyn = gsashape::dynamics;
using gsashape::dynamics::Shaper;

namespace {

dyn::FlightScenario short_flight() {
  dyn::FlightScenario s;
  s.options.duration = 8.0;  // several swing periods, a fraction of the paper's 15 s
  return s;
}

Eigen::MatrixXd points() {
  Eigen::MatrixXd x(2, 2);
  x << 0.5, 1.0, 0.8, 1.6;
  return x;
}

}  // namespace

TEST_CASE("superposition derivatives match differences of the model", "[shaping][superposition]") {
  gs::SuperpositionOptions o;
  o.batch.threads = 1;
  const gs::SuperpositionModel model(short_flight(), {"mass", "length"}, points(), o);
  REQUIRE(model.failure().empty());
  REQUIRE(model.points() == 2);
  // Impulse times between grid points: the interpolant is linear there, so a
  // step that stays inside the cell differentiates it exactly (up to rounding
  // of responses of ~10 deg: 1e-12 / h).
  const Shaper s{{0.0, 0.8123, 1.6377}, {0.25, 0.5, 0.25}};
  const auto ev = model.evaluate(s, true);
  constexpr double kH = 1e-6;
  constexpr double kTol = 1e-5;
  const auto moved = [&](std::size_t i, double dt) {
    std::vector<double> t = s.times();
    t[i] += dt;
    return Shaper(t, s.amplitudes());
  };
  for (std::size_t i = 0; i < 3; ++i) {
    // The first impulse stays at t = 0.
    const Shaper tp = i == 0 ? s : moved(i, kH), tm = i == 0 ? s : moved(i, -kH);
    const auto etp = model.evaluate(tp, false), etm = model.evaluate(tm, false);
    for (Eigen::Index p = 0; p < 2; ++p) {
      for (int out = 0; out < 2; ++out) {
        INFO("impulse " << i << " point " << p << " output " << out);
        if (i > 0) {
          CHECK_NEAR(ev.d_times[static_cast<std::size_t>(out)](p, static_cast<Eigen::Index>(i)),
                     (etp.outputs(p, out) - etm.outputs(p, out)) / (2 * kH), kTol);
        }
      }
    }
  }
}

TEST_CASE("amplitude derivatives follow by moving weight between impulses", "[shaping][superposition]") {
  gs::SuperpositionOptions o;
  o.batch.threads = 1;
  const gs::SuperpositionModel model(short_flight(), {"mass", "length"}, points(), o);
  const Shaper s{{0.0, 0.8123, 1.6377}, {0.25, 0.5, 0.25}};
  const auto ev = model.evaluate(s, true);
  // Moving h from impulse 2 to impulse 1 keeps the sum 1: the change is
  // (dR/dA_1 - dR/dA_2) h to first order; the model is linear in A, so central
  // differences are exact but for the extremes' location, which a 1e-6 move keeps.
  constexpr double kH = 1e-6, kTol = 1e-5;
  const auto shifted = [&](double h) {
    std::vector<double> a = s.amplitudes();
    a[1] += h;
    a[2] -= h;
    return Shaper(s.times(), a);
  };
  const Shaper p = shifted(kH), m = shifted(-kH);
  const auto ep = model.evaluate(p, false), em = model.evaluate(m, false);
  for (Eigen::Index q = 0; q < 2; ++q) {
    for (int out = 0; out < 2; ++out) {
      const auto& dA = ev.d_amplitudes[static_cast<std::size_t>(out)];
      CHECK_NEAR(dA(q, 1) - dA(q, 2), (ep.outputs(q, out) - em.outputs(q, out)) / (2 * kH), kTol);
    }
  }
}

TEST_CASE("superposition predicts a shaped flight within its documented accuracy", "[shaping][superposition]") {
  // Measured (docs/benchmarks.md): within ~10 % for cables of 1 m and more.
  constexpr double kRelative = 0.15;
  const auto robust =
      gsashape::shaping::classic_set({{0.56294, 0.033}, {0.49667, 0.0711}})[1].shaper;
  gs::SuperpositionOptions o;
  o.batch.threads = 1;
  const auto scenario = short_flight();
  const gs::SuperpositionModel model(scenario, {"mass", "length"}, points(), o);
  const auto ev = model.evaluate(robust, false);
  for (Eigen::Index p = 0; p < 2; ++p) {
    const auto full = dyn::fly_at(scenario.with_shaper(robust), scenario.with_shaper(robust).reference(),
                                  {"mass", "length"}, points().row(p).transpose());
    REQUIRE(full.status == dyn::IntegrationStatus::kSuccess);
    CHECK(std::abs(ev.outputs(p, 0) - full.range_alpha_deg) <= kRelative * full.range_alpha_deg);
    CHECK(std::abs(ev.outputs(p, 1) - full.range_beta_deg) <= kRelative * full.range_beta_deg);
  }
}

TEST_CASE("superposition options are validated naming the field", "[shaping][superposition]") {
  gs::SuperpositionOptions o;
  o.step_fraction = 0.0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("step_fraction"));
  o = {};
  o.sample_interval = std::nan("");
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("sample_interval"));
}
