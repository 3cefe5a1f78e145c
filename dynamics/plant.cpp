#include "dynamics/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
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

// Solves A x = b for a 5x5 SPD A by Cholesky, A = L Lᵀ. Hand-unrolled: Eigen's
// generic fixed-size LLT took 40% of a right-hand-side evaluation.
Eigen::Matrix<double, 5, 1> solve_spd5(const Eigen::Matrix<double, 5, 5>& a,
                                       const Eigen::Matrix<double, 5, 1>& b) {
  double l[5][5];
  double inv_diag[5];
  for (int j = 0; j < 5; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
    // d > 0 while cos β ≠ 0; a non-positive pivot yields NaN, which the integrator
    // reports as a non-finite state instead of hiding it.
    const double ljj = std::sqrt(d);
    inv_diag[j] = 1.0 / ljj;
    for (int i = j + 1; i < 5; ++i) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      l[i][j] = s * inv_diag[j];
    }
  }
  double y[5];
  for (int i = 0; i < 5; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * y[k];
    y[i] = s * inv_diag[i];
  }
  Eigen::Matrix<double, 5, 1> x;
  for (int i = 4; i >= 0; --i) {
    double s = y[i];
    for (int k = i + 1; k < 5; ++k) s -= l[k][i] * x[k];
    x[i] = s * inv_diag[i];
  }
  return x;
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

AngleTrig::AngleTrig(const Coordinates& q)
    : sphi(std::sin(q[kPhi])),
      cphi(std::cos(q[kPhi])),
      sth(std::sin(q[kTheta])),
      cth(std::cos(q[kTheta])),
      spsi(std::sin(q[kPsi])),
      cpsi(std::cos(q[kPsi])),
      sa(std::sin(q[kAlpha])),
      ca(std::cos(q[kAlpha])),
      sb(std::sin(q[kBeta])),
      cb(std::cos(q[kBeta])) {}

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
  return accelerations(p, AngleTrig(q), q, qd, thrust, torque);
}

Coordinates accelerations(const PlantParams& p, const AngleTrig& trig, const Coordinates& q,
                          const Coordinates& qd, double thrust, const Eigen::Vector3d& torque) {
  (void)q;  // all of q that matters is in trig
  // Hot path, the same algebra as compute_terms + mass_matrix/bias_forces written out
  // in scalars (Eigen's 3x5 and 5x5 fixed-size products cost ~3x more here; the test
  // "eliminated hot path equals the full 8x8 solve" keeps the two in agreement).
  // In the body frame the translation rows read
  //   (M+m) a_b + m B q̈_r = e3 f - (M+m) g_b - m c_body,   a_b = Cᵀ r̈_Q,
  // and the rotation/swing rows
  //   m Bᵀ a_b + (m BᵀB + R) q̈_r = (Wᵀτ - rot_bias, 0, 0) - m Bᵀ (c_body + g_b).
  // Eliminating a_b leaves the 5x5 SPD system (μ BᵀB + R) q̈_r = rhs with
  // μ = M m / (M + m); gravity drops out of it (it acts uniformly).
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
  const double mu = M * m / (M + m);

  // W columns, ω = W η̇ and Ẇ η̇.
  const V3 w_col[3] = {{1.0, 0.0, 0.0}, {0.0, cphi, -sphi}, {-sth, cth * sphi, cth * cphi}};
  const V3 omega{phid - sth * psid, cphi * thd + cth * sphi * psid,
                 -sphi * thd + cth * cphi * psid};
  const V3 wd{-cth * thd * psid, -sphi * phid * thd + (cth * cphi * phid - sth * sphi * thd) * psid,
              -cphi * phid * thd + (-cth * sphi * phid - sth * cphi * thd) * psid};
  const V3 u{-L * sb, L * sa * cb, -L * ca * cb};
  const V3 u_a{0.0, L * ca * cb, L * sa * cb};
  const V3 u_b{-L * cb, -L * sa * sb, L * ca * sb};
  const V3 u_aa{0.0, -L * sa * cb, L * ca * cb};
  const V3 u_ab{0.0, -L * ca * sb, -L * sa * sb};

  const V3 udot{u_a[0] * ad + u_b[0] * bd, u_a[1] * ad + u_b[1] * bd, u_a[2] * ad + u_b[2] * bd};
  const V3 t1 = cross(wd, u), t2 = cross(omega, cross(omega, u)), t3 = cross(omega, udot);
  V3 c_body;
  for (int i = 0; i < 3; ++i) {
    c_body[i] = t1[i] + t2[i] + 2.0 * t3[i] + u_aa[i] * (ad * ad) + u_ab[i] * (2.0 * ad * bd) -
                u[i] * (bd * bd);
  }

  // B = [W_j × u | u_α | u_β] is never formed: with |u| = L, u ⊥ u_α ⊥ u_β,
  // u × u_α = −L cβ u_β and u × u_β = L² e_a (e_a = (0, cα, sα)), its Gram matrix is
  //   (W_i×u)·(W_j×u) = L² W_i·W_j − (W_i·u)(W_j·u),  (W_j×u)·u_α = −L cβ W_j·u_β,
  //   (W_j×u)·u_β = L² W_j·e_a,  u_α·u_α = L² cβ²,  u_β·u_β = L²,  u_α·u_β = 0,
  // and W_i·W_j = δ_ij except W_0·W_2 = −sθ.
  const V3 e_a{0.0, ca, sa};
  double wu[3], wub[3], wea[3];
  for (int j = 0; j < 3; ++j) {
    wu[j] = dot(w_col[j], u);
    wub[j] = dot(w_col[j], u_b);
    wea[j] = dot(w_col[j], e_a);
  }
  const double L2 = L * L;
  const double ww[3][3] = {{1.0, 0.0, -sth}, {0.0, 1.0, 0.0}, {-sth, 0.0, 1.0}};

  // Rotational terms: R = Wᵀ I W, rot_bias = Wᵀ (I Ẇη̇ + ω × I ω).
  const V3 inertia{p.ixx, p.iyy, p.izz};
  const V3 iw{inertia[0] * omega[0], inertia[1] * omega[1], inertia[2] * omega[2]};
  const V3 gyro = cross(omega, iw);
  const V3 h_rot{inertia[0] * wd[0] + gyro[0], inertia[1] * wd[1] + gyro[1],
                 inertia[2] * wd[2] + gyro[2]};

  Eigen::Matrix<double, 5, 5> a5;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j) {
      a5(i, j) = mu * (L2 * ww[i][j] - wu[i] * wu[j]) + inertia[0] * w_col[i][0] * w_col[j][0] +
                 inertia[1] * w_col[i][1] * w_col[j][1] + inertia[2] * w_col[i][2] * w_col[j][2];
    }
    a5(3, i) = -mu * L * cb * wub[i];
    a5(4, i) = mu * L2 * wea[i];
  }
  a5(3, 3) = mu * L2 * cb * cb;
  a5(4, 3) = 0.0;
  a5(4, 4) = mu * L2;

  // rhs = (Wᵀτ − rot_bias, 0, 0) − μ Bᵀ c_body − m/(M+m) f Bᵀ e3, with
  // (W_j × u)·v = W_j·(u × v).
  const double thrust_share = m / (M + m) * thrust;
  const V3 uxc = cross(u, c_body);
  const V3 uxe3{u[1], -u[0], 0.0};  // u × e3
  const V3 tau{torque[0], torque[1], torque[2]};
  Eigen::Matrix<double, 5, 1> rhs5;
  for (int i = 0; i < 3; ++i) {
    rhs5[i] = dot(w_col[i], tau) - dot(w_col[i], h_rot) - mu * dot(w_col[i], uxc) -
              thrust_share * dot(w_col[i], uxe3);
  }
  rhs5[3] = -mu * dot(u_a, c_body) - thrust_share * u_a[2];
  rhs5[4] = -mu * dot(u_b, c_body) - thrust_share * u_b[2];
  const Eigen::Matrix<double, 5, 1> qdd_r = solve_spd5(a5, rhs5);

  // a_b = (e3 f − (M+m) g_b − m c_body − m B q̈_r) / (M+m), B q̈_r = (W η̈) × u + u_α α̈ + u_β β̈.
  const V3 w_etadd{qdd_r[0] - sth * qdd_r[2], cphi * qdd_r[1] + cth * sphi * qdd_r[2],
                   -sphi * qdd_r[1] + cth * cphi * qdd_r[2]};
  const V3 bq = cross(w_etadd, u);
  const double g = p.gravity;
  V3 a_b{(M + m) * g * sth, -(M + m) * g * cth * sphi, thrust - (M + m) * g * cth * cphi};
  for (int i = 0; i < 3; ++i) {
    a_b[i] -= m * (c_body[i] + bq[i] + u_a[i] * qdd_r[3] + u_b[i] * qdd_r[4]);
    a_b[i] /= (M + m);
  }
  const double spsi = trig.spsi, cpsi = trig.cpsi;
  Coordinates qdd;
  qdd[kX] = cpsi * cth * a_b[0] + (cpsi * sth * sphi - spsi * cphi) * a_b[1] +
            (cpsi * sth * cphi + spsi * sphi) * a_b[2];
  qdd[kY] = spsi * cth * a_b[0] + (spsi * sth * sphi + cpsi * cphi) * a_b[1] +
            (spsi * sth * cphi - cpsi * sphi) * a_b[2];
  qdd[kZ] = -sth * a_b[0] + cth * sphi * a_b[1] + cth * cphi * a_b[2];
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
