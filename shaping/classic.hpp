#pragma once
// Closed-form shapers per vibration mode (spec §5) and their cascade over
// several modes. A mode is given by its identified damped frequency f [Hz]
// and damping ratio ζ: ω_d = 2πf, half period π/ω_d = 1/(2f), and ζ enters
// the amplitudes through K' = exp(ζπ/√(1−ζ²)).
#include <functional>
#include <string>
#include <vector>

#include "dynamics/shaper.hpp"

namespace gsashape::shaping {

/// One lightly damped mode.
struct Mode {
  double frequency_hz = 0.0;   ///< damped frequency f [Hz], > 0
  double damping_ratio = 0.0;  ///< ζ, in [0, 1)
  /// @throws std::invalid_argument naming the field and value.
  void validate() const;
  /// ω_d = 2πf [rad/s].
  double damped_angular_frequency() const;
  /// ω_n = ω_d / √(1−ζ²) [rad/s].
  double natural_angular_frequency() const;
};

/// K' = exp(ζπ/√(1−ζ²)): the decay of the mode over a half period, inverted.
double half_period_decay_ratio(const Mode& mode);

/// ZV (the paper's non-robust shaper): A = (K', 1)/(1 + K') at (0, π/ω_d).
/// V = 0 at the design mode. @throws std::invalid_argument for a bad mode.
dynamics::Shaper zv(const Mode& mode);

/// ZV^n: n ZV shapers convolved, A_k = C(n,k) K'^(n−k) / (1+K')^n at
/// k π/ω_d, k = 0..n. n = 2 is ZVD (the paper's robust shaper), n = 3 ZVDD.
/// V and its first n−1 frequency derivatives vanish at the design mode.
/// @throws std::invalid_argument for a bad mode or n < 1.
dynamics::Shaper zv_power(const Mode& mode, int n);
inline dynamics::Shaper zvd(const Mode& mode) { return zv_power(mode, 2); }
inline dynamics::Shaper zvdd(const Mode& mode) { return zv_power(mode, 3); }

/// EI (extra-insensitive) shaper for tolerable vibration `v_tol` (a fraction,
/// 0.05 = 5%). Undamped it is exactly A = ((1+V)/4, (1−V)/2, (1+V)/4) at
/// (0, T_d/2, T_d), T_d = 1/f: V(f) = V_tol at the design frequency with two
/// zeros either side (Singhose, Seering and Singer, "Residual vibration
/// reduction using vector diagrams to generate shaping inputs", J. Mech.
/// Design 116, 1994). For ζ > 0 it uses Singhose's curve fit in ζ and V:
///   A1 = 0.24968 + 0.24961 V + (0.80008 + 1.23328 V) ζ + (0.49599 + 3.17316 V) ζ²
///   A3 = 0.25149 + 0.21474 V + (−0.83249 + 1.41498 V) ζ + (0.85181 − 4.90094 V) ζ²
///   A2 = 1 − A1 − A3
///   t2/T_d = 0.4999 + 0.46159 Vζ + 4.26169 Vζ² + 1.75601 Vζ³ + 8.57843 V²ζ
///            − 108.644 V²ζ² + 336.989 V²ζ³        (t3 = T_d)
/// (the form also used by Klipper's shaper_defs.py), fitted for ζ ≤ 0.3 and
/// small V. @throws std::invalid_argument for a bad mode, v_tol outside
/// (0, 0.25] or ζ > 0.3.
dynamics::Shaper ei(const Mode& mode, double v_tol = 0.05);

/// The band of a minimax shaper as multiples of the mode's ω_d.
struct MinimaxBand {
  double lower_ratio = 0.7;  ///< ω_L / ω_d
  double upper_ratio = 1.3;  ///< ω_U / ω_d
  /// @throws std::invalid_argument unless 0 < lower_ratio < upper_ratio.
  void validate() const;
};

/// Singh and Muenchhof's closed-form minimax three-impulse shaper for the
/// undamped band [ω_L, ω_U] (ζ does not enter, as in the paper): centre
/// ω_c = (ω_L + ω_U)/2, times (0, π/ω_c, 2π/ω_c), amplitudes (A0, 1−2A0, A0)
/// with A0 = 1/(3 − cos(π ω_L/ω_c)). Derivation: undamped, V(ω) =
/// |1 − 2A0(1 − cos ωT)| is linear in x = cos ωT ∈ [−1, cos(πω_L/ω_c)] over the
/// band; the Chebyshev (equiripple) choice makes the values at x = −1 (ω_c)
/// and at the band edges equal and opposite, giving A0 above and the ripple
/// (1 + c)/(3 − c), c = cos(πω_L/ω_c). With c = cos θ and
/// cos 2θ = 2c² − 1 this equals the spec's 2(1 + c)/(5 + 4c − cos 2θ); at the
/// default band θ = 0.7π. @throws std::invalid_argument for a bad mode or band.
dynamics::Shaper minimax(const Mode& mode, const MinimaxBand& band = {});

/// The equiripple level of minimax(mode, band) for an undamped mode, as a
/// fraction: (1 + c)/(3 − c), c = cos(π ω_L/ω_c). 0.1149 at the default band.
double minimax_ripple(const MinimaxBand& band = {});

/// The cascade of `per_mode(m)` over `modes` (coincident impulses merged).
/// @throws std::invalid_argument for an empty list or a bad mode.
dynamics::Shaper cascade_modes(const std::vector<Mode>& modes,
                               const std::function<dynamics::Shaper(const Mode&)>& per_mode);

/// A shaper with the name reports use for it.
struct NamedShaper {
  std::string name;
  dynamics::Shaper shaper;
};

/// The classic trio every comparison uses, for the given modes, in this order:
/// "nonrobust" (ZV per mode), "robust" (ZVD per mode), "minimax" (per mode, over `band`),
/// each cascaded over the modes.
/// @throws std::invalid_argument as the per-mode shapers for an invalid mode.
std::vector<NamedShaper> classic_set(const std::vector<Mode>& modes,
                                     const MinimaxBand& band = {});

}  // namespace gsashape::shaping
