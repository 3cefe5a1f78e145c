#include "shaping/analysis.hpp"

#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dynamics/format.hpp"

namespace gsashape::shaping {
namespace {

using dynamics::detail::fmt;

void check_mode(double f, double z) {
  if (!std::isfinite(f) || !(f > 0.0)) {
    throw std::invalid_argument("frequency_hz = " + fmt(f) +
                                ": expected a finite frequency > 0 Hz");
  }
  if (!std::isfinite(z) || !(z >= 0.0 && z < 1.0)) {
    throw std::invalid_argument("damping_ratio = " + fmt(z) +
                                ": expected a damping ratio in [0, 1)");
  }
}

// Unchecked V [%]; exponents taken relative to T_N so nothing overflows.
double vibration(const dynamics::Shaper& s, double f, double z) {
  const double wd = 2.0 * std::numbers::pi * f;
  const double sigma = z * wd / std::sqrt(1.0 - z * z);  // ζ ω_n
  const double tn = s.duration();
  double c = 0.0, sn = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double w = s.amplitudes()[i] * std::exp(sigma * (s.times()[i] - tn));
    c += w * std::cos(wd * s.times()[i]);
    sn += w * std::sin(wd * s.times()[i]);
  }
  return 100.0 * std::hypot(c, sn);
}

}  // namespace

double residual_vibration(const dynamics::Shaper& shaper, double frequency_hz,
                          double damping_ratio) {
  check_mode(frequency_hz, damping_ratio);
  return vibration(shaper, frequency_hz, damping_ratio);
}

std::vector<SensitivityPoint> sensitivity_curve(const dynamics::Shaper& shaper, double f_lo,
                                                double f_hi, int points, double damping_ratio) {
  check_mode(f_lo, damping_ratio);
  if (!std::isfinite(f_hi) || !(f_hi > f_lo)) {
    throw std::invalid_argument("f_hi = " + fmt(f_hi) +
                                ": expected a finite frequency > f_lo = " + fmt(f_lo));
  }
  if (points < 2) {
    throw std::invalid_argument("points = " + std::to_string(points) + ": expected >= 2");
  }
  std::vector<SensitivityPoint> curve(points);
  for (int i = 0; i < points; ++i) {
    const double f = f_lo + (f_hi - f_lo) * i / (points - 1);
    curve[i] = {f, vibration(shaper, f, damping_ratio)};
  }
  return curve;
}

InsensitivityBand insensitivity(const dynamics::Shaper& shaper, double f_design,
                                double damping_ratio, const InsensitivityOptions& options) {
  check_mode(f_design, damping_ratio);
  if (!std::isfinite(options.tolerance) || !(options.tolerance > 0.0)) {
    throw std::invalid_argument("tolerance = " + fmt(options.tolerance) +
                                ": expected a vibration > 0 %");
  }
  if (!std::isfinite(options.scan_step) || !(options.scan_step > 0.0 && options.scan_step < 1.0)) {
    throw std::invalid_argument("scan_step = " + fmt(options.scan_step) +
                                ": expected a fraction in (0, 1)");
  }
  if (!std::isfinite(options.max_ratio) || !(options.max_ratio > 1.0)) {
    throw std::invalid_argument("max_ratio = " + fmt(options.max_ratio) + ": expected > 1");
  }
  const double tol = options.tolerance;
  const auto excess = [&](double f) { return vibration(shaper, f, damping_ratio) - tol; };
  InsensitivityBand band;
  if (excess(f_design) > 0.0) return band;
  band.meets_tolerance = true;

  const auto refine = [&](double inside, double outside) {
    std::uintmax_t iterations = 200;
    const auto r = boost::math::tools::toms748_solve(
        excess, std::min(inside, outside), std::max(inside, outside),
        boost::math::tools::eps_tolerance<double>(44), iterations);
    return 0.5 * (r.first + r.second);
  };
  const double h = options.scan_step * f_design;
  // Downward: V → 100% as f → 0, so a crossing exists above 0.
  double inside = f_design;
  for (int k = 1;; ++k) {
    const double f = std::max(f_design - k * h, 0.5 * inside);
    if (excess(f) > 0.0 || f < 1e-12 * f_design) {
      band.f_low = refine(inside, f);
      break;
    }
    inside = f;
  }
  inside = f_design;
  const double f_max = options.max_ratio * f_design;
  for (int k = 1;; ++k) {
    const double f = f_design + k * h;
    if (f > f_max) {
      throw std::invalid_argument("insensitivity: V stays below " + fmt(tol) + " % up to " +
                                  fmt(f_max) + " Hz: expected a bounded band");
    }
    if (excess(f) > 0.0) {
      band.f_high = refine(inside, f);
      break;
    }
    inside = f;
  }
  band.width = (band.f_high - band.f_low) / f_design;
  return band;
}

}  // namespace gsashape::shaping
