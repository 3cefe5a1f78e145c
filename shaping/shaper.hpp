#pragma once
// An input shaper as a value: a finite sequence of impulses (T_i, A_i) whose
// convolution with a command gives the shaped command Σ A_i u(t − T_i)
// (spec §3). Libraries do no I/O: the JSON form {"times", "amplitudes"} is
// read and written by apps/ (app::shaper_json, app::read_shaper_file).
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

#include "dynamics/reference.hpp"

namespace gsashape::shaping {

/// |Σ A_i − 1| allowed by validation: the simulator's own tolerance
/// (dynamics::ImpulseSequence), so every valid Shaper flies. Shapers are
/// written with 17 significant digits; a sum off by more than 1e-9 is a typo
/// or a truncation, not rounding (a cascade of n impulses is off by ~n eps).
inline constexpr double kAmplitudeSumTolerance = dynamics::ImpulseSequence::kAmplitudeSumTolerance;

/// Impulses closer than this [s] are one impulse (merge()). Far below any
/// time scale of the plant (periods ~1 s) and far above the rounding of sums
/// of a few times of order 1 s (~1e-15 s).
inline constexpr double kMergeTolerance = 1e-9;

/// Impulse times [s] (finite, ≥ 0, non-decreasing) and amplitudes
/// (finite, dimensionless, summing to 1 within kAmplitudeSumTolerance).
/// Negative amplitudes are allowed (some shapers use them).
class Shaper {
 public:
  /// The identity shaper: one unit impulse at t = 0 (the unshaped command).
  Shaper();
  /// @throws std::invalid_argument naming the field, value and expectation
  ///         (empty, unequal lengths, non-finite, negative or decreasing times,
  ///         amplitudes not summing to 1).
  Shaper(std::vector<double> times, std::vector<double> amplitudes);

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

/// The shaper as the simulator sees it (same times and amplitudes).
dynamics::ImpulseSequence to_impulse_sequence(const Shaper& shaper);
/// A simulator impulse sequence as a Shaper; an empty one is the identity.
/// @throws std::invalid_argument as the Shaper constructor.
Shaper from_impulse_sequence(const dynamics::ImpulseSequence& sequence);

/// The convolution of two shapers: every pair of impulses gives one impulse at
/// T_a + T_b with amplitude A_a A_b; the result is sorted by time and
/// coincident impulses are merged with `merge_tolerance` [s].
Shaper cascade(const Shaper& a, const Shaper& b, double merge_tolerance = kMergeTolerance);

/// The convolution of several shapers, in order (the identity for none).
Shaper cascade(const std::vector<Shaper>& shapers, double merge_tolerance = kMergeTolerance);

}  // namespace gsashape::shaping
