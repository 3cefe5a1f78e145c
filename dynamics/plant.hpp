#pragma once
// The 8-DOF UAV–suspended-payload plant of shared/spec/model.md §1: equations of
// motion M(q) q̈ + h(q, q̇) = Q(q, f, τ) from the Lagrangian with the exact
// potential U = M g z_Q + m g z_P and virtual-work generalised forces.
#include <Eigen/Core>
#include <string>
#include <string_view>

namespace gsashape::dynamics {

/// Generalised coordinates q = (x, y, z, φ, θ, ψ, α, β): UAV position [m], ZYX
/// Euler angles [rad], payload swing angles in the body frame [rad].
using Coordinates = Eigen::Matrix<double, 8, 1>;
using MassMatrix = Eigen::Matrix<double, 8, 8>;

/// Indices into Coordinates.
inline constexpr int kX = 0, kY = 1, kZ = 2, kPhi = 3, kTheta = 4, kPsi = 5, kAlpha = 6, kBeta = 7;

/// Order of the payload's two swing rotations in the body frame (the paper's eq. 3a leaves
/// the reading open; see docs/results.md, "Model readings").
enum class SwingAngles {
  kRxRy,  ///< u = Rx(α) Ry(β) (0, 0, −L): α swings in the body y–z plane (spec §1, default)
  kRyRx,  ///< u = Ry(α) Rx(β) (0, 0, −L): α swings in the body x–z plane
};

/// What the rotors apply at the UAV's centre.
enum class Actuation {
  kThrust,         ///< thrust f along body z: Q_xyz = C e3 f (spec §1, default)
  kInertialForce,  ///< an inertial force F: Q_xyz = F (the paper's [F_x, F_y, F_z] read literally)
};

/// "rx_ry" / "ry_rx". @throws std::invalid_argument naming "plant.swing_angles", the value
/// and the choices.
SwingAngles swing_angles_from_string(std::string_view name);
std::string to_string(SwingAngles s);
/// "thrust" / "inertial_force". @throws std::invalid_argument naming "plant.actuation", the
/// value and the choices.
Actuation actuation_from_string(std::string_view name);
std::string to_string(Actuation a);

/// Physical parameters, all SI. Immutable value shared by parallel flights.
struct PlantParams {
  double uav_mass = 3.0;                            ///< M [kg]
  double ixx = 0.0465, iyy = 0.0451, izz = 0.0697;  ///< UAV principal inertia [kg m^2]
  double arm = 0.21;                                ///< rotor arm b [m]; kept for allocation
  double gravity = 9.81;                            ///< g [m/s^2], acts along -z
  double payload_mass = 0.6;                        ///< m [kg]
  double cable_length = 1.0;                        ///< L [m]
  SwingAngles swing_angles = SwingAngles::kRxRy;    ///< meaning of (α, β)
  Actuation actuation = Actuation::kThrust;         ///< which force the controller commands

  /// @throws std::invalid_argument naming the first field that is not finite and > 0
  ///         (gravity may be 0), e.g. "plant.payload_mass = -1: expected a finite value > 0".
  void validate() const;
};

/// Test and analysis aid: coordinates held at their current value (their
/// velocities must be zero). The constraint forces do no work on the free
/// coordinates, so the free accelerations solve the free rows of the system.
enum class PlantConstraint {
  kNone,           ///< the full 8-DOF plant
  kUavFixed,       ///< x, y, z, φ, θ, ψ held: a spherical pendulum on a fixed pivot
  kAttitudeFixed,  ///< φ, θ, ψ held: the UAV translates freely, the payload swings
};

/// Mass matrix M(q) of T = ½ q̇ᵀ M(q) q̇ (symmetric positive definite while
/// cos β ≠ 0). Units mix kg, kg m and kg m^2 by coordinate.
MassMatrix mass_matrix(const PlantParams& p, const Coordinates& q);

/// Bias forces h(q, q̇): Coriolis, centrifugal and gravity, so that
/// M q̈ + h = Q. Units of force [N] on x, y, z and of torque [N m] on angles.
Coordinates bias_forces(const PlantParams& p, const Coordinates& q, const Coordinates& qd);

/// Generalised forces of thrust f [N] along body z and body torque tau [N m]:
/// Q = (C e3 f, Wᵀ τ, 0, 0).
Coordinates generalized_forces(const Coordinates& q, double thrust, const Eigen::Vector3d& torque);
/// Generalised forces of an inertial force F [N] at the UAV's centre and body torque tau [N m]
/// (Actuation::kInertialForce): Q = (F, Wᵀ τ, 0, 0).
Coordinates generalized_forces(const Coordinates& q, const Eigen::Vector3d& force,
                               const Eigen::Vector3d& torque);

/// q̈ solving M q̈ + h = Q. The unconstrained path eliminates the translation
/// analytically and factors a 5x5 SPD matrix (the hot path of every flight).
/// Frozen coordinates (see PlantConstraint) get zero acceleration.
Coordinates accelerations(const PlantParams& p, const Coordinates& q, const Coordinates& qd,
                          double thrust, const Eigen::Vector3d& torque,
                          PlantConstraint constraint = PlantConstraint::kNone);
/// Same with an inertial force F [N] at the UAV's centre in place of the thrust.
Coordinates accelerations(const PlantParams& p, const Coordinates& q, const Coordinates& qd,
                          const Eigen::Vector3d& force, const Eigen::Vector3d& torque,
                          PlantConstraint constraint = PlantConstraint::kNone);

/// Sines and cosines of φ, θ, ψ, α, β, computed once per right-hand-side evaluation
/// and shared by the controller and the plant. Within ±135° by short polynomials
/// (a few ulp; libm's general argument reduction cost a quarter of an evaluation),
/// elsewhere by std::sin/std::cos.
struct AngleTrig {
  double sphi, cphi, sth, cth, spsi, cpsi, sa, ca, sb, cb;
  explicit AngleTrig(const Coordinates& q);
};

/// The unconstrained accelerations with precomputed trigonometry (the hot path).
Coordinates accelerations(const PlantParams& p, const AngleTrig& trig, const Coordinates& q,
                          const Coordinates& qd, double thrust, const Eigen::Vector3d& torque);
/// Same with an inertial force F [N] at the UAV's centre in place of the thrust.
Coordinates accelerations(const PlantParams& p, const AngleTrig& trig, const Coordinates& q,
                          const Coordinates& qd, const Eigen::Vector3d& force,
                          const Eigen::Vector3d& torque);

/// Body-to-inertial rotation C = Rz(ψ) Ry(θ) Rx(φ).
Eigen::Matrix3d body_to_inertial(double phi, double theta, double psi);

/// Euler rates to body rates, ω = W(φ, θ) (φ̇, θ̇, ψ̇).
Eigen::Matrix3d euler_rate_matrix(double phi, double theta);

/// Payload position r_P = r_Q + C Rx(α) Ry(β) (0, 0, -L) [m], or C Ry(α) Rx(β) (0, 0, -L)
/// with SwingAngles::kRyRx.
Eigen::Vector3d payload_position(const PlantParams& p, const Coordinates& q);

/// Kinetic energy T [J], computed directly from the point velocities (independent of
/// mass_matrix, so tests can compare the two).
double kinetic_energy(const PlantParams& p, const Coordinates& q, const Coordinates& qd);

/// Potential energy U = M g z_Q + m g z_P [J] (spec §1, "fixed here").
double potential_energy(const PlantParams& p, const Coordinates& q);

}  // namespace gsashape::dynamics
