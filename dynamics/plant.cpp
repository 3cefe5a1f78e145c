#include "dynamics/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dynamics/format.hpp"

namespace gsashape::dynamics {
namespace {

using detail::fmt;

void require_positive(const char* field, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("plant.") + field + " = " + fmt(value) +
                                ": expected a finite value > 0");
  }
}

// The payload offset u(α, β) = D(α, β) (0, 0, −L) in the body frame and its partial
// derivatives. Both orders give an orthonormal frame {u/L, e_a, u_β/L} with u_α = L cβ e_a and
// u_ββ = −u; they differ in the frame's handedness, (u/L) × e_a = −hand u_β/L with hand = +1
// for Rx(α) Ry(β) and −1 for Ry(α) Rx(β). The hot path needs nothing else of the order.
struct SwingGeometry {
  std::array<double, 3> u, u_a, e_a, u_b, u_aa, u_ab;
  double hand;
};

inline SwingGeometry swing_geometry(SwingAngles order, double L, double sa, double ca, double sb,
                                    double cb) {
  if (order == SwingAngles::kRxRy) {
    return SwingGeometry{{-L * sb, L * sa * cb, -L * ca * cb},
                         {0.0, L * ca * cb, L * sa * cb},
                         {0.0, ca, sa},
                         {-L * cb, -L * sa * sb, L * ca * sb},
                         {0.0, -L * sa * cb, L * ca * cb},
                         {0.0, -L * ca * sb, -L * sa * sb},
                         1.0};
  }
  return SwingGeometry{{-L * sa * cb, L * sb, -L * ca * cb},
                       {-L * ca * cb, 0.0, L * sa * cb},
                       {-ca, 0.0, sa},
                       {L * sa * sb, L * cb, L * ca * sb},
                       {L * sa * cb, 0.0, L * ca * cb},
                       {L * ca * sb, 0.0, -L * sa * sb},
                       -1.0};
}

Eigen::Vector3d to_eigen(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

// Everything the mass matrix and the bias forces share, in the body frame.
// The payload offset is s = C u with u = D(α, β) (0, 0, -L); its velocity is
// C (B q̇_r + ...) with q_r = (φ, θ, ψ, α, β) and B = [W_j × u | u_α | u_β].
struct Terms {
  Eigen::Matrix3d C;              // body to inertial
  Eigen::Matrix3d W;              // Euler rates to body rates
  Eigen::Vector3d omega;          // body rates ω = W η̇ [rad/s]
  Eigen::Vector3d wdot_etad;      // Ẇ η̇ [rad/s^2]
  Eigen::Vector3d u;              // payload offset in body frame [m]
  Eigen::Matrix<double, 3, 5> B;  // body-frame Jacobian of the offset w.r.t. q_r
  Eigen::Vector3d c_body;         // velocity-product part of the offset's acceleration [m/s^2]
  Eigen::Vector3d g_body;         // Cᵀ e3 g [m/s^2]
  Eigen::Matrix3d R3;             // Wᵀ I W, rotational mass block
  Eigen::Vector3d rot_bias;       // Wᵀ (I Ẇη̇ + ω × I ω)
};

void compute_terms(const PlantParams& p, const AngleTrig& tr, const Coordinates& qd, Terms& t) {
  const double sphi = tr.sphi, cphi = tr.cphi, sth = tr.sth, cth = tr.cth, spsi = tr.spsi,
               cpsi = tr.cpsi, sa = tr.sa, ca = tr.ca, sb = tr.sb, cb = tr.cb;

  // C = Rz(ψ) Ry(θ) Rx(φ).
  t.C << cpsi * cth, cpsi * sth * sphi - spsi * cphi, cpsi * sth * cphi + spsi * sphi,  //
      spsi * cth, spsi * sth * sphi + cpsi * cphi, spsi * sth * cphi - cpsi * sphi,     //
      -sth, cth * sphi, cth * cphi;
  t.W << 1.0, 0.0, -sth,      //
      0.0, cphi, cth * sphi,  //
      0.0, -sphi, cth * cphi;

  const double phid = qd[kPhi], thd = qd[kTheta], psid = qd[kPsi];
  const double ad = qd[kAlpha], bd = qd[kBeta];
  const Eigen::Vector3d etad(phid, thd, psid);
  t.omega.noalias() = t.W * etad;
  // Ẇ η̇, differentiating W entry by entry.
  t.wdot_etad << -cth * thd * psid,  //
      -sphi * phid * thd + (cth * cphi * phid - sth * sphi * thd) * psid,
      -cphi * phid * thd + (-cth * sphi * phid - sth * cphi * thd) * psid;

  const SwingGeometry sg = swing_geometry(p.swing_angles, p.cable_length, sa, ca, sb, cb);
  t.u = to_eigen(sg.u);
  const Eigen::Vector3d u_a = to_eigen(sg.u_a), u_b = to_eigen(sg.u_b), u_aa = to_eigen(sg.u_aa),
                        u_ab = to_eigen(sg.u_ab);
  // u_ββ = -u.

  // d/dt (C u) = C (ω × u + u̇) and ω × u = (W η̇) × u = Σ_j η̇_j (W_j × u).
  for (int j = 0; j < 3; ++j) t.B.col(j) = t.W.col(j).cross(t.u);
  t.B.col(3) = u_a;
  t.B.col(4) = u_b;

  // d²/dt² (C u) = C (ω̇ × u + ω × (ω × u) + 2 ω × u̇ + ü); the terms free of
  // second derivatives of q are collected in c_body.
  const Eigen::Vector3d udot = u_a * ad + u_b * bd;
  t.c_body = t.wdot_etad.cross(t.u) + t.omega.cross(t.omega.cross(t.u)) +
             2.0 * t.omega.cross(udot) + u_aa * (ad * ad) + u_ab * (2.0 * ad * bd) -
             t.u * (bd * bd);
  t.g_body = p.gravity * t.C.row(2).transpose();

  const Eigen::Vector3d inertia(p.ixx, p.iyy, p.izz);
  t.R3.noalias() = t.W.transpose() * inertia.asDiagonal() * t.W;
  const Eigen::Vector3d Iw = inertia.cwiseProduct(t.omega);
  t.rot_bias.noalias() = t.W.transpose() * (inertia.cwiseProduct(t.wdot_etad) + t.omega.cross(Iw));
}

// Taylor coefficients (−1)^k / n! of sin (n = 2k+1) and cos (n = 2k), in double.
template <int kTerms>
constexpr std::array<double, kTerms> taylor_coefficients(int first_power) {
  std::array<double, kTerms> c{};
  double f = 1.0;  // 1 / n!, built by repeated division (each step rounds once)
  for (int n = 1; n < first_power; ++n) f /= n;
  for (int k = 0; k < kTerms; ++k) {
    const int n = first_power + 2 * k;
    if (n > 0) f /= n;
    c[k] = (k % 2 == 0) ? f : -f;
    f /= (n + 1);
  }
  return c;
}
// On |r| <= π/4 the first omitted terms are r^17/17! <= 4.6e-17 (sin) and r^18/18! <= 2e-18
// (cos): below half an ulp of the results' magnitude (sin ≥ |r|·0.9, cos ≥ 0.707).
constexpr auto kSinTaylor = taylor_coefficients<8>(1);  // r, r^3, ..., r^15
constexpr auto kCosTaylor = taylor_coefficients<9>(0);  // 1, r^2, ..., r^16

// sin and cos of r, |r| <= π/4, by Horner in r².
inline void sincos_reduced(double r, double& s, double& c) {
  const double r2 = r * r;
  double ps = kSinTaylor[7], pc = kCosTaylor[8];
  for (int k = 6; k >= 0; --k) ps = ps * r2 + kSinTaylor[k];
  for (int k = 7; k >= 0; --k) pc = pc * r2 + kCosTaylor[k];
  s = ps * r;
  c = pc;
}

// sin and cos of x [rad]. libm's sincos pays for an argument reduction valid for any x
// (a quarter of a right-hand side's instructions went there); every angle of a flight
// that has not failed is within ±135°, where one Sterbenz-exact subtraction of π/2
// suffices. Accurate to a few ulp there; elsewhere (and for NaN, inf) it is libm's.
inline void fast_sincos(double x, double& s, double& c) {
  constexpr double kQuarterPi = std::numbers::pi / 4;
  constexpr double kHalfPiHi = std::numbers::pi / 2;  // fl(π/2)
  // π/2 − fl(π/2): the rounding error of kHalfPiHi (equals cos(fl(π/2)), tested).
  constexpr double kHalfPiLo = 6.123233995736766e-17;
  const double a = std::abs(x);
  if (a <= kQuarterPi) {
    sincos_reduced(x, s, c);
  } else if (a <= 3 * kQuarterPi) {
    // a − fl(π/2) is exact (Sterbenz: fl(π/2)/2 <= a <= 2 fl(π/2)); sin a = cos r, cos a = −sin r.
    const double r = (a - kHalfPiHi) - kHalfPiLo;
    double sr, cr;
    sincos_reduced(r, sr, cr);
    s = std::copysign(cr, x);
    c = -sr;
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// Indices of the coordinates a constraint leaves free.
int free_coordinates(PlantConstraint c, int idx[8]) {
  int n = 0;
  for (int i = 0; i < 8; ++i) {
    const bool translation = i <= kZ;
    const bool attitude = i >= kPhi && i <= kPsi;
    if (c == PlantConstraint::kUavFixed && (translation || attitude)) continue;
    if (c == PlantConstraint::kAttitudeFixed && attitude) continue;
    idx[n++] = i;
  }
  return n;
}

}  // namespace

SwingAngles swing_angles_from_string(std::string_view name) {
  if (name == "rx_ry") return SwingAngles::kRxRy;
  if (name == "ry_rx") return SwingAngles::kRyRx;
  throw std::invalid_argument("plant.swing_angles = \"" + std::string(name) +
                              "\": expected \"rx_ry\" or \"ry_rx\"");
}

std::string to_string(SwingAngles s) { return s == SwingAngles::kRxRy ? "rx_ry" : "ry_rx"; }

Actuation actuation_from_string(std::string_view name) {
  if (name == "thrust") return Actuation::kThrust;
  if (name == "inertial_force") return Actuation::kInertialForce;
  throw std::invalid_argument("plant.actuation = \"" + std::string(name) +
                              "\": expected \"thrust\" or \"inertial_force\"");
}

std::string to_string(Actuation a) { return a == Actuation::kThrust ? "thrust" : "inertial_force"; }

AngleTrig::AngleTrig(const Coordinates& q) {
  fast_sincos(q[kPhi], sphi, cphi);
  fast_sincos(q[kTheta], sth, cth);
  fast_sincos(q[kPsi], spsi, cpsi);
  fast_sincos(q[kAlpha], sa, ca);
  fast_sincos(q[kBeta], sb, cb);
}

void PlantParams::validate() const {
  require_positive("uav_mass", uav_mass);
  require_positive("ixx", ixx);
  require_positive("iyy", iyy);
  require_positive("izz", izz);
  require_positive("arm", arm);
  if (!(std::isfinite(gravity) && gravity >= 0.0)) {
    throw std::invalid_argument("plant.gravity = " + fmt(gravity) +
                                ": expected a finite value >= 0");
  }
  require_positive("payload_mass", payload_mass);
  require_positive("cable_length", cable_length);
}

Eigen::Matrix3d body_to_inertial(double phi, double theta, double psi) {
  return (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d euler_rate_matrix(double phi, double theta) {
  Eigen::Matrix3d W;
  W << 1.0, 0.0, -std::sin(theta),                          //
      0.0, std::cos(phi), std::cos(theta) * std::sin(phi),  //
      0.0, -std::sin(phi), std::cos(theta) * std::cos(phi);
  return W;
}

MassMatrix mass_matrix(const PlantParams& p, const Coordinates& q) {
  Terms t;
  compute_terms(p, AngleTrig(q), Coordinates::Zero(), t);
  const double M = p.uav_mass, m = p.payload_mass;
  MassMatrix mm = MassMatrix::Zero();
  mm.topLeftCorner<3, 3>().diagonal().setConstant(M + m);
  const Eigen::Matrix<double, 3, 5> CB = t.C * t.B;
  mm.topRightCorner<3, 5>() = m * CB;
  mm.bottomLeftCorner<5, 3>() = m * CB.transpose();
  mm.bottomRightCorner<5, 5>() = m * t.B.transpose() * t.B;
  mm.block<3, 3>(3, 3) += t.R3;
  return mm;
}

Coordinates bias_forces(const PlantParams& p, const Coordinates& q, const Coordinates& qd) {
  Terms t;
  compute_terms(p, AngleTrig(q), qd, t);
  const double M = p.uav_mass, m = p.payload_mass;
  Coordinates h;
  h.head<3>() = m * (t.C * t.c_body);
  h[kZ] += (M + m) * p.gravity;
  h.tail<5>() = m * t.B.transpose() * (t.c_body + t.g_body);
  h.segment<3>(kPhi) += t.rot_bias;
  return h;
}

Coordinates generalized_forces(const Coordinates& q, double thrust, const Eigen::Vector3d& torque) {
  const Eigen::Matrix3d C = body_to_inertial(q[kPhi], q[kTheta], q[kPsi]);
  const Eigen::Matrix3d W = euler_rate_matrix(q[kPhi], q[kTheta]);
  Coordinates Q = Coordinates::Zero();
  Q.head<3>() = C.col(2) * thrust;
  Q.segment<3>(kPhi) = W.transpose() * torque;
  return Q;
}

Coordinates generalized_forces(const Coordinates& q, const Eigen::Vector3d& force,
                               const Eigen::Vector3d& torque) {
  const Eigen::Matrix3d W = euler_rate_matrix(q[kPhi], q[kTheta]);
  Coordinates Q = Coordinates::Zero();
  Q.head<3>() = force;
  Q.segment<3>(kPhi) = W.transpose() * torque;
  return Q;
}

namespace {

// Reference path (tests, analysis): the free rows of the full 8x8 system M q̈ = Q − h.
Coordinates constrained_accelerations(const PlantParams& p, const Coordinates& q,
                                      const Coordinates& qd, const Coordinates& forces,
                                      PlantConstraint constraint) {
  const MassMatrix mm = mass_matrix(p, q);
  const Coordinates rhs = forces - bias_forces(p, q, qd);
  int idx[8];
  const int n = free_coordinates(constraint, idx);
  Eigen::MatrixXd a(n, n);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    b[i] = rhs[idx[i]];
    for (int j = 0; j < n; ++j) a(i, j) = mm(idx[i], idx[j]);
  }
  const Eigen::VectorXd x = a.llt().solve(b);
  Coordinates qdd = Coordinates::Zero();
  for (int i = 0; i < n; ++i) qdd[idx[i]] = x[i];
  return qdd;
}

// The unconstrained accelerations for a force on the UAV's centre given in the body frame,
// f_b; kThrustOnly: f_b = (0, 0, f_b[2]), the spec's thrust, for which the expressions are kept
// exactly as they were before the inertial-force variant existed (the default flight's numbers
// are bit-for-bit those of the reference implementation it was tested against).
template <bool kThrustOnly>
Coordinates eliminated_accelerations(const PlantParams& p, const AngleTrig& trig,
                                     const Coordinates& qd, const std::array<double, 3>& f_b,
                                     const Eigen::Vector3d& torque) {
  // Hot path, the same algebra as compute_terms + mass_matrix/bias_forces written out
  // in scalars and solved in closed form (the test "eliminated hot path equals the full
  // 8x8 solve" keeps the two in agreement). In the body frame the translation rows read
  //   (M+m) a_b + m B q̈_r = e3 f - (M+m) g_b - m c_body,   a_b = Cᵀ r̈_Q,
  // and the rotation/swing rows
  //   m Bᵀ a_b + (m BᵀB + R) q̈_r = (Wᵀτ - rot_bias, 0, 0) - m Bᵀ (c_body + g_b).
  // Eliminating a_b leaves the 5x5 SPD system (μ BᵀB + R) q̈_r = rhs with
  // μ = M m / (M + m); gravity drops out of it (it acts uniformly).
  //
  // That system needs no factorisation. {u/L, e_a, u_b/L} (e_a = (0, cα, sα)) is an
  // orthonormal frame, so L² W_i·W_j = (W_i·u)(W_j·u) + (W_i·u_b)(W_j·u_b) + L² (W_i·e_a)(W_j·e_a):
  // the Schur complement of the (diagonal) swing block, μ (L² W_i·W_j − (W_i·u)(W_j·u)) + R
  // − [swing couplings], is exactly R = Wᵀ I W, and the payload terms of its right-hand
  // side cancel likewise. That is the physics of a cable attached at the UAV's centre:
  // the payload exerts no torque, so Euler's equation I ω̇ + ω × I ω = τ holds alone, and
  //   W η̈ = I⁻¹ (τ − ω × I ω) − Ẇ η̇,
  //   α̈ = (hand (W η̈)·u_b − e_a·p) / (L cβ),   β̈ = −(u_b·p) / L² − hand (W η̈)·e_a,
  // with p = c_body + f_b / M (the swing rows divided by μ; they do not depend on m) and
  // hand the orientation of the swing frame (SwingGeometry): these are e_a·Z = u_b·Z = 0 for
  // Z ∥ u the payload's acceleration plus gravity, using u × e_a = −hand u_b and
  // u × u_b = hand L² e_a.
  // At cβ = 0 (swing coordinates singular) α̈ is non-finite, which the integrator
  // reports; at cθ = 0 (gimbal lock) η̈ is, likewise.
  using V3 = std::array<double, 3>;
  const auto cross = [](const V3& a, const V3& b) {
    return V3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const auto dot = [](const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const double sphi = trig.sphi, cphi = trig.cphi, sth = trig.sth, cth = trig.cth;
  const double sa = trig.sa, ca = trig.ca, sb = trig.sb, cb = trig.cb;
  const double phid = qd[kPhi], thd = qd[kTheta], psid = qd[kPsi];
  const double ad = qd[kAlpha], bd = qd[kBeta];
  const double M = p.uav_mass, m = p.payload_mass, L = p.cable_length;

  // ω = W η̇ and Ẇ η̇.
  const V3 omega{phid - sth * psid, cphi * thd + cth * sphi * psid,
                 -sphi * thd + cth * cphi * psid};
  const V3 wd{-cth * thd * psid, -sphi * phid * thd + (cth * cphi * phid - sth * sphi * thd) * psid,
              -cphi * phid * thd + (-cth * sphi * phid - sth * cphi * thd) * psid};
  const SwingGeometry sg = swing_geometry(p.swing_angles, L, sa, ca, sb, cb);
  // u_α = L cβ e_a.
  const V3 &u = sg.u, &e_a = sg.e_a, &u_b = sg.u_b, &u_aa = sg.u_aa, &u_ab = sg.u_ab;

  const double lcb = L * cb;
  // The spec's order has e_a[0] = 0; the other has e_a[1] = 0. Spelling out the zero keeps the
  // default's floating-point operations as they were.
  const V3 udot =
      p.swing_angles == SwingAngles::kRxRy
          ? V3{u_b[0] * bd, lcb * e_a[1] * ad + u_b[1] * bd, lcb * e_a[2] * ad + u_b[2] * bd}
          : V3{lcb * e_a[0] * ad + u_b[0] * bd, u_b[1] * bd, lcb * e_a[2] * ad + u_b[2] * bd};
  const V3 t1 = cross(wd, u), t2 = cross(omega, cross(omega, u)), t3 = cross(omega, udot);
  V3 c_body;
  for (int i = 0; i < 3; ++i) {
    c_body[i] = t1[i] + t2[i] + 2.0 * t3[i] + u_aa[i] * (ad * ad) + u_ab[i] * (2.0 * ad * bd) -
                u[i] * (bd * bd);
  }

  // Euler's equation, then η̈ = W⁻¹ (W η̈) with W⁻¹ = [[1, sφ tθ, cφ tθ], [0, cφ, −sφ],
  // [0, sφ/cθ, cφ/cθ]] (det W = cθ).
  const V3 inertia{p.ixx, p.iyy, p.izz};
  const V3 iw{inertia[0] * omega[0], inertia[1] * omega[1], inertia[2] * omega[2]};
  const V3 gyro = cross(omega, iw);
  const V3 w_etadd{(torque[0] - gyro[0]) / inertia[0] - wd[0],
                   (torque[1] - gyro[1]) / inertia[1] - wd[1],
                   (torque[2] - gyro[2]) / inertia[2] - wd[2]};
  const double inv_cth = 1.0 / cth;
  const double yaw_part = (sphi * w_etadd[1] + cphi * w_etadd[2]) * inv_cth;

  const V3 pvec = kThrustOnly
                      ? V3{c_body[0], c_body[1], c_body[2] + f_b[2] / M}
                      : V3{c_body[0] + f_b[0] / M, c_body[1] + f_b[1] / M, c_body[2] + f_b[2] / M};
  Coordinates qdd;
  qdd[kPhi] = w_etadd[0] + sth * yaw_part;
  qdd[kTheta] = cphi * w_etadd[1] - sphi * w_etadd[2];
  qdd[kPsi] = yaw_part;
  // hand = ±1: the products are exact, so the spec's order computes what it always did.
  qdd[kAlpha] = (sg.hand * dot(w_etadd, u_b) - dot(e_a, pvec)) / lcb;
  qdd[kBeta] = -dot(u_b, pvec) / (L * L) - sg.hand * dot(w_etadd, e_a);

  // a_b = (e3 f − (M+m) g_b − m c_body − m B q̈_r) / (M+m), B q̈_r = (W η̈) × u + u_α α̈ + u_β β̈.
  const V3 bq = cross(w_etadd, u);
  const double g = p.gravity;
  const double lcb_add = lcb * qdd[kAlpha], bdd = qdd[kBeta];
  const V3 swing_acc{bq[0] + e_a[0] * lcb_add + u_b[0] * bdd,
                     bq[1] + e_a[1] * lcb_add + u_b[1] * bdd,
                     bq[2] + e_a[2] * lcb_add + u_b[2] * bdd};
  const double inv_total = 1.0 / (M + m);
  V3 a_b = kThrustOnly
               ? V3{(M + m) * g * sth, -(M + m) * g * cth * sphi, f_b[2] - (M + m) * g * cth * cphi}
               : V3{f_b[0] + (M + m) * g * sth, f_b[1] - (M + m) * g * cth * sphi,
                    f_b[2] - (M + m) * g * cth * cphi};
  for (int i = 0; i < 3; ++i) a_b[i] = (a_b[i] - m * (c_body[i] + swing_acc[i])) * inv_total;
  const double spsi = trig.spsi, cpsi = trig.cpsi;
  qdd[kX] = cpsi * cth * a_b[0] + (cpsi * sth * sphi - spsi * cphi) * a_b[1] +
            (cpsi * sth * cphi + spsi * sphi) * a_b[2];
  qdd[kY] = spsi * cth * a_b[0] + (spsi * sth * sphi + cpsi * cphi) * a_b[1] +
            (spsi * sth * cphi - cpsi * sphi) * a_b[2];
  qdd[kZ] = -sth * a_b[0] + cth * sphi * a_b[1] + cth * cphi * a_b[2];
  return qdd;
}

}  // namespace

Coordinates accelerations(const PlantParams& p, const Coordinates& q, const Coordinates& qd,
                          double thrust, const Eigen::Vector3d& torque,
                          PlantConstraint constraint) {
  if (constraint != PlantConstraint::kNone) {
    return constrained_accelerations(p, q, qd, generalized_forces(q, thrust, torque), constraint);
  }
  return accelerations(p, AngleTrig(q), q, qd, thrust, torque);
}

Coordinates accelerations(const PlantParams& p, const Coordinates& q, const Coordinates& qd,
                          const Eigen::Vector3d& force, const Eigen::Vector3d& torque,
                          PlantConstraint constraint) {
  if (constraint != PlantConstraint::kNone) {
    return constrained_accelerations(p, q, qd, generalized_forces(q, force, torque), constraint);
  }
  return accelerations(p, AngleTrig(q), q, qd, force, torque);
}

Coordinates accelerations(const PlantParams& p, const AngleTrig& trig, const Coordinates& q,
                          const Coordinates& qd, double thrust, const Eigen::Vector3d& torque) {
  (void)q;  // all of q that matters is in trig
  return eliminated_accelerations<true>(p, trig, qd, {0.0, 0.0, thrust}, torque);
}

Coordinates accelerations(const PlantParams& p, const AngleTrig& trig, const Coordinates& q,
                          const Coordinates& qd, const Eigen::Vector3d& force,
                          const Eigen::Vector3d& torque) {
  (void)q;
  // f_b = Cᵀ F, C = Rz(ψ) Ry(θ) Rx(φ).
  const double sphi = trig.sphi, cphi = trig.cphi, sth = trig.sth, cth = trig.cth;
  const double spsi = trig.spsi, cpsi = trig.cpsi;
  const std::array<double, 3> f_b{
      cpsi * cth * force[0] + spsi * cth * force[1] - sth * force[2],
      (cpsi * sth * sphi - spsi * cphi) * force[0] + (spsi * sth * sphi + cpsi * cphi) * force[1] +
          cth * sphi * force[2],
      (cpsi * sth * cphi + spsi * sphi) * force[0] + (spsi * sth * cphi - cpsi * sphi) * force[1] +
          cth * cphi * force[2]};
  return eliminated_accelerations<false>(p, trig, qd, f_b, torque);
}

Eigen::Vector3d payload_position(const PlantParams& p, const Coordinates& q) {
  const double sa = std::sin(q[kAlpha]), ca = std::cos(q[kAlpha]);
  const double sb = std::sin(q[kBeta]), cb = std::cos(q[kBeta]);
  const Eigen::Vector3d u =
      to_eigen(swing_geometry(p.swing_angles, p.cable_length, sa, ca, sb, cb).u);
  return q.head<3>() + body_to_inertial(q[kPhi], q[kTheta], q[kPsi]) * u;
}

double kinetic_energy(const PlantParams& p, const Coordinates& q, const Coordinates& qd) {
  // Independent of compute_terms: the payload velocity by the chain rule on
  // r_P = r_Q + C(η) D(α, β) (0, 0, -L), using the elementary rotations, with
  // D = Ra(α) Rb(β) = Rx(α) Ry(β) or Ry(α) Rx(β).
  const auto rx = [](double a) {
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  };
  const auto ry = [](double a) {
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  };
  const auto rz = [](double a) {
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  };
  // d/da R(a) = R(a) [e]× for a rotation about unit axis e.
  const auto hat = [](const Eigen::Vector3d& e) {
    Eigen::Matrix3d h;
    h << 0, -e.z(), e.y(), e.z(), 0, -e.x(), -e.y(), e.x(), 0;
    return h;
  };
  const Eigen::Matrix3d Rz = rz(q[kPsi]), Ry = ry(q[kTheta]), Rx = rx(q[kPhi]);
  const bool rx_ry = p.swing_angles == SwingAngles::kRxRy;
  const Eigen::Matrix3d Ra = rx_ry ? rx(q[kAlpha]) : ry(q[kAlpha]);
  const Eigen::Matrix3d Rb = rx_ry ? ry(q[kBeta]) : rx(q[kBeta]);
  const Eigen::Matrix3d ex = hat(Eigen::Vector3d::UnitX()), ey = hat(Eigen::Vector3d::UnitY()),
                        ez = hat(Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d& ea = rx_ry ? ex : ey;
  const Eigen::Matrix3d& eb = rx_ry ? ey : ex;
  const Eigen::Vector3d l(0.0, 0.0, -p.cable_length);
  const Eigen::Matrix3d Cdot =
      Rz * ez * Ry * Rx * qd[kPsi] + Rz * Ry * ey * Rx * qd[kTheta] + Rz * Ry * Rx * ex * qd[kPhi];
  const Eigen::Matrix3d Ddot = Ra * ea * Rb * qd[kAlpha] + Ra * Rb * eb * qd[kBeta];
  const Eigen::Vector3d vq = qd.head<3>();
  const Eigen::Vector3d vp = vq + Cdot * Ra * Rb * l + Rz * Ry * Rx * Ddot * l;
  const Eigen::Vector3d w = euler_rate_matrix(q[kPhi], q[kTheta]) * qd.segment<3>(kPhi);
  const Eigen::Vector3d inertia(p.ixx, p.iyy, p.izz);
  return 0.5 * p.uav_mass * vq.squaredNorm() + 0.5 * p.payload_mass * vp.squaredNorm() +
         0.5 * w.dot(inertia.cwiseProduct(w));
}

double potential_energy(const PlantParams& p, const Coordinates& q) {
  return p.gravity * (p.uav_mass * q[kZ] + p.payload_mass * payload_position(p, q)[2]);
}

}  // namespace gsashape::dynamics
