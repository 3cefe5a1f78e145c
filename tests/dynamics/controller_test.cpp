#include "dynamics/controller.hpp"

#include <cmath>

#include "dynamics/flight.hpp"
#include "dynamics/scenario.hpp"
#include "test_support.hpp"

using namespace gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::kEps;

TEST_CASE("controller: first output of the paper step matches spec section 2 by hand",
          "[dynamics][controller]") {
  PlantParams p;
  ControllerParams c;
  State x = State::Zero(), dx;
  const Reference::Command cmd{Eigen::Vector3d(2, 4, 10), Eigen::Vector3d::Zero()};
  const ControlOutput u = controller_output(p, c, cmd, x, dx);
  const double g = p.gravity;
  // a_sp = Kpv Kp (p_ref − p) at rest with zero integrators and filters.
  const double ax = 0.9 * 2, ay = 0.9 * 4, az = 0.4 * 10;
  // A handful of flops on O(10) values: 16 eps relative.
  const double kTol = 16 * kEps * 100;
  CHECK_NEAR(u.thrust, (p.uav_mass + c.nominal_payload_mass) * (g + az), kTol);
  const double phi_sp = -ay / g, theta_sp = ax / g;  // ψ = 0
  CHECK_NEAR(u.torque.x(), 0.3 * 6.0 * phi_sp, kTol);
  CHECK_NEAR(u.torque.y(), 0.3 * 6.0 * theta_sp, kTol);
  CHECK_NEAR(u.torque.z(), 0.0, kTol);
  // ∫e_v grows with e_v; the filters see no motion yet (derivative on measurement:
  // the command jump gives no derivative kick).
  CHECK_NEAR(dx[kStateVelocityIntegral + 0], 2.0, kTol);
  CHECK_NEAR(dx[kStateVelocityIntegral + 2], 10.0, kTol);
  CHECK_NEAR(dx.segment<3>(kStateVelocityFilter).norm(), 0.0, kTol);
  CHECK_NEAR(dx[kStateRateIntegral + 0], 6.0 * phi_sp, kTol);
}

TEST_CASE("controller: the derivative acts on the filtered measurement", "[dynamics][controller]") {
  PlantParams p;
  ControllerParams c;
  State x = State::Zero(), dx;
  x[kStateQd + kX] = 1.0;  // moving at 1 m/s, filter still at 0
  const Reference::Command cmd{Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0)};  // e_v = 0
  controller_output(p, c, cmd, x, dx);
  CHECK_NEAR(dx[kStateVelocityFilter + 0], c.derivative_filter * 1.0, 1e3 * kEps);
  CHECK_NEAR(dx[kStateVelocityIntegral + 0], 0.0, kEps);
}

TEST_CASE("controller: hover at the origin is an equilibrium of the closed loop",
          "[dynamics][controller]") {
  PlantParams p;
  ControllerParams c;
  State x = State::Zero(), dx;
  closed_loop_rhs(p, c, Reference::Command{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, x,
                  dx);
  // Thrust (M + m_nom) g against weight (M + m) g, equal at the nominal payload.
  CHECK(dx.cwiseAbs().maxCoeff() <= 64 * kEps * p.gravity);
}

TEST_CASE("controller: disabled means zero thrust and torque", "[dynamics][controller]") {
  PlantParams p;
  ControllerParams c;
  c.enabled = false;
  State x = State::Zero(), dx;
  const ControlOutput u = controller_output(
      p, c, Reference::Command{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero()}, x, dx);
  CHECK(u.thrust == 0.0);
  CHECK(u.torque.norm() == 0.0);
  CHECK(dx.segment<12>(kStateVelocityIntegral).norm() == 0.0);
}

TEST_CASE("controller: with inertial-force actuation the velocity PIDs command m_c (a, g + a_z)",
          "[dynamics][controller]") {
  PlantParams p;
  p.actuation = Actuation::kInertialForce;
  ControllerParams c;
  State x = State::Zero(), dx, dx_thrust;
  x[kPhi] = 0.2;  // tilted: the force does not depend on the attitude
  const Reference::Command cmd{Eigen::Vector3d(2, 4, 10), Eigen::Vector3d::Zero()};
  const ControlOutput u = controller_output(p, c, cmd, x, dx);
  const double ax = 0.9 * 2, ay = 0.9 * 4, az = 0.4 * 10, mc = p.uav_mass + c.nominal_payload_mass;
  const double kTol = 16 * kEps * 100;  // a handful of flops on O(10) values
  CHECK(u.thrust == 0.0);
  CHECK_NEAR(u.force.x(), mc * ax, kTol);
  CHECK_NEAR(u.force.y(), mc * ay, kTol);
  CHECK_NEAR(u.force.z(), mc * (p.gravity + az), kTol);
  // The attitude loops are unchanged: the same torque and controller states as with thrust.
  const ControlOutput ut = controller_output(PlantParams{}, c, cmd, x, dx_thrust);
  CHECK(u.torque == ut.torque);
  CHECK(dx.segment<12>(kStateVelocityIntegral) == dx_thrust.segment<12>(kStateVelocityIntegral));
}

TEST_CASE("controller: level attitude set-points hold roll and pitch at zero",
          "[dynamics][controller]") {
  PlantParams p;
  ControllerParams c;
  c.attitude_setpoint = AttitudeSetpoint::kLevel;
  State x = State::Zero(), dx;
  const Reference::Command cmd{Eigen::Vector3d(2, 4, 10), Eigen::Vector3d::Zero()};
  // Level and at rest: a horizontal acceleration demand gives no torque (tracking would tilt).
  ControlOutput u = controller_output(p, c, cmd, x, dx);
  CHECK(u.torque.norm() == 0.0);
  CHECK(dx.segment<3>(kStateRateIntegral).norm() == 0.0);
  // Rolled by φ: the attitude P drives it back, ω_sp = −K_att φ.
  x[kPhi] = 0.1;
  u = controller_output(p, c, cmd, x, dx);
  const double kTol = 16 * kEps;
  CHECK_NEAR(dx[kStateRateIntegral + 0], -c.roll_pitch.kp * 0.1, kTol);
  CHECK_NEAR(dx[kStateRateIntegral + 1], 0.0, kTol);
  CHECK_NEAR(u.torque.x(), c.roll_pitch.kpv * -c.roll_pitch.kp * 0.1, kTol);
}

TEST_CASE("controller: hover is an equilibrium under every model reading",
          "[dynamics][controller]") {
  for (const std::string& name : model_reading_names()) {
    PlantParams p;
    ControllerParams c;
    apply_reading(model_reading(name), p, c);
    State x = State::Zero(), dx;
    closed_loop_rhs(p, c, Reference::Command{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, x,
                    dx);
    INFO("reading " << name);
    CHECK(dx.cwiseAbs().maxCoeff() <= 64 * kEps * p.gravity);
  }
}

TEST_CASE("controller: attitude set-point names round-trip, a bad one names key and choices",
          "[dynamics][controller]") {
  using gsashape::test::invalid_argument_message;
  for (AttitudeSetpoint a : {AttitudeSetpoint::kTracking, AttitudeSetpoint::kLevel}) {
    CHECK(attitude_setpoint_from_string(to_string(a)) == a);
  }
  CHECK(to_string(ControllerParams{}.attitude_setpoint) == "tracking");
  CHECK(invalid_argument_message([] { attitude_setpoint_from_string("flat"); }) ==
        "controller.attitude_setpoint = \"flat\": expected \"tracking\" or \"level\"");
}

TEST_CASE("controller: invalid parameters throw naming the field", "[dynamics][controller]") {
  using gsashape::test::invalid_argument_message;
  ControllerParams c;
  c.z.kpv = std::nan("");
  CHECK_THAT(invalid_argument_message([&] { c.validate(); }), Contains("controller.z.kpv = nan"));
  c = ControllerParams{};
  c.derivative_filter = 0.0;
  CHECK_THAT(invalid_argument_message([&] { c.validate(); }),
             Contains("controller.derivative_filter = 0"));
  c = ControllerParams{};
  c.nominal_payload_mass = -0.5;
  CHECK_THAT(invalid_argument_message([&] { c.validate(); }),
             Contains("controller.nominal_payload_mass = -0.5"));
  CHECK_NOTHROW(ControllerParams{}.validate());
}
