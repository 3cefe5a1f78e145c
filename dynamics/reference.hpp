#pragma once
// Position/velocity commands and input shaping (shared/spec/model.md §3).
#include <Eigen/Core>
#include <vector>

namespace gsashape::dynamics {

/// An input shaper: impulses A_i at T_i. Empty, or {T=0: A=1}, means unshaped.
struct ImpulseSequence {
  /// |Σ A_i - 1| allowed. Shapers are written with ~16 significant digits, so a
  /// sum off by more than 1e-9 is a typo or truncation, not rounding.
  static constexpr double kAmplitudeSumTolerance = 1e-9;

  std::vector<double> times;       ///< T_i [s], finite, non-decreasing, first >= 0
  std::vector<double> amplitudes;  ///< A_i [-], finite, Σ A_i = 1 (may be negative)

  /// @throws std::invalid_argument naming the field, its value and the expectation, e.g.
  ///         "shaper.times[1] = 0.5: expected >= shaper.times[0] = 0.8 (non-decreasing)".
  void validate() const;
  /// Time of the last impulse [s]; 0 if empty.
  double duration() const;
};

/// A shaped command p_IS(t) = Σ A_i p_ref(t − T_i), v_IS(t) = Σ A_i v_ref(t − T_i)
/// (both shaped, spec §3). The base profile p_ref is piecewise affine: before the first
/// knot it is the initial position at rest; on [t_k, t_{k+1}) it is
/// p_k + v_k (t − t_k) with v_ref = v_k. Values are right-continuous at jumps.
/// Immutable after construction; evaluate() is const and thread-safe.
class Reference {
 public:
  struct Command {
    Eigen::Vector3d position;  ///< [m]
    Eigen::Vector3d velocity;  ///< [m/s]
  };
  /// One affine piece of the base profile, valid from `start` to the next piece.
  struct Piece {
    double start;              ///< [s]
    Eigen::Vector3d position;  ///< p at `start` [m]
    Eigen::Vector3d velocity;  ///< constant v on the piece [m/s]
  };

  /// Step from p0 to pf at time t_step [s], v_ref = 0.
  /// @throws std::invalid_argument on non-finite input or an invalid shaper.
  static Reference step(const Eigen::Vector3d& p0, const Eigen::Vector3d& pf, double t_step = 0.0,
                        const ImpulseSequence& shaper = {});
  /// The paper's mission (spec §3): (0,0,0) → (2,4,10) m at t = 0.
  static Reference paper_step(const ImpulseSequence& shaper = {});
  /// Constant velocity [m/s] for `duration` [s] from t_start [s], starting at p0, with its
  /// position integral; at rest afterwards.
  /// @throws std::invalid_argument if duration is not finite and > 0, or on non-finite input.
  static Reference velocity_pulse(const Eigen::Vector3d& velocity, double duration,
                                  const Eigen::Vector3d& p0 = Eigen::Vector3d::Zero(),
                                  double t_start = 0.0, const ImpulseSequence& shaper = {});
  /// Linear interpolation of knots (t_k, p_k) with velocity the slope; p_0 before t_0, the
  /// last knot held after t_n. Times strictly increasing.
  /// @throws std::invalid_argument on fewer than one knot, size mismatch, non-finite
  ///         values or non-increasing times.
  static Reference piecewise_linear(const std::vector<double>& times,
                                    const std::vector<Eigen::Vector3d>& positions,
                                    const ImpulseSequence& shaper = {});
  /// Zero-order hold of the knots, v_ref = 0. Same checks as piecewise_linear.
  static Reference piecewise_constant(const std::vector<double>& times,
                                      const std::vector<Eigen::Vector3d>& positions,
                                      const ImpulseSequence& shaper = {});
  /// General form: initial position, then affine pieces (starts strictly increasing).
  /// @throws std::invalid_argument as above.
  static Reference from_pieces(const Eigen::Vector3d& initial, std::vector<Piece> pieces,
                               const ImpulseSequence& shaper = {});

  /// The command between two consecutive discontinuities, where it is affine:
  /// p(t) = position + velocity (t − t_ref). Integrators use it so that a stage at
  /// the right end of a piece sees the left limit, not the value after the jump.
  struct AffineCommand {
    double t_ref;              ///< [s]
    Eigen::Vector3d position;  ///< p(t_ref) [m]
    Eigen::Vector3d velocity;  ///< [m/s]
    Command at(double t) const { return Command{position + velocity * (t - t_ref), velocity}; }
  };

  /// The shaped command at t [s] (right-continuous).
  Command evaluate(double t) const;
  /// The affine command on (t_begin, t_end), an interval free of discontinuities.
  AffineCommand affine_on(double t_begin, double t_end) const;
  /// Sorted, unique times in [0, t_end] where the shaped command (position or
  /// velocity) may jump: every piece start shifted by every impulse time.
  std::vector<double> discontinuities(double t_end) const;
  /// The last such time over all t (where the command settles) [s].
  double last_discontinuity() const;
  /// The shaper as given (empty means unshaped).
  const ImpulseSequence& shaper() const { return shaper_; }

 private:
  Reference() = default;
  Command evaluate_base(double t) const;

  Eigen::Vector3d initial_ = Eigen::Vector3d::Zero();
  std::vector<Piece> pieces_;
  ImpulseSequence shaper_;
  std::vector<double> times_{0.0}, amplitudes_{1.0};  // normalised impulses
};

}  // namespace gsashape::dynamics
