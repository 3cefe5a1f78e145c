#pragma once
// Adaptive explicit Dormand–Prince 8(5,3) ("DOP853", Hairer, Nørsett & Wanner,
// Solving ODEs I, §II.10) with PI step control and its 7th-order dense output.
// The integrator object owns only scratch and counters; one object per flight.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace gsashape::dynamics {

/// Step control options. Error per step, per component i:
/// |err_i| <= atol + rtol * max(|y_i(t)|, |y_i(t+h)|), combined in the RMS norm.
struct IntegratorOptions {
  /// Defaults: chosen by the contract (R_α, R_β within 1e-6 deg of their converged value)
  /// with a measured margin of 10x or more: over 5 x 17 grids of (m, L), shaped and
  /// unshaped, the worst |ΔR| at 2e-9 is 5.6e-8 deg in the paper's box (18x) and 2.0e-8 deg
  /// in m in [0.5, 2], L in [0.5, 3] (50x) (`bench_flight --sweep`). 10x because the error is
  /// not monotonic in the tolerance (5e-9 did worse than 1e-8), moves by 1.4x with rounding
  /// alone (7.6e-8 before the stage sums were fused), and is only sampled in (m, L); 1e-8
  /// leaves 4x, 3e-9 6.7x, 1e-9 28x for 10% more work. Checked at every grid point by
  /// flight_test.cpp.
  double rtol = 2e-9;
  double atol = 2e-9;
  double initial_step = 0.0;  ///< [s]; 0 = Hairer's automatic estimate at every restart
  double max_step = 0.0;      ///< [s]; 0 = unlimited (bounded by the piece length)
  double min_step = 1e-12;    ///< [s]; a step below this ends with kStepSizeUnderflow
  long max_steps = 200000;    ///< accepted + rejected steps per integrate() call series
  double pi_beta = 0.04;      ///< PI (Lund-stabilised) control exponent; 0 = plain I control
  double safety = 0.9;        ///< step-size safety factor
  double min_factor = 0.333;  ///< lower bound on h_new / h
  double max_factor = 6.0;    ///< upper bound on h_new / h

  /// @throws std::invalid_argument naming the field, e.g. "integrator.rtol = 0: expected a
  ///         finite value > 0" (also atol, min_step > 0; initial_step, max_step >= 0;
  ///         max_steps > 0; 0 <= pi_beta < 0.2; 0 < safety <= 1; 0 < min_factor < 1 < max_factor).
  void validate() const;
};

enum class IntegrationStatus { kSuccess, kStepSizeUnderflow, kTooManySteps, kNonFiniteState };
/// "success", "step-size underflow", "too many steps", "non-finite state".
std::string to_string(IntegrationStatus status);

/// Work counters, summed over all integrate() calls of one integrator.
struct IntegrationStats {
  long steps = 0;           ///< accepted steps
  long rejected_steps = 0;  ///< rejected trial steps (error or non-finite)
  long rhs_evaluations = 0;
};

namespace dop853 {
/// Butcher tableau of DOP853 (12 stages + FSAL + 3 dense-output stages), the published
/// coefficients of Hairer's dop853.f.
struct Tableau {
  std::array<double, 16> c;
  std::array<std::array<double, 16>, 16> a;  // a[i][j], j < i; row 12 = 8th-order weights
  std::array<double, 13> e3, e5;             // error weights (3rd and 5th order)
  std::array<std::array<double, 16>, 4> d;   // dense-output weights
};
const Tableau& tableau();
}  // namespace dop853

/// DOP853 over fixed-size Eigen vectors of dimension N. A system is any callable
/// `void(double t, const Vec& y, Vec& dydt)`. The observer is called after every
/// accepted step with a Step, whose dense output is built on first use (3 extra RHS
/// evaluations; steps nobody interpolates do not pay for it).
template <int N>
class Dop853 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

 private:
  struct Workspace {
    std::array<Vec, 16> k;
    std::array<Vec, 7> F;
  };

 public:
  /// @throws std::invalid_argument if options are invalid.
  explicit Dop853(const IntegratorOptions& options) : opt_(options) { opt_.validate(); }

  /// One accepted step [t0, t1], given to observers.
  class Step {
   public:
    double t0() const { return t0_; }
    double t1() const { return t1_; }
    const Vec& y0() const { return *y0_; }
    const Vec& y1() const { return *y1_; }
    const Vec& f0() const { return w_->k[0]; }   ///< dy/dt at t0
    const Vec& f1() const { return w_->k[12]; }  ///< dy/dt at t1

    /// Component i of the 7th-order continuous extension at t in [t0, t1].
    double component(int i, double t) const {
      ensure_dense();
      const double s = (t - t0_) / (t1_ - t0_), s1 = 1.0 - s;
      const auto& F = w_->F;
      const double par = F[3][i] + s * (F[4][i] + s1 * (F[5][i] + s * F[6][i]));
      return (*y0_)[i] + s * (F[0][i] + s1 * (F[1][i] + s * (F[2][i] + s1 * par)));
    }
    /// The whole state at t in [t0, t1].
    Vec state(double t) const {
      ensure_dense();
      const double s = (t - t0_) / (t1_ - t0_), s1 = 1.0 - s;
      const auto& F = w_->F;
      const Vec par = F[3] + s * (F[4] + s1 * (F[5] + s * F[6]));
      return *y0_ + s * (F[0] + s1 * (F[1] + s * (F[2] + s1 * par)));
    }

   private:
    friend class Dop853;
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

  /// Integrates y from t0 to t1 (> t0) on one smooth piece: the last step lands on t1
  /// exactly and no stage is evaluated beyond it. Each call is a restart (fresh FSAL and,
  /// unless initial_step > 0, a fresh step estimate), as required at command jumps.
  /// On failure y holds the state at t_reached().
  template <class Sys, class Obs>
  IntegrationStatus integrate(Sys& sys, double t0, double t1, Vec& y, Obs&& observer);
  /// Same, without observer.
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
  template <class Sys>
  struct DenseCtx {
    Dop853* self;
    Sys* sys;
    double t, h;
    const Vec* y0;
    const Vec* y1;
  };
  template <class Sys>
  static void build_dense(void* ctx);
  template <int... J>
  void combine(Vec& out, const Vec& y, double h, const std::array<double, 16>& a) const;
  template <class Sys>
  void stages(Sys& sys, double t, const Vec& y, double h, Vec& y_new);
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

// y + h Σ_j a_j k_j over the stages J... (the nonzero entries of one tableau row), as a
// single Eigen expression: one pass over the state instead of one per term.
template <int N>
template <int... J>
void Dop853<N>::combine(Vec& out, const Vec& y, double h, const std::array<double, 16>& a) const {
  const auto& k = w_.k;
  out = y + (((h * a[J]) * k[J]) + ...);
}

template <int N>
template <class Sys>
void Dop853<N>::stages(Sys& sys, double t, const Vec& y, double h, Vec& y_new) {
  const auto& tb = dop853::tableau();
  auto& k = w_.k;
  const auto& a = tb.a;
  Vec yt;
  // The sparsity of DOP853's rows (a[i][j] = 0 elsewhere; the order-8 test guards it).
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
  combine<0, 3, 4, 5, 6>(yt, y, h, a[7]);
  sys(t + tb.c[7] * h, yt, k[7]);
  combine<0, 3, 4, 5, 6, 7>(yt, y, h, a[8]);
  sys(t + tb.c[8] * h, yt, k[8]);
  combine<0, 3, 4, 5, 6, 7, 8>(yt, y, h, a[9]);
  sys(t + tb.c[9] * h, yt, k[9]);
  combine<0, 3, 4, 5, 6, 7, 8, 9>(yt, y, h, a[10]);
  sys(t + tb.c[10] * h, yt, k[10]);
  combine<0, 3, 4, 5, 6, 7, 8, 9, 10>(yt, y, h, a[11]);
  sys(t + tb.c[11] * h, yt, k[11]);
  combine<0, 5, 6, 7, 8, 9, 10, 11>(y_new, y, h, a[12]);  // a[12][1..4] = 0
  stats_.rhs_evaluations += 11;
}

template <int N>
double Dop853<N>::error_norm(const Vec& y, const Vec& y_new, double h) const {
  const auto& tb = dop853::tableau();
  const auto& k = w_.k;
  const auto& e5c = tb.e5;
  const auto& e3c = tb.e3;
  // Both error weights vanish at stages 1..4, like the 8th-order weights b (e3 = b − bhh).
  const Vec e5 = e5c[0] * k[0] + e5c[5] * k[5] + e5c[6] * k[6] + e5c[7] * k[7] + e5c[8] * k[8] +
                 e5c[9] * k[9] + e5c[10] * k[10] + e5c[11] * k[11];
  const Vec e3 = e3c[0] * k[0] + e3c[5] * k[5] + e3c[6] * k[6] + e3c[7] * k[7] + e3c[8] * k[8] +
                 e3c[9] * k[9] + e3c[10] * k[10] + e3c[11] * k[11];
  // One division per component instead of two.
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
double Dop853<N>::initial_step(Sys& sys, double t, const Vec& y, const Vec& f0, double hmax,
                               Vec& y1, Vec& f1) {
  // Hairer's HINIT: an explicit Euler step of size h0 estimates the second derivative.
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
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 8.0);
  return std::min({100.0 * h, h1, hmax});
}

template <int N>
template <class Sys>
void Dop853<N>::build_dense(void* ctx_ptr) {
  auto& ctx = *static_cast<DenseCtx<Sys>*>(ctx_ptr);
  Dop853& self = *ctx.self;
  const auto& tb = dop853::tableau();
  auto& k = self.w_.k;
  const double h = ctx.h;
  Vec yt;
  for (int i = 13; i < 16; ++i) {
    yt = k[0] * tb.a[i][0];
    for (int j = 1; j < i; ++j) {
      if (tb.a[i][j] != 0.0) yt += k[j] * tb.a[i][j];
    }
    yt = *ctx.y0 + h * yt;
    (*ctx.sys)(ctx.t + tb.c[i] * h, yt, k[i]);
  }
  self.stats_.rhs_evaluations += 3;
  auto& F = self.w_.F;
  const Vec dy = *ctx.y1 - *ctx.y0;
  F[0] = dy;
  F[1] = h * k[0] - dy;
  F[2] = 2.0 * dy - h * (k[12] + k[0]);
  for (int r = 0; r < 4; ++r) {
    Vec acc = k[0] * tb.d[r][0];
    for (int j = 5; j < 16; ++j) acc += k[j] * tb.d[r][j];
    F[3 + r] = h * acc;
  }
  self.dense_ready_ = true;
}

template <int N>
template <class Sys, class Obs>
IntegrationStatus Dop853<N>::integrate(Sys& sys, double t0, double t1, Vec& y, Obs&& observer) {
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
  const double expo1 = 1.0 / 8.0 - opt_.pi_beta * 0.2;
  double facold = 1e-4;
  bool last_rejected = false;
  const long max_total = opt_.max_steps;

  while (t < t1) {
    if (stats_.steps + stats_.rejected_steps >= max_total) return IntegrationStatus::kTooManySteps;
    // Land on t1 exactly; stretch by up to 1% rather than leave a sliver of a step.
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
      // Too large a step can leave the domain (e.g. tilt through 90°); shrink and retry.
      ++stats_.rejected_steps;
      h *= 0.1;
      last_rejected = true;
      if (h < opt_.min_step) return IntegrationStatus::kNonFiniteState;
      continue;
    }
    const double fac11 = std::pow(err, expo1);
    if (err <= 1.0) {
      // PI control (Hairer's stabilised step size control).
      double fac = fac11 / std::pow(facold, opt_.pi_beta);
      fac = std::clamp(fac / opt_.safety, 1.0 / opt_.max_factor, 1.0 / opt_.min_factor);
      double h_new = h / fac;
      facold = std::max(err, 1e-4);
      const double t_new = last ? t1 : t + h;
      sys(t_new, y_new, k[12]);
      ++stats_.rhs_evaluations;
      if (!k[12].allFinite()) {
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
      k[0] = k[12];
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
typename Dop853<N>::Vec Dop853<N>::fixed_step(Sys& sys, double t, const Vec& y, double h) {
  sys(t, y, w_.k[0]);
  ++stats_.rhs_evaluations;
  Vec y_new;
  stages(sys, t, y, h, y_new);
  return y_new;
}

}  // namespace gsashape::dynamics
