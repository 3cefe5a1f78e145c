#pragma once
// DOP853 with an integrating factor (a Lawson method; Lawson, SIAM J. Numer. Anal. 4,
// 1967): the linear part L of first-order filters x_d' = r (x_s − x_d) is integrated
// exactly, the rest explicitly by DOP853 with its error estimate, PI control and 7th-order
// dense output. Why: the controller's derivative filters (N = 100 1/s) put eigenvalues at
// −100 … −112 1/s into the closed loop, which cap DOP853's explicit step at ≈ 0.057 s
// (its real stability interval is [−6.39, 0]) whatever the tolerance.
//
// With P the projection (P x)_d = x_d − x_s on the filter components (x_s = 0 for a
// filter without source) and 0 elsewhere, L = −r P, P² = P, so
// e^{Lτ} = I + (e^{−rτ} − 1) P: one exp per stage. DOP853 integrates
// z(τ) = e^{−Lτ} x(t_n + τ), z' = e^{−Lτ} (f(x) − L x), from z(0) = x_n; x_{n+1} =
// e^{Lh} z(h). Error estimate and dense output are DOP853's in z, mapped to x by e^{Lτ}.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "dynamics/integrator.hpp"

namespace gsashape::dynamics {

/// The filters whose linear part Lawson853 integrates exactly: x_d' = rate (x_s − x_d) + …
/// for each pair (d, s), or x_d' = −rate x_d + … with s = −1. No component may be both a
/// destination and a source.
template <int N>
struct FilterLinearPart {
  double rate = 0.0;  ///< r [1/s] (>= 0; 0 = plain DOP853)
  int count = 0;      ///< number of pairs
  std::array<int, N> dst{}, src{};
};

/// DOP853 with the integrating factor of a FilterLinearPart over Eigen vectors of
/// dimension N; the interface of Dop853 (system `void(double t, const Vec& y, Vec& dydt)`
/// giving the full f, observer called with a Step after every accepted step). 12 RHS
/// evaluations per step and 11 exp calls, 3 more of each on steps whose dense output is
/// used. Steps are capped at 500 / rate so that e^{rate h} stays finite.
template <int N>
class Lawson853 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

 private:
  struct Workspace {
    std::array<Vec, 16> k;  // z' at the stages (k[12]: at t_n + h, built with the dense output)
    std::array<Vec, 7> F;   // dense output of z
    Vec f0, f1;             // f(x) at both ends of the step (x-space)
    Vec z1;                 // z(h), the 8th-order solution before the map to x
  };

 public:
  /// @throws std::invalid_argument if options are invalid.
  explicit Lawson853(const IntegratorOptions& options, const FilterLinearPart<N>& lin = {})
      : opt_(options) {
    opt_.validate();
    set_linear_part(lin);
  }

  /// Replaces the linear part (takes effect at the next integrate() call).
  void set_linear_part(const FilterLinearPart<N>& lin) {
    lin_ = lin;
    role_.fill(kNotFilter);
    for (int p = 0; p < lin.count; ++p) role_[lin.dst[p]] = lin.src[p];
  }
  const FilterLinearPart<N>& linear_part() const { return lin_; }

  /// One accepted step [t0, t1], given to observers.
  class Step {
   public:
    double t0() const { return t0_; }
    double t1() const { return t1_; }
    const Vec& y0() const { return *y0_; }
    const Vec& y1() const { return *y1_; }
    const Vec& f0() const { return self_->w_.f0; }  ///< dy/dt at t0
    const Vec& f1() const { return self_->w_.f1; }  ///< dy/dt at t1

    /// Component i of the continuous extension at t in [t0, t1] (7th order in z).
    double component(int i, double t) const {
      ensure_dense();
      const double s = (t - t0_) / (t1_ - t0_);
      const int role = self_->role_[i];
      const double zi = z_component(i, s);
      if (role == kNotFilter) return zi;
      const double zs = role >= 0 ? z_component(role, s) : 0.0;
      return zs + std::exp(-self_->lin_.rate * s * (t1_ - t0_)) * (zi - zs);
    }
    /// The whole state at t in [t0, t1].
    Vec state(double t) const {
      ensure_dense();
      const double s = (t - t0_) / (t1_ - t0_), s1 = 1.0 - s;
      const auto& F = self_->w_.F;
      const Vec par = F[3] + s * (F[4] + s1 * (F[5] + s * F[6]));
      Vec z = *y0_ + s * (F[0] + s1 * (F[1] + s * (F[2] + s1 * par)));
      Vec x;
      self_->to_x(x, z, std::exp(-self_->lin_.rate * s * (t1_ - t0_)));
      return x;
    }

   private:
    friend class Lawson853;
    double z_component(int i, double s) const {
      const double s1 = 1.0 - s;
      const auto& F = self_->w_.F;
      const double par = F[3][i] + s * (F[4][i] + s1 * (F[5][i] + s * F[6][i]));
      return (*y0_)[i] + s * (F[0][i] + s1 * (F[1][i] + s * (F[2][i] + s1 * par)));
    }
    void ensure_dense() const {
      if (!self_->dense_ready_) build_(ctx_);
    }
    double t0_ = 0, t1_ = 0;
    const Vec* y0_ = nullptr;
    const Vec* y1_ = nullptr;
    const Lawson853* self_ = nullptr;
    void (*build_)(void*) = nullptr;
    void* ctx_ = nullptr;
  };

  /// As Dop853::integrate: one smooth piece [t0, t1], each call a restart.
  template <class Sys, class Obs>
  IntegrationStatus integrate(Sys& sys, double t0, double t1, Vec& y, Obs&& observer);
  template <class Sys>
  IntegrationStatus integrate(Sys& sys, double t0, double t1, Vec& y) {
    return integrate(sys, t0, t1, y, [](const Step&) {});
  }
  /// Takes exactly one step of size h from (t, y) without error control; returns the
  /// 8th-order solution (for convergence-order tests).
  template <class Sys>
  Vec fixed_step(Sys& sys, double t, const Vec& y, double h);

  double t_reached() const { return t_reached_; }
  const IntegrationStats& stats() const { return stats_; }
  const IntegratorOptions& options() const { return opt_; }

 private:
  static constexpr int kNotFilter = -2;  // role_: not a filter; -1 no source; >= 0 source

  template <class Sys>
  struct DenseCtx {
    Lawson853* self;
    Sys* sys;
    double t, h;
    const Vec* y0;
  };
  template <class Sys>
  static void build_dense(void* ctx);

  // x = e^{Lτ} z with e = e^{−rate τ} (also maps an error vector: the map is linear).
  void to_x(Vec& x, const Vec& z, double e) const {
    x = z;
    for (int p = 0; p < lin_.count; ++p) {
      const int d = lin_.dst[p], s = lin_.src[p];
      const double zs = s >= 0 ? z[s] : 0.0;
      x[d] = zs + e * (z[d] - zs);
    }
  }
  // k = z' = e^{−Lτ} (f − L x), from f = f(x), z and e_inv = e^{rate τ}:
  // k_d = f_s + e_inv (f_d − f_s) + rate (z_d − z_s), k = f elsewhere.
  void to_k(Vec& k, const Vec& f, const Vec& z, double e_inv) const {
    k = f;
    for (int p = 0; p < lin_.count; ++p) {
      const int d = lin_.dst[p], s = lin_.src[p];
      const double fs = s >= 0 ? f[s] : 0.0, zs = s >= 0 ? z[s] : 0.0;
      k[d] = fs + e_inv * (f[d] - fs) + lin_.rate * (z[d] - zs);
    }
  }
  // The stage at t + c h from its z: x, f(x), k.
  template <class Sys>
  void stage(Sys& sys, double t, double c, double h, const Vec& z, Vec& k) {
    const double e = std::exp(-lin_.rate * c * h);
    Vec x, f;
    to_x(x, z, e);
    sys(t + c * h, x, f);
    to_k(k, f, z, 1.0 / e);
  }
  template <int... J>
  void combine(Vec& out, const Vec& y, double h, const std::array<double, 16>& a) const {
    const auto& k = w_.k;
    out = y + (((h * a[J]) * k[J]) + ...);
  }
  template <class Sys>
  void stages(Sys& sys, double t, const Vec& y, double h, Vec& y_new);
  double error_norm(const Vec& y, const Vec& y_new, double h) const;
  template <class Sys>
  double initial_step(Sys& sys, double t, const Vec& y, double hmax);

  IntegratorOptions opt_;
  FilterLinearPart<N> lin_;
  std::array<int, N> role_{};
  IntegrationStats stats_;
  Workspace w_;
  bool dense_ready_ = false;
  double t_reached_ = 0.0;
};

// ---- implementation ----

template <int N>
template <class Sys>
void Lawson853<N>::stages(Sys& sys, double t, const Vec& y, double h, Vec& y_new) {
  const auto& tb = dop853::tableau();
  auto& k = w_.k;
  const auto& a = tb.a;
  const auto& c = tb.c;
  Vec zt;
  // DOP853's sparse rows, as in Dop853::stages.
  combine<0>(zt, y, h, a[1]);
  stage(sys, t, c[1], h, zt, k[1]);
  combine<0, 1>(zt, y, h, a[2]);
  stage(sys, t, c[2], h, zt, k[2]);
  combine<0, 2>(zt, y, h, a[3]);
  stage(sys, t, c[3], h, zt, k[3]);
  combine<0, 2, 3>(zt, y, h, a[4]);
  stage(sys, t, c[4], h, zt, k[4]);
  combine<0, 3, 4>(zt, y, h, a[5]);
  stage(sys, t, c[5], h, zt, k[5]);
  combine<0, 3, 4, 5>(zt, y, h, a[6]);
  stage(sys, t, c[6], h, zt, k[6]);
  combine<0, 3, 4, 5, 6>(zt, y, h, a[7]);
  stage(sys, t, c[7], h, zt, k[7]);
  combine<0, 3, 4, 5, 6, 7>(zt, y, h, a[8]);
  stage(sys, t, c[8], h, zt, k[8]);
  combine<0, 3, 4, 5, 6, 7, 8>(zt, y, h, a[9]);
  stage(sys, t, c[9], h, zt, k[9]);
  combine<0, 3, 4, 5, 6, 7, 8, 9>(zt, y, h, a[10]);
  stage(sys, t, c[10], h, zt, k[10]);
  combine<0, 3, 4, 5, 6, 7, 8, 9, 10>(zt, y, h, a[11]);
  stage(sys, t, c[11], h, zt, k[11]);
  combine<0, 5, 6, 7, 8, 9, 10, 11>(w_.z1, y, h, a[12]);
  to_x(y_new, w_.z1, std::exp(-lin_.rate * h));
  stats_.rhs_evaluations += 11;
}

template <int N>
double Lawson853<N>::error_norm(const Vec& y, const Vec& y_new, double h) const {
  const auto& tb = dop853::tableau();
  const auto& k = w_.k;
  const auto& e5c = tb.e5;
  const auto& e3c = tb.e3;
  const Vec e5z = e5c[0] * k[0] + e5c[5] * k[5] + e5c[6] * k[6] + e5c[7] * k[7] + e5c[8] * k[8] +
                  e5c[9] * k[9] + e5c[10] * k[10] + e5c[11] * k[11];
  const Vec e3z = e3c[0] * k[0] + e3c[5] * k[5] + e3c[6] * k[6] + e3c[7] * k[7] + e3c[8] * k[8] +
                  e3c[9] * k[9] + e3c[10] * k[10] + e3c[11] * k[11];
  // The estimates are of z(h); x(h) = e^{Lh} z(h), so the error in x is e^{Lh} of them.
  const double e = std::exp(-lin_.rate * h);
  Vec e5, e3;
  to_x(e5, e5z, e);
  to_x(e3, e3z, e);
  const Vec inv_sk =
      (opt_.atol + opt_.rtol * y.cwiseAbs().cwiseMax(y_new.cwiseAbs()).array()).inverse().matrix();
  const double err5 = e5.cwiseProduct(inv_sk).squaredNorm();
  const double err3 = e3.cwiseProduct(inv_sk).squaredNorm();
  double deno = err5 + 0.01 * err3;
  if (deno <= 0.0) deno = 1.0;
  return std::abs(h) * err5 / std::sqrt(deno * static_cast<double>(y.size()));
}

template <int N>
template <class Sys>
double Lawson853<N>::initial_step(Sys& sys, double t, const Vec& y, double hmax) {
  // Hairer's HINIT on the z-system (whose derivative at τ = 0 is k[0]).
  const Vec& f0 = w_.k[0];
  const Vec sk = (opt_.atol + opt_.rtol * y.cwiseAbs().array()).matrix();
  const double dnf = f0.cwiseQuotient(sk).squaredNorm();
  const double dny = y.cwiseQuotient(sk).squaredNorm();
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
  h = std::min(h, hmax);
  const Vec z1 = y + h * f0;
  Vec f1;
  stage(sys, t, 1.0, h, z1, f1);
  ++stats_.rhs_evaluations;
  const double der2 = (f1 - f0).cwiseQuotient(sk).norm() / h;
  const double der12 = std::max(der2, std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 8.0);
  return std::min({100.0 * h, h1, hmax});
}

template <int N>
template <class Sys>
void Lawson853<N>::build_dense(void* ctx_ptr) {
  auto& ctx = *static_cast<DenseCtx<Sys>*>(ctx_ptr);
  Lawson853& self = *ctx.self;
  const auto& tb = dop853::tableau();
  auto& k = self.w_.k;
  const double h = ctx.h;
  const Vec& z0 = *ctx.y0;
  // z' at t_n + h from the stored f(x_{n+1}).
  self.to_k(k[12], self.w_.f1, self.w_.z1, std::exp(self.lin_.rate * h));
  Vec zt;
  for (int i = 13; i < 16; ++i) {
    zt = k[0] * tb.a[i][0];
    for (int j = 1; j < i; ++j) {
      if (tb.a[i][j] != 0.0) zt += k[j] * tb.a[i][j];
    }
    zt = z0 + h * zt;
    self.stage(*ctx.sys, ctx.t, tb.c[i], h, zt, k[i]);
  }
  self.stats_.rhs_evaluations += 3;
  auto& F = self.w_.F;
  const Vec dz = self.w_.z1 - z0;
  F[0] = dz;
  F[1] = h * k[0] - dz;
  F[2] = 2.0 * dz - h * (k[12] + k[0]);
  for (int r = 0; r < 4; ++r) {
    Vec acc = k[0] * tb.d[r][0];
    for (int j = 5; j < 16; ++j) acc += k[j] * tb.d[r][j];
    F[3 + r] = h * acc;
  }
  self.dense_ready_ = true;
}

template <int N>
template <class Sys, class Obs>
IntegrationStatus Lawson853<N>::integrate(Sys& sys, double t0, double t1, Vec& y, Obs&& observer) {
  auto& k = w_.k;
  double t = t0;
  t_reached_ = t0;
  if (!y.allFinite()) return IntegrationStatus::kNonFiniteState;
  sys(t, y, w_.f0);
  ++stats_.rhs_evaluations;
  if (!w_.f0.allFinite()) return IntegrationStatus::kNonFiniteState;
  to_k(k[0], w_.f0, y, 1.0);

  double hmax = opt_.max_step > 0.0 ? std::min(opt_.max_step, t1 - t0) : t1 - t0;
  if (lin_.rate > 0.0) hmax = std::min(hmax, 500.0 / lin_.rate);  // e^{rate h} < 1e217
  Vec y_new;
  double h =
      opt_.initial_step > 0.0 ? std::min(opt_.initial_step, hmax) : initial_step(sys, t, y, hmax);
  const double expo1 = 1.0 / 8.0 - opt_.pi_beta * 0.2;
  double facold = 1e-4;
  bool last_rejected = false;
  const long max_total = opt_.max_steps;

  while (t < t1) {
    if (stats_.steps + stats_.rejected_steps >= max_total) return IntegrationStatus::kTooManySteps;
    bool last = false;
    if (t + 1.01 * h >= t1) {
      h = t1 - t;
      last = true;
    }
    if (h < opt_.min_step || h <= 8.0 * std::numeric_limits<double>::epsilon() * std::abs(t)) {
      return IntegrationStatus::kStepSizeUnderflow;
    }
    stages(sys, t, y, h, y_new);
    const double err = error_norm(y, y_new, h);
    if (!std::isfinite(err) || !y_new.allFinite()) {
      ++stats_.rejected_steps;
      h *= 0.1;
      last_rejected = true;
      if (h < opt_.min_step) return IntegrationStatus::kNonFiniteState;
      continue;
    }
    const double fac11 = std::pow(err, expo1);
    if (err <= 1.0) {
      double fac = fac11 / std::pow(facold, opt_.pi_beta);
      fac = std::clamp(fac / opt_.safety, 1.0 / opt_.max_factor, 1.0 / opt_.min_factor);
      double h_new = h / fac;
      facold = std::max(err, 1e-4);
      const double t_new = last ? t1 : t + h;
      sys(t_new, y_new, w_.f1);
      ++stats_.rhs_evaluations;
      if (!w_.f1.allFinite()) {
        ++stats_.rejected_steps;
        h *= 0.1;
        last_rejected = true;
        continue;
      }
      ++stats_.steps;
      dense_ready_ = false;
      DenseCtx<Sys> ctx{this, &sys, t, h, &y};
      Step step;
      step.t0_ = t;
      step.t1_ = t_new;
      step.y0_ = &y;
      step.y1_ = &y_new;
      step.self_ = this;
      step.build_ = &build_dense<Sys>;
      step.ctx_ = &ctx;
      observer(static_cast<const Step&>(step));
      // FSAL: the next step's first stage is z'(0) at x_{n+1}.
      w_.f0 = w_.f1;
      to_k(k[0], w_.f1, y_new, 1.0);
      y = y_new;
      t = t_new;
      t_reached_ = t;
      if (last_rejected) h_new = std::min(h_new, h);
      last_rejected = false;
      h = std::min(h_new, hmax);
    } else {
      ++stats_.rejected_steps;
      h /= std::min(1.0 / opt_.min_factor, fac11 / opt_.safety);
      last_rejected = true;
    }
  }
  return IntegrationStatus::kSuccess;
}

template <int N>
template <class Sys>
typename Lawson853<N>::Vec Lawson853<N>::fixed_step(Sys& sys, double t, const Vec& y, double h) {
  sys(t, y, w_.f0);
  ++stats_.rhs_evaluations;
  to_k(w_.k[0], w_.f0, y, 1.0);
  Vec y_new;
  stages(sys, t, y, h, y_new);
  return y_new;
}

}  // namespace gsashape::dynamics
