#include "dynamics/scenario.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "test_support.hpp"

using namespace gsashape::dynamics;
using gsashape::test::invalid_argument_message;

TEST_CASE("scenario: the model readings set exactly their three settings", "[dynamics][scenario]") {
  REQUIRE(model_reading_names() == std::vector<std::string>{"spec", "literal", "level"});
  // spec is the defaults.
  const ModelReading spec = model_reading("spec");
  CHECK(spec.swing_angles == PlantParams{}.swing_angles);
  CHECK(spec.actuation == PlantParams{}.actuation);
  CHECK(spec.attitude_setpoint == ControllerParams{}.attitude_setpoint);
  const ModelReading literal = model_reading("literal");
  CHECK(literal.swing_angles == SwingAngles::kRyRx);
  CHECK(literal.actuation == Actuation::kInertialForce);
  CHECK(literal.attitude_setpoint == AttitudeSetpoint::kTracking);
  const ModelReading level = model_reading("level");
  CHECK(level.swing_angles == SwingAngles::kRyRx);
  CHECK(level.actuation == Actuation::kInertialForce);
  CHECK(level.attitude_setpoint == AttitudeSetpoint::kLevel);

  PlantParams p;
  p.cable_length = 0.7;
  ControllerParams c;
  c.xy.kp = 2.0;
  apply_reading(level, p, c);
  CHECK(p.swing_angles == SwingAngles::kRyRx);
  CHECK(p.actuation == Actuation::kInertialForce);
  CHECK(c.attitude_setpoint == AttitudeSetpoint::kLevel);
  CHECK(p.cable_length == 0.7);  // everything else untouched
  CHECK(c.xy.kp == 2.0);
}

TEST_CASE("scenario: an unknown reading names the key, the value and the choices",
          "[dynamics][scenario]") {
  CHECK(invalid_argument_message([] { model_reading("paper"); }) ==
        "reading = \"paper\": expected \"spec\", \"literal\" or \"level\"");
}

TEST_CASE("scenario: every parameter key reaches its own field, and aliases reach the same one",
          "[dynamics][scenario]") {
  FlightScenario s;
  const auto names = scenario_parameter_names();
  REQUIRE(names.size() > 30);  // plant, 4 x 4 gains, controller scalars, mission components
  // Distinct canonical names are distinct fields: writing one leaves every other unchanged.
  std::vector<std::string> canonical;
  for (const auto& n : names) {
    const std::string c = canonical_parameter(n);
    if (std::find(canonical.begin(), canonical.end(), c) == canonical.end()) canonical.push_back(c);
  }
  for (std::size_t i = 0; i < canonical.size(); ++i) {
    FlightScenario probe;
    std::vector<double> before;
    for (const auto& c : canonical) before.push_back(scenario_parameter(probe, c));
    scenario_parameter(probe, canonical[i]) = 1234.5;
    for (std::size_t j = 0; j < canonical.size(); ++j) {
      INFO(canonical[i] << " then " << canonical[j]);
      CHECK(scenario_parameter(probe, canonical[j]) == (i == j ? 1234.5 : before[j]));
    }
  }
  CHECK(canonical_parameter("plant.payload_mass") == "mass");
  CHECK(canonical_parameter("plant.cable_length") == "length");
  CHECK(canonical_parameter("controller.xy.kpv") == "controller.xy.kpv");
  CHECK(&scenario_parameter(s, "controller.roll_pitch.kp") == &s.controller.roll_pitch.kp);
  CHECK(&scenario_parameter(s, "reference.target.y") == &s.mission.target.y());
  CHECK(&scenario_parameter(s, "reference.scale") == &s.mission.scale);
  CHECK(parameter_moves_reference("reference.target.x"));
  CHECK(parameter_moves_reference("reference.scale"));
  CHECK_FALSE(parameter_moves_reference("plant.uav_mass"));
  CHECK_FALSE(parameter_moves_reference("mass"));
}

TEST_CASE("scenario: unknown and non-numeric keys are refused by name", "[dynamics][scenario]") {
  FlightScenario s;
  CHECK(invalid_argument_message([&] { scenario_parameter(s, "plant.foo"); }) ==
        "input = \"plant.foo\": expected mass, length or a numeric plant.*, controller.* or "
        "reference.* key (gsashape config lists them)");
  CHECK_THAT(invalid_argument_message([&] { scenario_parameter(s, "plant.actuation"); }),
             Catch::Matchers::Contains("a choice, not a number"));
  CHECK_THAT(invalid_argument_message([&] { canonical_parameter("integrator.rtol"); }),
             Catch::Matchers::Contains("\"integrator.rtol\""));
}

TEST_CASE("scenario: fly_at rebuilds the reference when an input moves the mission",
          "[dynamics][scenario]") {
  FlightScenario s;
  s.options.duration = 3.0;
  // Flying at target.x = 3 through fly_at (on the default mission's reference) must be the
  // flight of a scenario whose mission has that target, bit for bit.
  FlightScenario moved = s;
  moved.mission.target.x() = 3.0;
  const auto direct =
      simulate_flight(moved.plant, moved.controller, moved.reference(), moved.options);
  const auto via = fly_at(s, s.reference(), {"reference.target.x"}, Eigen::VectorXd::Constant(1, 3.0));
  REQUIRE(direct.status == IntegrationStatus::kSuccess);
  CHECK(via.range_alpha_deg == direct.range_alpha_deg);
  CHECK(via.range_beta_deg == direct.range_beta_deg);
  // reference.scale = k is the step start + k (target - start).
  FlightScenario scaled = s;
  scaled.mission.target = s.mission.start + 1.25 * (s.mission.target - s.mission.start);
  const auto by_target =
      simulate_flight(scaled.plant, scaled.controller, scaled.reference(), scaled.options);
  const auto by_scale = fly_at(s, s.reference(), {"reference.scale"}, Eigen::VectorXd::Constant(1, 1.25));
  CHECK(by_scale.range_alpha_deg == by_target.range_alpha_deg);
  CHECK(by_scale.range_beta_deg == by_target.range_beta_deg);
  s.mission.scale = 0.0;
  CHECK(invalid_argument_message([&] { s.reference(); }) ==
        "reference.scale = 0: expected a finite factor > 0");
}
