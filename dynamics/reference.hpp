#pragma once
// Position/velocity commands and input shaping (shared/spec/model.md §3).
#include <Eigen/Core>
#include <vector>

#include "dynamics/shaper.hpp"

namespace gsashape::dynamics {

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
  /// @throws std::invalid_argument on non-finite input.
  static Reference step(const Eigen::Vector3d& p0, const Eigen::Vector3d& pf, double t_step = 0.0,
                        const Shaper& shaper = {});
  /// The paper's mission (spec §3): (0,0,0) → (2,4,10) m at t = 0.
  static Reference paper_step(const Shaper& shaper = {});
  /// Constant velocity [m/s] for `duration` [s] from t_start [s], starting at p0, with its
  /// position integral; at rest afterwards.
  /// @throws std::invalid_argument if duration is not finite and > 0, or on non-finite input.
  static Reference velocity_pulse(const Eigen::Vector3d& velocity, double duration,
                                  const Eigen::Vector3d& p0 = Eigen::Vector3d::Zero(),
                                  double t_start = 0.0, const Shaper& shaper = {});
  /// Linear interpolation of knots (t_k, p_k) with velocity the slope; p_0 before t_0, the
  /// last knot held after t_n. Times strictly increasing.
  /// @throws std::invalid_argument on fewer than one knot, size mismatch, non-finite
  ///         values or non-increasing times.
  static Reference piecewise_linear(const std::vector<double>& times,
                                    const std::vector<Eigen::Vector3d>& positions,
                                    const Shaper& shaper = {});
  /// Zero-order hold of the knots, v_ref = 0. Same checks as piecewise_linear.
  static Reference piecewise_constant(const std::vector<double>& times,
                                      const std::vector<Eigen::Vector3d>& positions,
                                      const Shaper& shaper = {});
  /// General form: initial position, then affine pieces (starts strictly increasing).
  /// @throws std::invalid_argument as above.
  static Reference from_pieces(const Eigen::Vector3d& initial, std::vector<Piece> pieces,
                               const Shaper& shaper = {});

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
  /// The shaper as given (the identity when unshaped).
  const Shaper& shaper() const { return shaper_; }
  /// The base profile's position before its first piece [m].
  const Eigen::Vector3d& initial_position() const { return initial_; }
  /// The base profile's affine pieces (a step: one piece with zero velocity).
  const std::vector<Piece>& pieces() const { return pieces_; }

 private:
  Reference() = default;
  Command evaluate_base(double t) const;

  Eigen::Vector3d initial_ = Eigen::Vector3d::Zero();
  std::vector<Piece> pieces_;
  Shaper shaper_;
};

}  // namespace gsashape::dynamics
