#include "dynamics/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "dynamics/flight.hpp"
#include "dynamics/integrator.hpp"
#include "test_support.hpp"

using namespace gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::kEps;

namespace {

struct RandomState {
  Coordinates q, qd;
};

// Seeded states away from the Euler singularity (|θ| < 1.2) and the swing singularity
// (|β| < 1.2), with velocities of the size flights reach.
RandomState random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-5.0, 5.0), ang(-1.2, 1.2), psi(-3.0, 3.0),
      vel(-3.0, 3.0);
  RandomState s;
  for (int i = 0; i < 3; ++i) s.q[i] = pos(rng);
  s.q[kPhi] = ang(rng);
  s.q[kTheta] = ang(rng);
  s.q[kPsi] = psi(rng);
  s.q[kAlpha] = ang(rng);
  s.q[kBeta] = ang(rng);
  for (int i = 0; i < 8; ++i) s.qd[i] = vel(rng);
  return s;
}

double lagrangian(const PlantParams& p, const Coordinates& q, const Coordinates& qd) {
  return kinetic_energy(p, q, qd) - potential_energy(p, q);
}

// ∂L/∂q̇ by central differences. T is quadratic in q̇, so a central difference is exact
// for any step; a unit step keeps the rounding error at eps * |T|.
Coordinates momentum(const PlantParams& p, const Coordinates& q, const Coordinates& qd) {
  Coordinates out;
  for (int i = 0; i < 8; ++i) {
    Coordinates a = qd, b = qd;
    a[i] += 1.0;
    b[i] -= 1.0;
    out[i] = (lagrangian(p, q, a) - lagrangian(p, q, b)) / 2.0;
  }
  return out;
}

}  // namespace

TEST_CASE("plant: mass matrix is symmetric positive definite and gives the kinetic energy",
          "[dynamics][plant]") {
  std::mt19937 rng(20240611);
  PlantParams p;
  // Both swing orders: kinetic_energy builds D(α, β) from the elementary rotations, the mass
  // matrix from the closed-form offset derivatives, so each order is checked independently.
  for (int trial = 0; trial < 100; ++trial) {
    p.swing_angles = trial % 2 == 0 ? SwingAngles::kRxRy : SwingAngles::kRyRx;
    const RandomState s = random_state(rng);
    const MassMatrix mm = mass_matrix(p, s.q);
    // Entries are sums of O(10) products of O(1) numbers.
    const double kSymTol = 16 * kEps * mm.cwiseAbs().maxCoeff();
    CHECK((mm - mm.transpose()).cwiseAbs().maxCoeff() <= kSymTol);
    const Eigen::SelfAdjointEigenSolver<MassMatrix> eig(mm);
    CHECK(eig.eigenvalues().minCoeff() > 0.0);
    // ½ q̇ᵀ M q̇ against the chain-rule kinetic energy: 64 eps relative covers the
    // rounding of two independent O(100)-flop evaluations.
    const double t_mm = 0.5 * s.qd.dot(mm * s.qd);
    CHECK_NEAR(t_mm, kinetic_energy(p, s.q, s.qd), 64 * kEps * std::abs(t_mm));
  }
}

TEST_CASE("plant: equations of motion satisfy Euler-Lagrange with finite differences",
          "[dynamics][plant]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> force(-20.0, 60.0), torque(-1.0, 1.0);
  PlantParams p;
  p.payload_mass = 0.8;
  p.cable_length = 1.3;
  // Every swing order with both actuations (thrust along body z, an inertial force), in turn.
  for (int trial = 0; trial < 60; ++trial) {
    p.swing_angles = trial % 2 == 0 ? SwingAngles::kRxRy : SwingAngles::kRyRx;
    const bool inertial = trial % 4 >= 2;
    INFO("swing_angles " << to_string(p.swing_angles) << ", inertial force " << inertial);
    const RandomState s = random_state(rng);
    const double f = force(rng);
    const Eigen::Vector3d F(force(rng) - 20.0, force(rng) - 20.0, force(rng));
    const Eigen::Vector3d tau(torque(rng), torque(rng), torque(rng));
    const Coordinates qdd =
        inertial ? accelerations(p, s.q, s.qd, F, tau) : accelerations(p, s.q, s.qd, f, tau);
    const Coordinates Q =
        inertial ? generalized_forces(s.q, F, tau) : generalized_forces(s.q, f, tau);

    // d/dt ∂L/∂q̇ along the motion (q + h q̇, q̇ + h q̈): central difference, error
    // O(h²) ~ 1e-10 plus rounding eps |p| / h ~ 1e-11.
    const double h = 1e-5;
    const Coordinates dpdt = (momentum(p, s.q + h * s.qd, s.qd + h * qdd) -
                              momentum(p, s.q - h * s.qd, s.qd - h * qdd)) /
                             (2 * h);
    Coordinates dldq;
    const double hq = 1e-6;  // error O(hq²) ~ 1e-12 plus eps |L| / hq ~ 1e-9
    for (int i = 0; i < 8; ++i) {
      Coordinates a = s.q, b = s.q;
      a[i] += hq;
      b[i] -= hq;
      dldq[i] = (lagrangian(p, a, s.qd) - lagrangian(p, b, s.qd)) / (2 * hq);
    }
    const Coordinates residual = dpdt - dldq - Q;
    // Generalised forces here are O(10..100); the finite differences above are good to
    // ~1e-8 absolute, so 1e-6 leaves margin while any wrong term (O(1)) fails.
    const double kResidualTol = 1e-6 * (1.0 + Q.cwiseAbs().maxCoeff());
    INFO("trial " << trial << " residual " << residual.transpose());
    CHECK(residual.cwiseAbs().maxCoeff() <= kResidualTol);
  }
}

TEST_CASE("plant: AngleTrig's sines and cosines match libm's to a few ulp, NaN propagates",
          "[dynamics][plant]") {
  // Our polynomials and libm are each within ~1 ulp of the exact value; Horner's rounding
  // adds about one more. 4 eps relative bounds the gap; a wrong coefficient or quadrant
  // (errors of 1e-17 .. 1) fails it.
  const double kTrigTol = 4 * kEps;
  const auto close = [&](double fast, double ref) {
    return std::abs(fast - ref) <= kTrigTol * std::abs(ref);  // false on NaN
  };
  // π/2 − fl(π/2), the constant the reduction uses, is cos(fl(π/2)).
  REQUIRE(close(std::cos(M_PI_2), 6.123233995736766e-17));
  long bad = 0;
  const int n = 200001;
  for (int i = 0; i < n; ++i) {
    // Dense on [-4, 4] rad: both reduction branches, their boundaries and libm's range.
    const double x = -4.0 + 8.0 * i / (n - 1);
    Coordinates q = Coordinates::Zero();
    q[kPhi] = x;
    q[kTheta] = -x;
    q[kPsi] = 0.5 * x;
    q[kAlpha] = std::nextafter(x, 0.0);
    q[kBeta] = 1e-3 * x;
    const AngleTrig t(q);
    const double ang[5] = {q[kPhi], q[kTheta], q[kPsi], q[kAlpha], q[kBeta]};
    const double sv[5] = {t.sphi, t.sth, t.spsi, t.sa, t.sb};
    const double cv[5] = {t.cphi, t.cth, t.cpsi, t.ca, t.cb};
    for (int k = 0; k < 5; ++k) {
      bad += !close(sv[k], std::sin(ang[k]));
      bad += !close(cv[k], std::cos(ang[k]));
    }
  }
  CHECK(bad == 0);
  for (double x : {M_PI_4, std::nextafter(M_PI_4, 1.0), 3 * M_PI_4, std::nextafter(3 * M_PI_4, 4.0),
                   M_PI_2, -M_PI_2, 0.0, -0.0, 1e-300, 100.0, -1e6}) {
    Coordinates q = Coordinates::Constant(x);
    const AngleTrig t(q);
    INFO("x = " << x);
    CHECK(close(t.sa, std::sin(x)));
    CHECK(close(t.ca, std::cos(x)));
  }
  Coordinates q = Coordinates::Zero();
  q[kBeta] = std::nan("");
  const AngleTrig t(q);
  CHECK(std::isnan(t.sb));
  CHECK(std::isnan(t.cb));
}

TEST_CASE("plant: eliminated hot path equals the full 8x8 solve", "[dynamics][plant]") {
  std::mt19937 rng(99);
  PlantParams p;
  for (int trial = 0; trial < 60; ++trial) {
    p.swing_angles = trial % 2 == 0 ? SwingAngles::kRxRy : SwingAngles::kRyRx;
    const bool inertial = trial % 4 >= 2;
    INFO("swing_angles " << to_string(p.swing_angles) << ", inertial force " << inertial);
    const RandomState s = random_state(rng);
    const double f = 35.0;
    const Eigen::Vector3d F(-4.0, 7.0, 36.0);
    const Eigen::Vector3d tau(0.1, -0.2, 0.05);
    const Coordinates fast =
        inertial ? accelerations(p, s.q, s.qd, F, tau) : accelerations(p, s.q, s.qd, f, tau);
    const Coordinates Q =
        inertial ? generalized_forces(s.q, F, tau) : generalized_forces(s.q, f, tau);
    const Coordinates full = mass_matrix(p, s.q).llt().solve(Q - bias_forces(p, s.q, s.qd));
    // Both are backward stable solves of the same system; the mass matrix condition
    // number at |β| < 1.2 stays below ~1e3, so 1e3 * 64 eps relative bounds the gap.
    const double kSolveTol = 1e3 * 64 * kEps * (1.0 + full.cwiseAbs().maxCoeff());
    CHECK((fast - full).cwiseAbs().maxCoeff() <= kSolveTol);
  }
}

TEST_CASE("plant: passive flight conserves energy with the payload swinging and the UAV spinning",
          "[dynamics][plant]") {
  PlantParams p;
  p.swing_angles = GENERATE(SwingAngles::kRxRy, SwingAngles::kRyRx);
  INFO("swing_angles " << to_string(p.swing_angles));
  ControllerParams off;
  off.enabled = false;
  State x = State::Zero();
  x[kAlpha] = 0.6;
  x[kBeta] = -0.4;
  x[kStateQd + kPsi] = 3.0;  // spin about body z [rad/s]
  x[kStateQd + kPhi] = 0.5;
  x[kStateQd + kTheta] = -0.3;
  x[kStateQd + kAlpha] = 1.0;
  x[kStateQd + kX] = 1.0;
  x[kStateQd + kZ] = 2.0;
  const auto energy = [&](const State& s) {
    const Coordinates q = s.head<8>(), qd = s.segment<8>(8);
    return kinetic_energy(p, q, qd) + potential_energy(p, q);
  };
  const double e0 = energy(x);
  IntegratorOptions opt;
  opt.rtol = 1e-13;
  opt.atol = 1e-13;
  Dop853<kStateSize> integ(opt);
  const ClosedLoop sys{
      p, off, Reference::AffineCommand{0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  double max_dev = 0.0, scale = std::abs(e0);
  const auto status = integ.integrate(sys, 0.0, 15.0, x, [&](const auto& step) {
    const Coordinates q = step.y1().template head<8>(), qd = step.y1().template segment<8>(8);
    const double t = kinetic_energy(p, q, qd), u = potential_energy(p, q);
    max_dev = std::max(max_dev, std::abs(t + u - e0));
    scale = std::max(scale, std::abs(t) + std::abs(u));
  });
  REQUIRE(status == IntegrationStatus::kSuccess);
  // The UAV falls freely, so T and U each grow to ~4e4 J while T + U stays at E0 ≈ 7.5 J.
  // The 1e-9 is applied to E0 itself, the strictest reading (measured: ~1e-11).
  INFO("max |E - E0| = " << max_dev << " J, energy scale " << scale << " J, E0 = " << e0);
  CHECK(max_dev <= 1e-9 * std::abs(e0));
  // The spin really happened: ψ advanced by about 3 rad/s * 15 s.
  CHECK(std::abs(x[kPsi]) > 10.0);
}

namespace {

// Small-oscillation frequency of α (or β) under a constraint: start at amplitude eps and
// compare q(t) with eps cos(ω t). The amplitude-dependent frequency shift is ~eps²/16.
double max_deviation_from_cosine(const PlantParams& p, PlantConstraint c, int coord, double thrust,
                                 double omega) {
  const bool inertial = p.actuation == Actuation::kInertialForce;
  using Vec = Eigen::Matrix<double, 16, 1>;
  const double eps = 1e-4;
  Vec y = Vec::Zero();
  y[coord] = eps;
  IntegratorOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-16;  // the state is O(1e-4): atol far below it keeps control relative
  Dop853<16> integ(opt);
  auto sys = [&](double, const Vec& s, Vec& ds) {
    const Coordinates q = s.head<8>(), qd = s.tail<8>();
    ds.head<8>() = qd;
    // An inertial force equal to the thrust at zero attitude (the attitude is held here).
    ds.tail<8>() = inertial ? accelerations(p, q, qd, Eigen::Vector3d(0.0, 0.0, thrust),
                                            Eigen::Vector3d::Zero(), c)
                            : accelerations(p, q, qd, thrust, Eigen::Vector3d::Zero(), c);
  };
  double dev = 0.0;
  integ.integrate(sys, 0.0, 10.0, y, [&](const auto& step) {
    dev = std::max(dev, std::abs(step.y1()[coord] / eps - std::cos(omega * step.t1())));
  });
  return dev;
}

}  // namespace

TEST_CASE("plant: small oscillations with the UAV held swing at sqrt(g/L)", "[dynamics][plant]") {
  const SwingAngles order = GENERATE(SwingAngles::kRxRy, SwingAngles::kRyRx);
  INFO("swing_angles " << to_string(order));
  for (double length : {0.3, 1.0, 1.7}) {
    PlantParams p;
    p.swing_angles = order;
    p.cable_length = length;
    const double omega = std::sqrt(p.gravity / length);
    // Over 10 s the frequency shift eps²/16 accumulates a phase of ~2e-8, the
    // integration at rtol 1e-12 ~1e-10; 1e-6 bounds both with margin, while a wrong
    // frequency (even by 1e-5 relative) would give ω t 1e-5 ~ 3e-4.
    const double kCosineTol = 1e-6;
    CHECK(max_deviation_from_cosine(p, PlantConstraint::kUavFixed, kAlpha, 0.0, omega) <=
          kCosineTol);
    CHECK(max_deviation_from_cosine(p, PlantConstraint::kUavFixed, kBeta, 0.0, omega) <=
          kCosineTol);
  }
}

TEST_CASE("plant: small oscillations with attitude held swing at sqrt((M+m)g/(ML))",
          "[dynamics][plant]") {
  const SwingAngles order = GENERATE(SwingAngles::kRxRy, SwingAngles::kRyRx);
  const Actuation actuation = GENERATE(Actuation::kThrust, Actuation::kInertialForce);
  INFO("swing_angles " << to_string(order) << ", actuation " << to_string(actuation));
  for (double length : {0.4, 1.0}) {
    PlantParams p;
    p.swing_angles = order;
    p.actuation = actuation;
    p.cable_length = length;
    const double M = p.uav_mass, m = p.payload_mass;
    const double omega = std::sqrt((M + m) * p.gravity / (M * length));
    // The thrust carries the weight, so the centre of mass hovers; the vertical
    // coupling is second order in the amplitude. Tolerance as for the fixed pivot.
    const double hover = (M + m) * p.gravity;
    const double kCosineTol = 1e-6;
    CHECK(max_deviation_from_cosine(p, PlantConstraint::kAttitudeFixed, kAlpha, hover, omega) <=
          kCosineTol);
    CHECK(max_deviation_from_cosine(p, PlantConstraint::kAttitudeFixed, kBeta, hover, omega) <=
          kCosineTol);
  }
}

TEST_CASE("plant: swing angles are body-relative, Rx(alpha) swings in the y-z plane",
          "[dynamics][plant]") {
  PlantParams p;
  Coordinates q = Coordinates::Zero();
  q[kAlpha] = 0.3;
  const Eigen::Vector3d r = payload_position(p, q);
  CHECK_NEAR(r.x(), 0.0, kEps);
  CHECK_NEAR(r.y(), std::sin(0.3), 4 * kEps);
  q[kAlpha] = 0.0;
  q[kBeta] = 0.3;
  CHECK_NEAR(payload_position(p, q).x(), -std::sin(0.3), 4 * kEps);
  // Exact potential: a tilted UAV lifts or lowers the payload even at α = β = 0.
  q[kBeta] = 0.0;
  q[kPhi] = 0.5;
  CHECK_NEAR(potential_energy(p, q), -p.payload_mass * p.gravity * std::cos(0.5), 64 * kEps);
}

TEST_CASE("plant: with swing_angles ry_rx, Ry(alpha) swings in the x-z plane",
          "[dynamics][plant]") {
  PlantParams p;
  p.swing_angles = SwingAngles::kRyRx;
  Coordinates q = Coordinates::Zero();
  q[kAlpha] = 0.3;
  Eigen::Vector3d r = payload_position(p, q);
  CHECK_NEAR(r.x(), -std::sin(0.3), 4 * kEps);
  CHECK_NEAR(r.y(), 0.0, kEps);
  q[kAlpha] = 0.0;
  q[kBeta] = 0.3;
  r = payload_position(p, q);
  CHECK_NEAR(r.x(), 0.0, kEps);
  CHECK_NEAR(r.y(), std::sin(0.3), 4 * kEps);
  // Both angles: Ry(α) Rx(β) (0, 0, −L) = L (−sα cβ, sβ, −cα cβ), not the other order's.
  q[kAlpha] = 0.4;
  r = payload_position(p, q);
  CHECK_NEAR(r.x(), -std::sin(0.4) * std::cos(0.3), 4 * kEps);
  CHECK_NEAR(r.y(), std::sin(0.3), 4 * kEps);
  CHECK_NEAR(r.z(), -std::cos(0.4) * std::cos(0.3), 4 * kEps);
}

TEST_CASE("plant: an inertial force on the hovering UAV leaves the payload behind",
          "[dynamics][plant]") {
  // At rest, level, the payload hanging: the cable is vertical, so at this instant it pulls
  // only along z. The UAV alone takes the horizontal force, a_h = F_h / M; the weight is
  // carried, a_z = 0; the payload's horizontal acceleration is zero, so the swing angles start
  // with ü_h = −a_h, u ≈ L (−β, α, −1) (rx_ry) or L (−α, β, −1) (ry_rx).
  PlantParams p;
  p.actuation = Actuation::kInertialForce;
  p.swing_angles = GENERATE(SwingAngles::kRxRy, SwingAngles::kRyRx);
  INFO("swing_angles " << to_string(p.swing_angles));
  const double M = p.uav_mass, m = p.payload_mass, g = p.gravity, L = p.cable_length;
  const Eigen::Vector3d F(1.5, -2.0, (M + m) * g);
  const Coordinates qdd =
      accelerations(p, Coordinates::Zero(), Coordinates::Zero(), F, Eigen::Vector3d::Zero());
  const double kTol = 64 * kEps * (M + m) * g;  // a few dozen flops on O(g) values
  const double ax = F.x() / M, ay = F.y() / M;
  CHECK_NEAR(qdd[kX], ax, kTol);
  CHECK_NEAR(qdd[kY], ay, kTol);
  CHECK_NEAR(qdd[kZ], 0.0, kTol);
  if (p.swing_angles == SwingAngles::kRxRy) {
    CHECK_NEAR(qdd[kAlpha], -ay / L, kTol);
    CHECK_NEAR(qdd[kBeta], ax / L, kTol);
  } else {
    CHECK_NEAR(qdd[kAlpha], ax / L, kTol);
    CHECK_NEAR(qdd[kBeta], -ay / L, kTol);
  }
  CHECK(qdd.segment<3>(kPhi).norm() == 0.0);  // no torque, and the cable exerts none
}

TEST_CASE("plant: variant names round-trip and a bad one names the key and the choices",
          "[dynamics][plant]") {
  using gsashape::test::invalid_argument_message;
  for (SwingAngles s : {SwingAngles::kRxRy, SwingAngles::kRyRx}) {
    CHECK(swing_angles_from_string(to_string(s)) == s);
  }
  for (Actuation a : {Actuation::kThrust, Actuation::kInertialForce}) {
    CHECK(actuation_from_string(to_string(a)) == a);
  }
  CHECK(to_string(PlantParams{}.swing_angles) == "rx_ry");
  CHECK(to_string(PlantParams{}.actuation) == "thrust");
  CHECK(invalid_argument_message([] { swing_angles_from_string("xy"); }) ==
        "plant.swing_angles = \"xy\": expected \"rx_ry\" or \"ry_rx\"");
  CHECK(invalid_argument_message([] { actuation_from_string("force"); }) ==
        "plant.actuation = \"force\": expected \"thrust\" or \"inertial_force\"");
}

TEST_CASE("plant: invalid parameters throw naming the field", "[dynamics][plant]") {
  using gsashape::test::invalid_argument_message;
  PlantParams p;
  p.payload_mass = -1;
  CHECK_THAT(invalid_argument_message([&] { p.validate(); }),
             Contains("plant.payload_mass = -1: expected a finite value > 0"));
  p = PlantParams{};
  p.cable_length = 0.0;
  CHECK_THAT(invalid_argument_message([&] { p.validate(); }), Contains("plant.cable_length = 0"));
  p = PlantParams{};
  p.uav_mass = std::nan("");
  CHECK_THAT(invalid_argument_message([&] { p.validate(); }), Contains("plant.uav_mass = nan"));
  p = PlantParams{};
  p.izz = -0.1;
  CHECK_THAT(invalid_argument_message([&] { p.validate(); }), Contains("plant.izz"));
  CHECK_NOTHROW(PlantParams{}.validate());
}
