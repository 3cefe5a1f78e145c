#pragma once
// Adaptive explicit Verner 9(8) pair, the "most efficient" one (J. H. Verner, Numer.
// Algorithms 53 (2010); 16 stages, 9th-order step, 8th-order error estimate), with the
// same options, statuses, counters and PI step control as Dop853, and Verner's 8th-order
// interpolant (4 extra stages, built only on steps that are interpolated).
// An alternative to Dop853 for simulate_flight (IntegratorOptions::method).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "dynamics/integrator.hpp"

namespace gsashape::dynamics {

namespace vern98 {
/// Butcher tableau: stages 1..16 of the step, stage 17 = f(t + h, y1) (row 17 = b, the
/// next step's first stage), stages 18..21 of the interpolant. 0-based: a[i][j], j < i.
struct Tableau {
  std::array<double, 21> c;
  std::array<std::array<double, 21>, 21> a;
  std::array<double, 16> b;  ///< 9th-order weights
  std::array<double, 16> d;  ///< b̂ − b, b̂ the 8th-order weights (error estimate)
  /// Interpolant weights b_i(θ) = Σ_{j=1..8} p[i][j−1] θ^j, θ in [0, 1]; b_i(1) = b_i.
  std::array<std::array<double, 8>, 21> p;
};
const Tableau& tableau();
}  // namespace vern98

/// Verner 9(8) over fixed-size Eigen vectors of dimension N; the interface of Dop853
/// (system callable `void(double t, const Vec& y, Vec& dydt)`, observer called with a
/// Step after every accepted step). 16 RHS evaluations per step (15 stages and f at the
/// new point, reused as the next step's first stage; the pair is not FSAL), 4 more on
/// steps whose dense output is used.
template <int N>
class Vern98 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

 private:
  struct Workspace {
    std::array<Vec, 21> k;
    std::array<Vec, 8> Q;  // y(θ) = y0 + θ (Q0 + θ (Q1 + ... + θ Q7))
  };

 public:
  /// @throws std::invalid_argument if options are invalid.
  explicit Vern98(const IntegratorOptions& options) : opt_(options) { opt_.validate(); }

  /// One accepted step [t0, t1], given to observers.
  class Step {
   public:
    double t0() const { return t0_; }
    double t1() const { return t1_; }
    const Vec& y0() const { return *y0_; }
    const Vec& y1() const { return *y1_; }
    const Vec& f0() const { return w_->k[0]; }   ///< dy/dt at t0
    const Vec& f1() const { return w_->k[16]; }  ///< dy/dt at t1

    /// Component i of the 8th-order interpolant at t in [t0, t1].
    double component(int i, double t) const {
      ensure_dense();
      const double s = (t - t0_) / (t1_ - t0_);
      const auto& Q = w_->Q;
      double acc = Q[7][i];
      for (int j = 6; j >= 0; --j) acc = Q[j][i] + s * acc;
      return (*y0_)[i] + s * acc;
    }
    /// The whole state at t in [t0, t1].
    Vec state(double t) const {
      ensure_dense();
      const double s = (t - t0_) / (t1_ - t0_);
      const auto& Q = w_->Q;
      Vec acc = Q[7];
      for (int j = 6; j >= 0; --j) acc = Q[j] + s * acc;
      return *y0_ + s * acc;
    }

   private:
    friend class Vern98;
    void ensure_dense() const {
      if (!*dense_ready_) build_(ctx_);
    }
    double t0_ = 0, t1_ = 0;
    const Vec* y0_ = nullptr;
    const Vec* y1_ = nullptr;
    const Workspace* w_ = nullptr;
    bool* dense_ready_ = nullptr;
    void (*build_)(void*) = nullptr;
    void* ctx_ = nullptr;
  };

  /// Integrates y from t0 to t1 (> t0) on one smooth piece, as Dop853::integrate: the
  /// last step lands on t1, each call is a restart, on failure y holds the state at
  /// t_reached().
  template <class Sys, class Obs>
  IntegrationStatus integrate(Sys& sys, double t0, double t1, Vec& y, Obs&& observer);
  /// Same, without observer.
  template <class Sys>
  IntegrationStatus integrate(Sys& sys, double t0, double t1, Vec& y) {
    return integrate(sys, t0, t1, y, [](const Step&) {});
  }
  /// One step of size h from (t, y) without error control: the 9th-order solution, and
  /// in `embedded` (if given) the 8th-order one (for convergence-order tests).
  template <class Sys>
  Vec fixed_step(Sys& sys, double t, const Vec& y, double h, Vec* embedded = nullptr);

  double t_reached() const { return t_reached_; }
  const IntegrationStats& stats() const { return stats_; }
  const IntegratorOptions& options() const { return opt_; }

 private:
  template <class Sys>
  struct DenseCtx {
    Vern98* self;
    Sys* sys;
    double t, h;
    const Vec* y0;
    const Vec* y1;
  };
  template <class Sys>
  static void build_dense(void* ctx);
  template <int... J>
  void combine(Vec& out, const Vec& y, double h, const std::array<double, 21>& a) const;
  template <int... J>
  void combine_p(Vec& out, int col, double h) const;
  template <class Sys>
  void stages(Sys& sys, double t, const Vec& y, double h, Vec& y_new);
  Vec error_vector(double h) const;
  double error_norm(const Vec& y, const Vec& y_new, double h) const;
  template <class Sys>
  double initial_step(Sys& sys, double t, const Vec& y, const Vec& f0, double hmax, Vec& y1,
                      Vec& f1);

  IntegratorOptions opt_;
  IntegrationStats stats_;
  Workspace w_;
  bool dense_ready_ = false;
  double t_reached_ = 0.0;
};

// ---- implementation ----

// y + h Σ_j a_j k_j over the stages J... (the nonzero entries of one row), one Eigen
// expression: one pass over the state instead of one per term.
template <int N>
template <int... J>
void Vern98<N>::combine(Vec& out, const Vec& y, double h, const std::array<double, 21>& a) const {
  const auto& k = w_.k;
  out = y + (((h * a[J]) * k[J]) + ...);
}

// h Σ_i p[i][col] k_i over the interpolant's stages J...
template <int N>
template <int... J>
void Vern98<N>::combine_p(Vec& out, int col, double h) const {
  const auto& k = w_.k;
  const auto& p = vern98::tableau().p;
  out = (((h * p[J][col]) * k[J]) + ...);
}

template <int N>
template <class Sys>
void Vern98<N>::stages(Sys& sys, double t, const Vec& y, double h, Vec& y_new) {
  const auto& tb = vern98::tableau();
  auto& k = w_.k;
  const auto& a = tb.a;
  Vec yt;
  // The sparsity of Verner's rows (a[i][j] = 0 elsewhere; the order-9 test guards it).
  combine<0>(yt, y, h, a[1]);
  sys(t + tb.c[1] * h, yt, k[1]);
  combine<0, 1>(yt, y, h, a[2]);
  sys(t + tb.c[2] * h, yt, k[2]);
  combine<0, 2>(yt, y, h, a[3]);
  sys(t + tb.c[3] * h, yt, k[3]);
  combine<0, 2, 3>(yt, y, h, a[4]);
  sys(t + tb.c[4] * h, yt, k[4]);
  combine<0, 3, 4>(yt, y, h, a[5]);
  sys(t + tb.c[5] * h, yt, k[5]);
  combine<0, 3, 4, 5>(yt, y, h, a[6]);
  sys(t + tb.c[6] * h, yt, k[6]);
  combine<0, 5, 6>(yt, y, h, a[7]);
  sys(t + tb.c[7] * h, yt, k[7]);
  combine<0, 5, 6, 7>(yt, y, h, a[8]);
  sys(t + tb.c[8] * h, yt, k[8]);
  combine<0, 5, 6, 7, 8>(yt, y, h, a[9]);
  sys(t + tb.c[9] * h, yt, k[9]);
  combine<0, 5, 6, 7, 8, 9>(yt, y, h, a[10]);
  sys(t + tb.c[10] * h, yt, k[10]);
  combine<0, 5, 6, 7, 8, 9, 10>(yt, y, h, a[11]);
  sys(t + tb.c[11] * h, yt, k[11]);
  combine<0, 5, 6, 7, 8, 9, 10, 11>(yt, y, h, a[12]);
  sys(t + tb.c[12] * h, yt, k[12]);
  combine<0, 5, 6, 7, 8, 9, 10, 11, 12>(yt, y, h, a[13]);
  sys(t + tb.c[13] * h, yt, k[13]);
  combine<0, 5, 6, 7, 8, 9, 10, 11, 12, 13>(yt, y, h, a[14]);
  sys(t + tb.c[14] * h, yt, k[14]);
  combine<0, 5, 6, 7, 8, 9, 10, 11, 12>(yt, y, h, a[15]);  // a[15][13..14] = 0
  sys(t + tb.c[15] * h, yt, k[15]);
  combine<0, 7, 8, 9, 10, 11, 12, 13, 14>(y_new, y, h, a[16]);  // row 16 = b
  stats_.rhs_evaluations += 15;
}

template <int N>
typename Vern98<N>::Vec Vern98<N>::error_vector(double h) const {
  const auto& d = vern98::tableau().d;
  const auto& k = w_.k;
  return h * (d[0] * k[0] + d[7] * k[7] + d[8] * k[8] + d[9] * k[9] + d[10] * k[10] +
              d[11] * k[11] + d[12] * k[12] + d[13] * k[13] + d[14] * k[14] + d[15] * k[15]);
}

template <int N>
double Vern98<N>::error_norm(const Vec& y, const Vec& y_new, double h) const {
  const Vec inv_sk =
      (opt_.atol + opt_.rtol * y.cwiseAbs().cwiseMax(y_new.cwiseAbs()).array()).inverse().matrix();
  return std::sqrt(error_vector(h).cwiseProduct(inv_sk).squaredNorm() /
                   static_cast<double>(y.size()));
}

template <int N>
template <class Sys>
double Vern98<N>::initial_step(Sys& sys, double t, const Vec& y, const Vec& f0, double hmax,
                               Vec& y1, Vec& f1) {
  // Hairer's HINIT, as in Dop853, with the error estimate's order 9 in the exponent.
  const Vec sk = (opt_.atol + opt_.rtol * y.cwiseAbs().array()).matrix();
  const double dnf = f0.cwiseQuotient(sk).squaredNorm();
  const double dny = y.cwiseQuotient(sk).squaredNorm();
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
  h = std::min(h, hmax);
  y1 = y + h * f0;
  sys(t + h, y1, f1);
  ++stats_.rhs_evaluations;
  const double der2 = (f1 - f0).cwiseQuotient(sk).norm() / h;
  const double der12 = std::max(der2, std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 9.0);
  return std::min({100.0 * h, h1, hmax});
}

template <int N>
template <class Sys>
void Vern98<N>::build_dense(void* ctx_ptr) {
  auto& ctx = *static_cast<DenseCtx<Sys>*>(ctx_ptr);
  Vern98& self = *ctx.self;
  const auto& tb = vern98::tableau();
  auto& k = self.w_.k;
  const auto& a = tb.a;
  const double h = ctx.h, t = ctx.t;
  const Vec& y0 = *ctx.y0;
  Vec yt;
  self.template combine<0, 7, 8, 9, 10, 11, 12, 13, 14, 16>(yt, y0, h, a[17]);
  (*ctx.sys)(t + tb.c[17] * h, yt, k[17]);
  self.template combine<0, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17>(yt, y0, h, a[18]);
  (*ctx.sys)(t + tb.c[18] * h, yt, k[18]);
  self.template combine<0, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17, 18>(yt, y0, h, a[19]);
  (*ctx.sys)(t + tb.c[19] * h, yt, k[19]);
  self.template combine<0, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17, 18, 19>(yt, y0, h, a[20]);
  (*ctx.sys)(t + tb.c[20] * h, yt, k[20]);
  self.stats_.rhs_evaluations += 4;
  auto& Q = self.w_.Q;
  for (int j = 0; j < 8; ++j) {
    self.template combine_p<0, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17, 18, 19, 20>(Q[j], j, h);
  }
  self.dense_ready_ = true;
}

template <int N>
template <class Sys, class Obs>
IntegrationStatus Vern98<N>::integrate(Sys& sys, double t0, double t1, Vec& y, Obs&& observer) {
  // The control loop of Dop853::integrate, line for line, so that the two pairs differ
  // only in their tableau and error estimate.
  auto& k = w_.k;
  double t = t0;
  t_reached_ = t0;
  if (!y.allFinite()) return IntegrationStatus::kNonFiniteState;
  sys(t, y, k[0]);
  ++stats_.rhs_evaluations;
  if (!k[0].allFinite()) return IntegrationStatus::kNonFiniteState;

  const double hmax = opt_.max_step > 0.0 ? std::min(opt_.max_step, t1 - t0) : t1 - t0;
  Vec y_new, scratch_f;
  double h = opt_.initial_step > 0.0 ? std::min(opt_.initial_step, hmax)
                                     : initial_step(sys, t, y, k[0], hmax, y_new, scratch_f);
  // err ~ h^9: the I part's exponent is 1/9 (Dop853's estimate behaves like h^8).
  const double expo1 = 1.0 / 9.0 - opt_.pi_beta * 0.2;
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
      sys(t_new, y_new, k[16]);
      ++stats_.rhs_evaluations;
      if (!k[16].allFinite()) {
        ++stats_.rejected_steps;
        h *= 0.1;
        last_rejected = true;
        continue;
      }
      ++stats_.steps;
      dense_ready_ = false;
      DenseCtx<Sys> ctx{this, &sys, t, h, &y, &y_new};
      Step step;
      step.t0_ = t;
      step.t1_ = t_new;
      step.y0_ = &y;
      step.y1_ = &y_new;
      step.w_ = &w_;
      step.dense_ready_ = &dense_ready_;
      step.build_ = &build_dense<Sys>;
      step.ctx_ = &ctx;
      observer(static_cast<const Step&>(step));
      k[0] = k[16];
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
typename Vern98<N>::Vec Vern98<N>::fixed_step(Sys& sys, double t, const Vec& y, double h,
                                              Vec* embedded) {
  sys(t, y, w_.k[0]);
  ++stats_.rhs_evaluations;
  Vec y_new;
  stages(sys, t, y, h, y_new);
  if (embedded) *embedded = y_new + error_vector(h);
  return y_new;
}

}  // namespace gsashape::dynamics
