#pragma once
// An input shaper as a value: a finite sequence of impulses (T_i, A_i) whose
// convolution with a command gives the shaped command Σ A_i u(t − T_i)
// (spec §3). The one shaper type of every library: the reference shapes its
// command with it, shaper theory (shaping/) builds and analyses it, the design
// optimises it. Libraries do no I/O: the JSON form {"times", "amplitudes"} is
// read and written by apps/ (app::shaper_json, app::read_shaper_file).
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace gsashape::dynamics {

/// |Σ A_i − 1| allowed by validation. Shapers are written with 17 significant
/// digits; a sum off by more than 1e-9 is a typo or a truncation, not rounding
/// (a cascade of n impulses is off by ~n eps).
inline constexpr double kAmplitudeSumTolerance = 1e-9;

/// Impulses closer than this [s] are one impulse (Shaper::merged()). Far below
/// any time scale of the plant (periods ~1 s) and far above the rounding of
/// sums of a few times of order 1 s (~1e-15 s).
inline constexpr double kMergeTolerance = 1e-9;

/// Impulse times [s] (finite, ≥ 0, non-decreasing) and amplitudes
/// (finite, dimensionless, summing to 1 within kAmplitudeSumTolerance).
/// Negative amplitudes are allowed (some shapers use them). Always valid: every
/// Shaper flies. The identity (the default) is the unshaped command.
class Shaper {
 public:
  /// The identity shaper: one unit impulse at t = 0 (the unshaped command).
  Shaper();
  /// @throws std::invalid_argument naming the field, value and expectation
  ///         (empty, unequal lengths, non-finite, negative or decreasing times,
  ///         amplitudes not summing to 1), e.g. "shaper times[1] = 0.5: expected
  ///         times non-decreasing (times[0] = 0.8)".
  Shaper(std::vector<double> times, std::vector<double> amplitudes);
  /// The shaper of a flight's keys shaper.times [s] and shaper.amplitudes, as a
  /// file gives them: the constructor's checks, with messages that name the keys,
  /// and no impulses at all (both empty) is the identity.
  /// @throws std::invalid_argument naming the key, its value and the expectation, e.g.
  ///         "shaper.times[1] = 0.5: expected >= shaper.times[0] = 0.8 (non-decreasing)".
  static Shaper from_keys(std::vector<double> times, std::vector<double> amplitudes);

  const std::vector<double>& times() const { return times_; }            ///< [s]
  const std::vector<double>& amplitudes() const { return amplitudes_; }  ///< dimensionless
  std::size_t size() const { return times_.size(); }

  /// Time of the last impulse [s]: the delay the shaper adds to the command.
  double duration() const { return times_.back(); }

  /// Impulses within `tolerance` [s] of the first impulse of their group
  /// become one impulse at that first time with the summed amplitude.
  /// @throws std::invalid_argument if tolerance is negative or not finite.
  Shaper merged(double tolerance = kMergeTolerance) const;

  /// Σ A_i u(t − T_i) at time t [s]. `u` is the unshaped command, defined for
  /// all t (for t < 0 it must return its initial value). Works for any value
  /// type with `+` and multiplication by double (double, Eigen vectors, ...).
  template <class Signal>
  auto shape_at(const Signal& u, double t) const {
    using Value = std::decay_t<std::invoke_result_t<const Signal&, double>>;
    Value y = Value(amplitudes_[0] * u(t - times_[0]));
    for (std::size_t i = 1; i < times_.size(); ++i) {
      y = Value(y + amplitudes_[i] * u(t - times_[i]));
    }
    return y;
  }

  /// The shaped command t ↦ Σ A_i u(t − T_i), holding copies of the shaper
  /// and of `u` (safe to call from several threads if `u` is).
  template <class Signal>
  auto shape(Signal u) const {
    return [self = *this, u = std::move(u)](double t) { return self.shape_at(u, t); };
  }

  friend bool operator==(const Shaper&, const Shaper&) = default;

 private:
  std::vector<double> times_;
  std::vector<double> amplitudes_;
};

}  // namespace gsashape::dynamics
