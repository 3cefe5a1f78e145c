#include "dynamics/scenario.hpp"

#include "dynamics_test_support.hpp"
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
