#include "dynamics/flight.hpp"

#include <cmath>
#include <thread>

#include "dynamics/scenario.hpp"
#include "test_support.hpp"

using namespace gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::invalid_argument_message;

namespace {

FlightResult fly(const PlantParams& p, const Reference& r, double tol, double duration = 15.0,
                 const ControllerParams& c = ControllerParams{}) {
  FlightOptions o;
  o.duration = duration;
  if (tol > 0) {
    o.integrator.rtol = tol;
    o.integrator.atol = tol;
  }
  return simulate_flight(p, c, r, o);
}

// A robust-like three-impulse shaper (ZV squared at 0.56 Hz, ζ = 0.03).
Shaper zv2() {
  const double k = std::exp(-0.03 * M_PI / std::sqrt(1 - 0.03 * 0.03));
  const double d = (1 + k) * (1 + k);
  const double half = 1.0 / (2 * 0.56);
  return Shaper{{0.0, half, 2 * half}, {1 / d, 2 * k / d, k * k / d}};
}

}  // namespace

TEST_CASE("flight: R converges as the tolerance tightens, and the default is within 1e-6 deg",
          "[dynamics][flight]") {
  // Nominal, a short light cable near the attitude-loop mode (spec §8) and a long one.
  struct Case {
    double m, L;
  };
  for (const Case c : {Case{0.6, 1.0}, Case{1.0, 0.25}, Case{0.2, 1.8}}) {
    PlantParams p;
    p.payload_mass = c.m;
    p.cable_length = c.L;
    const Reference r = Reference::paper_step(zv2());
    const FlightResult ref = fly(p, r, 1e-13);
    REQUIRE(ref.status == IntegrationStatus::kSuccess);
    const auto err = [&](const FlightResult& f) {
      return std::max(std::abs(f.range_alpha_deg - ref.range_alpha_deg),
                      std::abs(f.range_beta_deg - ref.range_beta_deg));
    };
    const double e6 = err(fly(p, r, 1e-6)), e9 = err(fly(p, r, 1e-9)), e11 = err(fly(p, r, 1e-11));
    const double e_default = err(fly(p, r, 0.0));
    INFO("m = " << c.m << ", L = " << c.L << ": R_alpha = " << ref.range_alpha_deg
                << ", errors at 1e-6, 1e-9, 1e-11, default: " << e6 << " " << e9 << " " << e11
                << " " << e_default);
    // Tightening by 100x or more must not make R worse (1e-12 deg: the reference's own
    // error floor).
    CHECK(e9 <= e6 + 1e-12);
    CHECK(e11 <= e9 + 1e-12);
    CHECK(e_default <= 1e-6);  // the contract of spec §4
  }
}

TEST_CASE("flight: default tolerance keeps R within 1e-6 deg over 5 x 17 (m, L) grids",
          "[dynamics][flight]") {
  // The contract of spec §4 at every point of the grids the default was chosen on
  // (docs/model.md §7): the paper's box and a wider one, shaped and unshaped.
  constexpr double kContractDeg = 1e-6;
  // The converged value is the flight at 1e-13; it must itself agree with 1e-12 to
  // 1e-9 deg (measured: 5e-12), i.e. be 1000x inside the contract, so that the error of the
  // reference cannot hide or fake a violation.
  constexpr double kReferenceSpreadDeg = 1e-3 * kContractDeg;
  struct Box {
    double m0, m1, l0, l1;
  };
  for (const Box box : {Box{0.2, 1.0, 0.2, 1.8}, Box{0.5, 2.0, 0.5, 3.0}}) {
    for (const bool shaped : {false, true}) {
      const Reference r = shaped ? Reference::paper_step(zv2()) : Reference::paper_step();
      double worst = 0.0;
      long violations = 0;
      for (int i = 0; i < 5; ++i) {
        for (int j = 0; j < 17; ++j) {
          PlantParams p;
          p.payload_mass = box.m0 + (box.m1 - box.m0) * i / 4.0;
          p.cable_length = box.l0 + (box.l1 - box.l0) * j / 16.0;
          const FlightResult ref = fly(p, r, 1e-13), ref12 = fly(p, r, 1e-12);
          const FlightResult f = fly(p, r, 0.0);
          const auto diff = [](const FlightResult& a, const FlightResult& b) {
            return std::max(std::abs(a.range_alpha_deg - b.range_alpha_deg),
                            std::abs(a.range_beta_deg - b.range_beta_deg));
          };
          const double e = diff(f, ref), spread = diff(ref12, ref);
          const bool ok = ref.status == IntegrationStatus::kSuccess &&
                          f.status == IntegrationStatus::kSuccess &&
                          spread <= kReferenceSpreadDeg && e <= kContractDeg;  // false on NaN
          if (!ok) {
            ++violations;
            UNSCOPED_INFO("m = " << p.payload_mass << ", L = " << p.cable_length << ", shaped "
                                 << shaped << ": |dR| = " << e << ", reference spread "
                                 << spread);
          }
          worst = std::max(worst, e);
        }
      }
      INFO("box m [" << box.m0 << ", " << box.m1 << "], L [" << box.l0 << ", " << box.l1
                     << "], shaped " << shaped << ": worst |dR| = " << worst << " deg");
      CHECK(violations == 0);
    }
  }
}

TEST_CASE("flight: no step straddles a command discontinuity", "[dynamics][flight]") {
  const Reference r =
      Reference::velocity_pulse(Eigen::Vector3d(5, 0, 0), 5.0, Eigen::Vector3d::Zero(), 0.0, zv2());
  const std::vector<double> jumps = r.discontinuities(8.0);
  REQUIRE(jumps.size() == 6);
  FlightOptions o;
  o.duration = 8.0;
  std::vector<double> ends;
  long straddles = 0;
  o.on_step = [&](double t0, double t1, const State&) {
    for (double j : jumps) straddles += (t0 < j && j < t1);
    ends.push_back(t1);
  };
  const FlightResult res = simulate_flight(PlantParams{}, ControllerParams{}, r, o);
  REQUIRE(res.status == IntegrationStatus::kSuccess);
  CHECK(straddles == 0);
  for (double j : jumps) {
    if (j > 0) CHECK(std::find(ends.begin(), ends.end(), j) != ends.end());
  }
  CHECK(res.steps == static_cast<long>(ends.size()));
}

TEST_CASE("flight: impulse times an ulp apart do not end in a step-size underflow",
          "[dynamics][flight]") {
  // Regression guard: convolved shapers produce sums like 0.8882 + 1.0067 next to 1.8949.
  const double t2 = 0.8882 + 1.0067;
  const Shaper s{{0.0, t2, std::nextafter(t2, 10.0)}, {0.5, 0.25, 0.25}};
  FlightOptions o;
  o.duration = 3.0;
  const FlightResult res =
      simulate_flight(PlantParams{}, ControllerParams{}, Reference::paper_step(s), o);
  CHECK(res.status == IntegrationStatus::kSuccess);
  CHECK(res.t_reached == 3.0);
}

TEST_CASE("flight: a command along x leaves alpha at zero, along y leaves beta at zero",
          "[dynamics][flight]") {
  // r_P = r_Q + C Rx(α) Ry(β) (0,0,−L): Rx(α) swings the payload in the body y–z plane,
  // so y motion excites α and x motion excites β. The plane of the command is invariant
  // under the mirror symmetry that flips the other angle, so it stays zero up to rounding.
  const double kZeroSwingDeg = 1e-9;  // rounding only; a real swing is degrees
  const FlightResult fx =
      fly(PlantParams{}, Reference::step(Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 0, 10)), 0.0);
  CHECK(fx.range_alpha_deg <= kZeroSwingDeg);
  CHECK(fx.range_beta_deg > 1.0);
  const FlightResult fy =
      fly(PlantParams{}, Reference::step(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 4, 10)), 0.0);
  CHECK(fy.range_beta_deg <= kZeroSwingDeg);
  CHECK(fy.range_alpha_deg > 1.0);
}

TEST_CASE("flight: under swing_angles ry_rx a command along x leaves beta at zero, along y alpha",
          "[dynamics][flight]") {
  // Ry(α) Rx(β): α swings in the body x–z plane. Same mirror argument as for rx_ry, with the
  // angles' roles exchanged; checked under both actuations and both attitude set-points.
  const double kZeroSwingDeg = 1e-9;  // rounding only; a real swing is degrees
  for (const char* name : {"literal", "level"}) {
    for (const Actuation actuation : {Actuation::kThrust, Actuation::kInertialForce}) {
      PlantParams p;
      ControllerParams c;
      apply_reading(model_reading(name), p, c);
      if (c.attitude_setpoint == AttitudeSetpoint::kLevel && actuation == Actuation::kThrust) {
        continue;  // thrust with the UAV held level cannot move it sideways
      }
      p.actuation = actuation;
      INFO("reading " << name << ", actuation " << to_string(actuation));
      FlightOptions o;
      const FlightResult fx = simulate_flight(
          p, c, Reference::step(Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 0, 10)), o);
      CHECK(fx.range_beta_deg <= kZeroSwingDeg);
      CHECK(fx.range_alpha_deg > 1.0);
      const FlightResult fy = simulate_flight(
          p, c, Reference::step(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 4, 10)), o);
      CHECK(fy.range_alpha_deg <= kZeroSwingDeg);
      CHECK(fy.range_beta_deg > 1.0);
    }
  }
}

TEST_CASE(
    "flight: under the literal and level readings the default tolerance keeps R within 1e-6 deg",
    "[dynamics][flight]") {
  // The contract of spec §4 for the variants, on the nominal flight, unshaped and shaped: the
  // default against the converged flight at 1e-13 (whose own spread is checked as above).
  constexpr double kContractDeg = 1e-6, kReferenceSpreadDeg = 1e-3 * kContractDeg;
  for (const char* name : {"literal", "level"}) {
    for (const bool shaped : {false, true}) {
      PlantParams p;
      ControllerParams c;
      apply_reading(model_reading(name), p, c);
      const Reference r = shaped ? Reference::paper_step(zv2()) : Reference::paper_step();
      const FlightResult ref = fly(p, r, 1e-13, 15.0, c), ref12 = fly(p, r, 1e-12, 15.0, c);
      const FlightResult f = fly(p, r, 0.0, 15.0, c);
      const auto diff = [](const FlightResult& a, const FlightResult& b) {
        return std::max(std::abs(a.range_alpha_deg - b.range_alpha_deg),
                        std::abs(a.range_beta_deg - b.range_beta_deg));
      };
      INFO("reading " << name << ", shaped " << shaped << ": |dR| = " << diff(f, ref)
                      << ", reference spread " << diff(ref12, ref));
      REQUIRE(ref.status == IntegrationStatus::kSuccess);
      CHECK(diff(ref12, ref) <= kReferenceSpreadDeg);  // false on NaN
      CHECK(diff(f, ref) <= kContractDeg);
    }
  }
}

TEST_CASE("flight: the literal reading gives the nominal ranges measured independently (issue 18)",
          "[dynamics][flight]") {
  // Issue 18 reports, from an independent implementation of the literal reading (ry_rx,
  // inertial forces, tracking set-points), R_α = 14.899 and R_β = 28.833 deg on the nominal
  // unshaped flight, and sets the target of reproducing them to 0.2 %. The default tolerance
  // keeps R within 1e-6 deg for this reading too (test above), far inside that, so the 0.2 %
  // is all model agreement (measured: 14.898895 and 28.833199 deg, 1e-5 relative).
  constexpr double kIssueTarget = 2e-3;  // relative
  constexpr double kIssueRangeAlphaDeg = 14.899, kIssueRangeBetaDeg = 28.833;
  PlantParams p;
  ControllerParams c;
  apply_reading(model_reading("literal"), p, c);
  const FlightResult f = simulate_flight(p, c, Reference::paper_step(), FlightOptions{});
  REQUIRE(f.status == IntegrationStatus::kSuccess);
  INFO("R_alpha = " << f.range_alpha_deg << ", R_beta = " << f.range_beta_deg << " deg");
  // Written so that NaN fails.
  CHECK(std::abs(f.range_alpha_deg / kIssueRangeAlphaDeg - 1.0) <= kIssueTarget);
  CHECK(std::abs(f.range_beta_deg / kIssueRangeBetaDeg - 1.0) <= kIssueTarget);
}

TEST_CASE("flight: level attitude set-points with inertial forces keep the UAV exactly level",
          "[dynamics][flight]") {
  // The cable is attached at the UAV's centre, so the payload exerts no torque; with zero
  // roll and pitch set-points from a level start the torque stays zero and so does the
  // attitude (tracking set-points tilt the UAV by ~20 deg on this step).
  PlantParams p;
  ControllerParams c;
  apply_reading(model_reading("level"), p, c);
  const FlightResult level = simulate_flight(p, c, Reference::paper_step(), FlightOptions{});
  REQUIRE(level.status == IntegrationStatus::kSuccess);
  CHECK(level.max_tilt_deg == 0.0);
  CHECK(level.range_alpha_deg > 1.0);
  c.attitude_setpoint = AttitudeSetpoint::kTracking;
  CHECK(simulate_flight(p, c, Reference::paper_step(), FlightOptions{}).max_tilt_deg > 5.0);
}

TEST_CASE("flight: the nominal paper flight and its observables", "[dynamics][flight]") {
  FlightOptions o;
  o.trace_interval = 0.5;
  const FlightResult res =
      simulate_flight(PlantParams{}, ControllerParams{}, Reference::paper_step(), o);
  REQUIRE(res.status == IntegrationStatus::kSuccess);
  CHECK(res.message.empty());
  CHECK(res.t_reached == 15.0);
  CHECK(res.range_alpha_deg > 0.0);
  CHECK_NEAR(res.range_alpha_deg, res.alpha_max_deg - res.alpha_min_deg,
             1e-12);  // rad→deg rounding
  // Unshaped: the last impulse is at 0, so the residual range is the whole range.
  CHECK(res.residual_alpha_deg == res.range_alpha_deg);
  CHECK(res.residual_beta_deg == res.range_beta_deg);
  CHECK(res.max_tilt_deg > 0.0);
  CHECK(res.max_tilt_deg < 90.0);
  REQUIRE(res.trace.size() == 31);
  CHECK(res.trace.t.front() == 0.0);
  CHECK(res.trace.t.back() == 15.0);
  CHECK(res.trace.x.back() == res.final_position[0]);
  // Dense samples never exceed the located extremes.
  for (double a : res.trace.alpha_deg) {
    CHECK(a <= res.alpha_max_deg);
    CHECK(a >= res.alpha_min_deg);
  }
  const double err =
      std::hypot(res.final_position[0] - 2, res.final_position[1] - 4, res.final_position[2] - 10);
  CHECK_NEAR(res.final_position_error, err, 1e-12);
  // The UAV is heading to the target.
  CHECK(res.final_position[2] > 5.0);
}

TEST_CASE("flight: a shaper reduces the residual swing of the nominal flight",
          "[dynamics][flight]") {
  const FlightResult plain = fly(PlantParams{}, Reference::paper_step(), 0.0);
  const FlightResult shaped = fly(PlantParams{}, Reference::paper_step(zv2()), 0.0);
  CHECK(shaped.residual_alpha_deg < plain.residual_alpha_deg);
  CHECK(shaped.residual_alpha_deg <= shaped.range_alpha_deg);
}

TEST_CASE("flight: numerical failure is a status, not an exception", "[dynamics][flight]") {
  FlightOptions o;
  o.integrator.max_steps = 20;
  const FlightResult res =
      simulate_flight(PlantParams{}, ControllerParams{}, Reference::paper_step(), o);
  CHECK(res.status == IntegrationStatus::kTooManySteps);
  CHECK(res.t_reached < 15.0);
  CHECK_THAT(res.message, Contains("too many steps"));
}

TEST_CASE("flight: parallel flights sharing parameters agree with serial ones",
          "[dynamics][flight]") {
  const PlantParams p;
  const ControllerParams c;
  const Reference r = Reference::paper_step(zv2());
  FlightOptions o;
  o.duration = 5.0;
  const FlightResult serial = simulate_flight(p, c, r, o);
  std::vector<FlightResult> out(3);
  std::vector<std::thread> threads;
  for (auto& slot : out) threads.emplace_back([&] { slot = simulate_flight(p, c, r, o); });
  for (auto& t : threads) t.join();
  for (const auto& f : out) {
    CHECK(f.range_alpha_deg == serial.range_alpha_deg);
    CHECK(f.rhs_evaluations == serial.rhs_evaluations);
  }
}

TEST_CASE("flight: bad input throws naming the field", "[dynamics][flight]") {
  const auto msg = [](PlantParams p, FlightOptions o = {}) {
    return invalid_argument_message(
        [&] { simulate_flight(p, ControllerParams{}, Reference::paper_step(), o); });
  };
  PlantParams p;
  p.payload_mass = 0.0;
  CHECK_THAT(msg(p), Contains("plant.payload_mass = 0"));
  p = PlantParams{};
  p.cable_length = -1.0;
  CHECK_THAT(msg(p), Contains("plant.cable_length = -1"));
  p = PlantParams{};
  p.uav_mass = std::nan("");
  CHECK_THAT(msg(p), Contains("plant.uav_mass = nan"));
  FlightOptions o;
  o.duration = -1;
  CHECK_THAT(msg(PlantParams{}, o), Contains("flight.duration = -1"));
  o = FlightOptions{};
  o.integrator.rtol = -1e-9;
  CHECK_THAT(msg(PlantParams{}, o), Contains("integrator.rtol"));
  ControllerParams c;
  c.xy.kp = std::nan("");
  CHECK_THAT(invalid_argument_message([&] {
               simulate_flight(PlantParams{}, c, Reference::paper_step(), FlightOptions{});
             }),
             Contains("controller.xy.kp = nan"));
}

TEST_CASE("flight: the recorded extremes are the range's candidates and change nothing else",
          "[dynamics][flight]") {
  const Reference r = Reference::paper_step(zv2());
  FlightOptions o;
  const FlightResult plain = simulate_flight(PlantParams{}, ControllerParams{}, r, o);
  CHECK(plain.alpha_extremes.empty());
  CHECK(plain.beta_extremes.empty());
  o.record_extremes = true;
  const FlightResult rec = simulate_flight(PlantParams{}, ControllerParams{}, r, o);
  // Recording observes the same steps: every observable is bit-identical.
  CHECK(rec.range_alpha_deg == plain.range_alpha_deg);
  CHECK(rec.range_beta_deg == plain.range_beta_deg);
  CHECK(rec.steps == plain.steps);
  for (const auto* e : {&rec.alpha_extremes, &rec.beta_extremes}) {
    REQUIRE(e->size() >= 4);  // t = 0, t_end and at least a swing each way
    CHECK(e->front().t == 0.0);
    CHECK(e->back().t == rec.t_reached);
    double lo = e->front().value_deg, hi = lo;
    int last_kind = 0;
    for (std::size_t i = 0; i < e->size(); ++i) {
      if (i > 0) CHECK((*e)[i].t >= (*e)[i - 1].t);
      lo = std::min(lo, (*e)[i].value_deg);
      hi = std::max(hi, (*e)[i].value_deg);
      // Interior extremes of a smooth swing alternate between maxima and minima.
      if ((*e)[i].kind != 0) {
        CHECK((*e)[i].kind != last_kind);
        last_kind = (*e)[i].kind;
      }
    }
    const bool is_alpha = e == &rec.alpha_extremes;
    // The range is max - min over these candidates, to rounding of the degree scaling.
    const double range = is_alpha ? rec.range_alpha_deg : rec.range_beta_deg;
    const double kScaling = 1e-13 * range;
    CHECK(std::abs((hi - lo) - range) <= kScaling);
    CHECK(std::abs(hi - (is_alpha ? rec.alpha_max_deg : rec.beta_max_deg)) <= kScaling);
  }
}
