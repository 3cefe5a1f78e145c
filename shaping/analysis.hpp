#pragma once
// How much residual vibration an impulse sequence leaves in a second-order
// mode, and over which band of frequencies it stays below a tolerance.
#include <vector>

#include "dynamics/shaper.hpp"

namespace gsashape::shaping {

/// Residual vibration [%] of the mode with damped frequency `frequency_hz`
/// (f > 0) and damping ratio ζ ∈ [0, 1) after the shaper's last impulse,
/// relative to a single unit impulse (the unshaped command):
///   V = e^{−ζω_n T_N} √(C² + S²),
///   C = Σ A_i e^{ζω_n T_i} cos(ω_d T_i),  S = Σ A_i e^{ζω_n T_i} sin(ω_d T_i),
/// ω_d = 2πf, ω_n = ω_d/√(1−ζ²); 100 × V is returned.
/// @throws std::invalid_argument for f ≤ 0 or ζ outside [0, 1).
double residual_vibration(const dynamics::Shaper& shaper, double frequency_hz,
                          double damping_ratio);

/// One point of a sensitivity curve.
struct SensitivityPoint {
  double frequency_hz;  ///< [Hz]
  double vibration;     ///< residual vibration [%]
};

/// V(f) at `points` frequencies evenly spaced over [f_lo, f_hi] (both ends
/// included). @throws std::invalid_argument unless 0 < f_lo < f_hi and points ≥ 2.
std::vector<SensitivityPoint> sensitivity_curve(const dynamics::Shaper& shaper, double f_lo,
                                                double f_hi, int points, double damping_ratio);

/// The band around a design frequency where V ≤ tolerance.
struct InsensitivityBand {
  bool meets_tolerance = false;  ///< V(f_design) ≤ tolerance; otherwise width is 0
  double f_low = 0.0;            ///< [Hz] lower edge, V(f_low) = tolerance
  double f_high = 0.0;           ///< [Hz] upper edge
  double width = 0.0;            ///< (f_high − f_low) / f_design, dimensionless
};

struct InsensitivityOptions {
  double tolerance = 5.0;  ///< [%] tolerable residual vibration
  /// Outward scan step as a fraction of f_design: a band edge is bracketed by
  /// the first scan step where V exceeds the tolerance, then refined by
  /// TOMS 748 to ~1e-13 relative. Excursions above the tolerance narrower
  /// than the step can be missed.
  double scan_step = 1e-3;
  double max_ratio = 10.0;  ///< scan up to max_ratio × f_design
};

/// The connected band of frequencies containing `f_design` [Hz] on which
/// V(f, ζ) ≤ tolerance, normalised by f_design. V → 100% as f → 0, so the
/// lower edge always exists.
/// @throws std::invalid_argument for bad arguments or if V stays below the
///         tolerance up to max_ratio × f_design.
InsensitivityBand insensitivity(const dynamics::Shaper& shaper, double f_design,
                                double damping_ratio, const InsensitivityOptions& options = {});

}  // namespace gsashape::shaping
