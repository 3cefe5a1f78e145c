#include "dynamics/flight_sensitivity.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynamics/flight_hook.hpp"
#include "dynamics/format.hpp"

namespace gsashape::dynamics {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using detail::fmt;
using Columns = Eigen::Matrix<double, kStateSize, Eigen::Dynamic>;
using SwingRows = Eigen::Matrix<double, 2, Eigen::Dynamic>;  // rows α, β of the sensitivities
using Step = Dop853<kStateSize>::Step;

// The sensitivities of the state along the directions (columns of `directions`, in
// (T_0..T_{N-1}, A_0..A_{N-1})), carried along the nominal flight's steps by the hook's events.
class SensitivityHook final : public detail::FlightHook {
 public:
  SensitivityHook(const PlantParams& plant, const ControllerParams& ctrl, const Reference& ref,
                  const Eigen::MatrixXd& directions)
      : plant_(plant),
        ctrl_(ctrl),
        times_(ref.shaper().times()),
        amplitudes_(ref.shaper().amplitudes()),
        n_(static_cast<int>(times_.size())),
        cols_(directions.cols()),
        D_(directions),
        t_step_(ref.pieces().front().start),
        p0_(ref.initial_position()),
        pf_(ref.pieces().front().position),
        S_(Columns::Zero(kStateSize, cols_)),
        S1_(S_),
        base_(3, n_),
        active_(times_.size(), false) {
    for (auto& k : K_) k = Columns::Zero(kStateSize, cols_);
    for (auto& f : F_) f = SwingRows::Zero(2, cols_);
    base_.colwise() = p0_;
    dc_ = base_ * D_.bottomRows(n_);
  }

  void on_piece(double a, double /*b*/, const Reference::AffineCommand& command,
                const State& x) override {
    cmd_ = command.at(a);
    fsal_ = false;
    State f_plus;
    bool have_f_plus = false;
    for (int i = 0; i < n_; ++i) {
      // The same test as Reference::evaluate_base on this piece's command (its midpoint).
      const bool now = t_step_ <= command.t_ref - times_[static_cast<std::size_t>(i)];
      if (now && !active_[static_cast<std::size_t>(i)] && !D_.row(i).isZero(0.0)) {
        // Impulse i's jump: moving T_i later keeps the command without impulse i's step a
        // moment longer. f is affine in the command, so this is impulse i's alone.
        if (!have_f_plus) {
          closed_loop_rhs(plant_, ctrl_, cmd_, x, f_plus);
          ++evaluations_;
          have_f_plus = true;
        }
        Reference::Command minus = cmd_;
        minus.position -= amplitudes_[static_cast<std::size_t>(i)] * (pf_ - p0_);
        State f_minus;
        closed_loop_rhs(plant_, ctrl_, minus, x, f_minus);
        ++evaluations_;
        S_.noalias() += (f_minus - f_plus) * D_.row(i);
      }
      active_[static_cast<std::size_t>(i)] = now;
      base_.col(i) = now ? pf_ : p0_;
    }
    // ∂p_cmd/∂A_i = p_base(t − T_i) on this piece, along each direction.
    dc_ = base_ * D_.bottomRows(n_);
  }

  void on_rhs(double t, const State& x, const State& dxdt) override {
    Record& r = ring_[static_cast<std::size_t>(count_ % kRing)];
    r.t = t;
    r.y = x;
    r.f = dxdt;
    ++count_;
  }

  void on_step(const Step& s, const FlightResult& res, const detail::RangeSoFar& alpha,
               const detail::RangeSoFar& beta) override {
    const auto& tb = dop853::tableau();
    const double t0 = s.t0(), t1 = s.t1(), h = t1 - t0;
    // The accepted trial's stages 1..11 and the FSAL evaluation at (t1, y1) are the last
    // 12 evaluations before the observer (Dop853::integrate); simulate_flight's scans may
    // have added the 3 of the dense output since.
    last_ = -1;
    for (long back = 1; back <= 4 && back <= count_; ++back) {
      const Record& r = ring_[static_cast<std::size_t>((count_ - back) % kRing)];
      if (r.t == t1 && r.y == s.y1()) {
        last_ = count_ - back;
        break;
      }
    }
    if (last_ < 11) {
      throw std::logic_error(
          "simulate_flight_sensitivity: the stage records do not match the step");
    }
    if (!fsal_) directional(s.y0(), s.f0(), S_, K_[0]);
    Columns sig;
    for (int i = 1; i <= 11; ++i) {
      const Record& r = record(i - 1);
      if (std::abs(r.t - (t0 + tb.c[static_cast<std::size_t>(i)] * h)) >
          1e-9 * (1.0 + std::abs(t1))) {
        throw std::logic_error("simulate_flight_sensitivity: a stage time does not match the step");
      }
      stage_sum(i, h, sig);
      directional(r.y, r.f, sig, K_[static_cast<std::size_t>(i)]);
    }
    stage_sum(12, h, S1_);
    directional(s.y1(), s.f1(), S1_, K_[12]);
    fsal_ = true;
    dense_ready_ = false;
    step_ = &s;

    collect(res.alpha_extremes, seen_alpha_, 0, alpha_at_);
    collect(res.beta_extremes, seen_beta_, 1, beta_at_);
    track(alpha, range_alpha_, 0, alpha_at_);
    track(beta, range_beta_, 1, beta_at_);
    S_.swap(S1_);
    K_[0].swap(K_[12]);  // FSAL: the next step starts where this one ended
    step_ = nullptr;
  }

  // The gradients of the finished flight.
  FlightSensitivity finish(FlightResult flight) {
    FlightSensitivity out;
    const bool ok = flight.status == IntegrationStatus::kSuccess;
    const Eigen::Index p = cols_;
    const auto at = [&](const std::vector<std::pair<double, Eigen::VectorXd>>& store, double t,
                        int row) -> Eigen::VectorXd {
      if (!ok) return Eigen::VectorXd::Constant(p, kNaN);
      for (const auto& e : store) {
        if (e.first == t) return e.second;
      }
      if (t == 0.0) return Eigen::VectorXd::Zero(p);
      if (t == flight.t_reached) return kRadToDeg * S_.row(kAlpha + row).transpose();
      return Eigen::VectorXd::Constant(p, kNaN);  // not a point the flight recorded
    };
    for (const Extremum& e : flight.alpha_extremes) {
      out.alpha_extremes_gradient.push_back(at(alpha_at_, e.t, 0));
    }
    for (const Extremum& e : flight.beta_extremes) {
      out.beta_extremes_gradient.push_back(at(beta_at_, e.t, 1));
    }
    out.range_alpha_gradient =
        at(alpha_at_, range_alpha_.t_hi, 0) - at(alpha_at_, range_alpha_.t_lo, 0);
    out.range_beta_gradient = at(beta_at_, range_beta_.t_hi, 1) - at(beta_at_, range_beta_.t_lo, 1);
    out.final_state_sensitivity =
        ok ? Eigen::MatrixXd(S_) : Eigen::MatrixXd::Constant(kStateSize, p, kNaN);
    out.sensitivity_rhs_evaluations = evaluations_;
    out.flight = std::move(flight);
    return out;
  }

 private:
  struct Record {
    double t = 0.0;
    State y, f;
  };
  static constexpr long kRing = 16;

  // Stage j + 1 of the accepted step (j = 0..10).
  const Record& record(int j) const {
    return ring_[static_cast<std::size_t>((last_ - 11 + j) % kRing)];
  }

  // S_ + h Σ_j a[i][j] K_j over the stages before i.
  void stage_sum(int i, double h, Columns& out) const {
    const auto& a = dop853::tableau().a[static_cast<std::size_t>(i)];
    out = S_;
    for (int j = 0; j < i; ++j) {
      const double aij = a[static_cast<std::size_t>(j)];
      if (aij != 0.0) out.noalias() += (h * aij) * K_[static_cast<std::size_t>(j)];
    }
  }

  // out.col(j) = J sig.col(j) + (∂f/∂p_cmd) dc_.col(j) by one directional difference of
  // the right-hand side at (y, cmd_), whose value there is fy. Zero columns cost nothing.
  void directional(const State& y, const State& fy, const Columns& sig, Columns& out) {
    const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
    const State inv_y = (1.0 + y.array().abs()).inverse().matrix();
    const Eigen::Vector3d inv_c = (1.0 + cmd_.position.array().abs()).inverse().matrix();
    State yp, fp;
    for (Eigen::Index j = 0; j < sig.cols(); ++j) {
      // ε makes the largest relative perturbation ε |s_i| / (1 + |y_i|) sqrt(eps).
      const double d = std::max(sig.col(j).cwiseProduct(inv_y).lpNorm<Eigen::Infinity>(),
                                dc_.col(j).cwiseProduct(inv_c).lpNorm<Eigen::Infinity>());
      if (d == 0.0) {
        out.col(j).setZero();
        continue;
      }
      const double eps = root_eps / d;
      yp = y + eps * sig.col(j);
      Reference::Command cp = cmd_;
      cp.position += eps * dc_.col(j);
      closed_loop_rhs(plant_, ctrl_, cp, yp, fp);
      ++evaluations_;
      out.col(j) = (fp - fy) / eps;
    }
  }

  // The continuous extension of the sensitivities' α, β rows on the current step.
  void build_dense() {
    const auto& tb = dop853::tableau();
    const Step& s = *step_;
    const double h = s.t1() - s.t0();
    // The nominal stages k_0..k_12 of the step.
    std::array<const State*, 16> k{};
    k[0] = &s.f0();
    for (int i = 1; i <= 11; ++i) k[static_cast<std::size_t>(i)] = &record(i - 1).f;
    k[12] = &s.f1();
    std::array<State, 3> extra;
    Columns sig;
    for (int i = 13; i < 16; ++i) {
      const auto& a = tb.a[static_cast<std::size_t>(i)];
      State yt = State::Zero();
      for (int j = 0; j < i; ++j) {
        if (a[static_cast<std::size_t>(j)] != 0.0)
          yt += a[static_cast<std::size_t>(j)] * *k[static_cast<std::size_t>(j)];
      }
      yt = s.y0() + h * yt;
      State& fi = extra[static_cast<std::size_t>(i - 13)];
      closed_loop_rhs(plant_, ctrl_, cmd_, yt, fi);
      ++evaluations_;
      k[static_cast<std::size_t>(i)] = &fi;
      stage_sum(i, h, sig);
      directional(yt, fi, sig, K_[static_cast<std::size_t>(i)]);
    }
    const auto rows = [](const Columns& m) { return m.middleRows<2>(kAlpha); };
    const SwingRows dy = rows(S1_) - rows(S_);
    F_[0] = dy;
    F_[1] = h * rows(K_[0]) - dy;
    F_[2] = 2.0 * dy - h * (rows(K_[12]) + rows(K_[0]));
    for (int r = 0; r < 4; ++r) {
      const auto& d = tb.d[static_cast<std::size_t>(r)];
      SwingRows acc = d[0] * rows(K_[0]);
      for (int j = 5; j < 16; ++j)
        acc += d[static_cast<std::size_t>(j)] * rows(K_[static_cast<std::size_t>(j)]);
      F_[static_cast<std::size_t>(3 + r)] = h * acc;
    }
    dense_ready_ = true;
  }

  // Rows α, β of the sensitivities at t in [t0, t1] of the current step [rad per unit].
  SwingRows swing_at(double t) {
    const Step& s = *step_;
    if (t == s.t1()) return S1_.middleRows<2>(kAlpha);
    if (t == s.t0()) return S_.middleRows<2>(kAlpha);
    if (!dense_ready_) build_dense();
    const double u = (t - s.t0()) / (s.t1() - s.t0()), u1 = 1.0 - u;
    const SwingRows par = F_[3] + u * (F_[4] + u1 * (F_[5] + u * F_[6]));
    return S_.middleRows<2>(kAlpha) + u * (F_[0] + u1 * (F_[1] + u * (F_[2] + u1 * par)));
  }

  // The gradients [deg per unit] of the extremes the step added.
  void collect(const std::vector<Extremum>& extremes, std::size_t& seen, int row,
               std::vector<std::pair<double, Eigen::VectorXd>>& store) {
    for (; seen < extremes.size(); ++seen) {
      const double t = extremes[seen].t;
      store.emplace_back(t, kRadToDeg * swing_at(t).row(row).transpose());
    }
  }

  // The gradient where the range's lo or hi moved in this step.
  void track(const detail::RangeSoFar& now, detail::RangeSoFar& prev, int row,
             std::vector<std::pair<double, Eigen::VectorXd>>& store) {
    const auto add = [&](double t) {
      for (auto it = store.rbegin(); it != store.rend() && it->first >= step_->t0(); ++it) {
        if (it->first == t) return;
      }
      store.emplace_back(t, kRadToDeg * swing_at(t).row(row).transpose());
    };
    if (now.lo != prev.lo || now.t_lo != prev.t_lo) add(now.t_lo);
    if (now.hi != prev.hi || now.t_hi != prev.t_hi) add(now.t_hi);
    prev = now;
  }

  const PlantParams& plant_;
  const ControllerParams& ctrl_;
  const std::vector<double>& times_;
  const std::vector<double>& amplitudes_;
  int n_;
  Eigen::Index cols_;
  const Eigen::MatrixXd& D_;  // the directions, 2N x cols_
  double t_step_;
  Eigen::Vector3d p0_, pf_;
  Columns S_, S1_;              // at the start and the end of the current step
  Eigen::Matrix3Xd base_;       // p_base(t − T_i) on the current piece, one column per impulse
  Eigen::Matrix3Xd dc_;         // ∂p_cmd along each direction on the current piece
  std::vector<bool> active_;    // impulse i's step is in the command
  std::array<Columns, 16> K_;   // the sensitivities' stages
  std::array<SwingRows, 7> F_;  // their continuous extension, rows α and β
  bool fsal_ = false, dense_ready_ = false;
  Reference::Command cmd_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Record, kRing> ring_;
  long count_ = 0;
  long last_ = -1;  // the index of the accepted step's FSAL evaluation
  long evaluations_ = 0;
  const Step* step_ = nullptr;
  std::size_t seen_alpha_ = 0, seen_beta_ = 0;
  detail::RangeSoFar range_alpha_{0.0, 0.0, 0.0, 0.0}, range_beta_{0.0, 0.0, 0.0, 0.0};
  std::vector<std::pair<double, Eigen::VectorXd>> alpha_at_, beta_at_;  // (t, gradient)
};

}  // namespace

bool is_shaped_step(const Reference& reference) {
  const auto& pieces = reference.pieces();
  return pieces.size() == 1 && (pieces.front().velocity.array() == 0.0).all();
}

namespace {

void require_shaped_step(const Reference& reference) {
  const auto& pieces = reference.pieces();
  if (pieces.size() != 1) {
    throw std::invalid_argument("reference.pieces has " + std::to_string(pieces.size()) +
                                " entries: expected 1 (a shaped step)");
  }
  const Eigen::Vector3d& v = pieces.front().velocity;
  if (!(v.array() == 0.0).all()) {
    throw std::invalid_argument("reference.pieces[0].velocity = (" + fmt(v[0]) + ", " + fmt(v[1]) +
                                ", " + fmt(v[2]) + "): expected 0 (a step)");
  }
}

}  // namespace

FlightSensitivity simulate_flight_sensitivity(const PlantParams& plant,
                                              const ControllerParams& ctrl,
                                              const Reference& reference,
                                              const FlightOptions& options,
                                              const Eigen::MatrixXd& directions) {
  require_shaped_step(reference);
  const auto n2 = static_cast<Eigen::Index>(2 * reference.shaper().size());
  if (directions.size() > 0 && directions.rows() != n2) {
    throw std::invalid_argument("sensitivity.directions has " + std::to_string(directions.rows()) +
                                " rows: expected 2N = " + std::to_string(n2) +
                                " (d T_i, then d A_i)");
  }
  if (!directions.allFinite()) {
    throw std::invalid_argument("sensitivity.directions: expected finite entries");
  }
  const Eigen::MatrixXd seed =
      directions.size() > 0 ? directions : Eigen::MatrixXd(Eigen::MatrixXd::Identity(n2, n2));
  FlightOptions o = options;
  o.record_extremes = true;
  SensitivityHook hook(plant, ctrl, reference, seed);
  FlightResult flight = detail::simulate_flight_hooked(plant, ctrl, reference, o, hook);
  return hook.finish(std::move(flight));
}

}  // namespace gsashape::dynamics
