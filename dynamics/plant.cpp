#include "dynamics/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace gsashape::dynamics {
namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.16g", v);
  return buf;
}

void require_positive(const char* field, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("plant.") + field + " = " + fmt(value) +
                                ": expected a finite value > 0");
  }
}

// Everything the mass matrix and the bias forces share, in the body frame.
// The payload offset is s = C u with u = Rx(α) Ry(β) (0, 0, -L); its velocity is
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

void compute_terms(const PlantParams& p, const Coordinates& q, const Coordinates& qd, Terms& t) {
  double sphi, cphi, sth, cth, spsi, cpsi, sa, ca, sb, cb;
  sphi = std::sin(q[kPhi]);
  cphi = std::cos(q[kPhi]);
  sth = std::sin(q[kTheta]);
  cth = std::cos(q[kTheta]);
  spsi = std::sin(q[kPsi]);
  cpsi = std::cos(q[kPsi]);
  sa = std::sin(q[kAlpha]);
  ca = std::cos(q[kAlpha]);
  sb = std::sin(q[kBeta]);
  cb = std::cos(q[kBeta]);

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

  const double L = p.cable_length;
  t.u << -L * sb, L * sa * cb, -L * ca * cb;
  const Eigen::Vector3d u_a(0.0, L * ca * cb, L * sa * cb);
  const Eigen::Vector3d u_b(-L * cb, -L * sa * sb, L * ca * sb);
  const Eigen::Vector3d u_aa(0.0, -L * sa * cb, L * ca * cb);
  const Eigen::Vector3d u_ab(0.0, -L * ca * sb, -L * sa * sb);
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
  compute_terms(p, q, Coordinates::Zero(), t);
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
  compute_terms(p, q, qd, t);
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

Coordinates accelerations(const PlantParams& p, const Coordinates& q, const Coordinates& qd,
                          double thrust, const Eigen::Vector3d& torque,
                          PlantConstraint constraint) {
  if (constraint != PlantConstraint::kNone) {
    // Reference path (tests, analysis): the free rows of the full 8x8 system.
    const MassMatrix mm = mass_matrix(p, q);
    const Coordinates rhs = generalized_forces(q, thrust, torque) - bias_forces(p, q, qd);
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

  // Hot path. In the body frame the translation rows read
  //   (M+m) a_b + m B q̈_r = e3 f - (M+m) g_b - m c_body,   a_b = Cᵀ r̈_Q,
  // and the rotation/swing rows
  //   m Bᵀ a_b + (m BᵀB + R) q̈_r = (Wᵀτ - rot_bias, 0, 0) - m Bᵀ (c_body + g_b).
  // Eliminating a_b leaves the 5x5 SPD system (μ BᵀB + R) q̈_r = rhs with
  // μ = M m / (M + m); gravity drops out of it (it acts uniformly).
  Terms t;
  compute_terms(p, q, qd, t);
  const double M = p.uav_mass, m = p.payload_mass;
  const double mu = M * m / (M + m);
  Eigen::Matrix<double, 5, 5> a5;
  a5.noalias() = mu * (t.B.transpose() * t.B);
  a5.topLeftCorner<3, 3>() += t.R3;
  Eigen::Matrix<double, 5, 1> rhs5;
  rhs5.noalias() = -mu * (t.B.transpose() * t.c_body);
  rhs5 -= (m / (M + m) * thrust) * t.B.row(2).transpose();
  rhs5.head<3>() += t.W.transpose() * torque - t.rot_bias;
  const Eigen::Matrix<double, 5, 1> qdd_r = a5.llt().solve(rhs5);

  Eigen::Vector3d f_b = -(M + m) * t.g_body - m * t.c_body;
  f_b[2] += thrust;
  const Eigen::Vector3d a_b = (f_b - m * (t.B * qdd_r)) / (M + m);
  Coordinates qdd;
  qdd.head<3>().noalias() = t.C * a_b;
  qdd.tail<5>() = qdd_r;
  return qdd;
}

Eigen::Vector3d payload_position(const PlantParams& p, const Coordinates& q) {
  const double L = p.cable_length;
  const double sa = std::sin(q[kAlpha]), ca = std::cos(q[kAlpha]);
  const double sb = std::sin(q[kBeta]), cb = std::cos(q[kBeta]);
  const Eigen::Vector3d u(-L * sb, L * sa * cb, -L * ca * cb);
  return q.head<3>() + body_to_inertial(q[kPhi], q[kTheta], q[kPsi]) * u;
}

double kinetic_energy(const PlantParams& p, const Coordinates& q, const Coordinates& qd) {
  // Independent of compute_terms: the payload velocity by the chain rule on
  // r_P = r_Q + C(η) D(α, β) (0, 0, -L), using the elementary rotations.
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
  const Eigen::Matrix3d Ra = rx(q[kAlpha]), Rb = ry(q[kBeta]);
  const Eigen::Matrix3d ex = hat(Eigen::Vector3d::UnitX()), ey = hat(Eigen::Vector3d::UnitY()),
                        ez = hat(Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d l(0.0, 0.0, -p.cable_length);
  const Eigen::Matrix3d Cdot =
      Rz * ez * Ry * Rx * qd[kPsi] + Rz * Ry * ey * Rx * qd[kTheta] + Rz * Ry * Rx * ex * qd[kPhi];
  const Eigen::Matrix3d Ddot = Ra * ex * Rb * qd[kAlpha] + Ra * Rb * ey * qd[kBeta];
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
