#include "shaping/classic.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dynamics/format.hpp"
#include "shaping/cascade.hpp"

namespace gsashape::shaping {
namespace {

using dynamics::detail::fmt;

}  // namespace

void Mode::validate() const {
  if (!std::isfinite(frequency_hz) || !(frequency_hz > 0.0)) {
    throw std::invalid_argument("mode frequency_hz = " + fmt(frequency_hz) +
                                ": expected a finite frequency > 0 Hz");
  }
  if (!std::isfinite(damping_ratio) || !(damping_ratio >= 0.0 && damping_ratio < 1.0)) {
    throw std::invalid_argument("mode damping_ratio = " + fmt(damping_ratio) +
                                ": expected a damping ratio in [0, 1)");
  }
}

double Mode::damped_angular_frequency() const { return 2.0 * std::numbers::pi * frequency_hz; }

double Mode::natural_angular_frequency() const {
  return damped_angular_frequency() / std::sqrt(1.0 - damping_ratio * damping_ratio);
}

double half_period_decay_ratio(const Mode& mode) {
  mode.validate();
  const double z = mode.damping_ratio;
  return std::exp(z * std::numbers::pi / std::sqrt(1.0 - z * z));
}

dynamics::Shaper zv(const Mode& mode) { return zv_power(mode, 1); }

dynamics::Shaper zv_power(const Mode& mode, int n) {
  if (n < 1) {
    throw std::invalid_argument("ZV power n = " + std::to_string(n) + ": expected n >= 1");
  }
  const double k = half_period_decay_ratio(mode);
  const double half_period = 1.0 / (2.0 * mode.frequency_hz);
  std::vector<double> t(n + 1), a(n + 1);
  double binom = 1.0;  // C(n, i), exact in double for any n of interest
  const double norm = std::pow(1.0 + k, n);
  for (int i = 0; i <= n; ++i) {
    t[i] = i * half_period;
    a[i] = binom * std::pow(k, n - i) / norm;
    binom = binom * (n - i) / (i + 1);
  }
  return dynamics::Shaper(std::move(t), std::move(a));
}

dynamics::Shaper ei(const Mode& mode, double v_tol) {
  mode.validate();
  if (!std::isfinite(v_tol) || !(v_tol > 0.0 && v_tol <= 0.25)) {
    throw std::invalid_argument("EI v_tol = " + fmt(v_tol) +
                                ": expected a tolerable vibration fraction in (0, 0.25]");
  }
  const double z = mode.damping_ratio, v = v_tol;
  if (z > 0.3) {
    throw std::invalid_argument("mode damping_ratio = " + fmt(z) +
                                ": expected <= 0.3 for the EI curve fit");
  }
  const double a1 =
      (0.24968 + 0.24961 * v) + ((0.80008 + 1.23328 * v) + (0.49599 + 3.17316 * v) * z) * z;
  const double a3 =
      (0.25149 + 0.21474 * v) + ((-0.83249 + 1.41498 * v) + (0.85181 - 4.90094 * v) * z) * z;
  const double a2 = 1.0 - a1 - a3;
  const double t2 =
      0.4999 + (((0.46159 + 8.57843 * v) * v) +
                (((4.26169 - 108.644 * v) * v) + ((1.75601 + 336.989 * v) * v) * z) * z) *
                   z;
  const double period = 1.0 / mode.frequency_hz;
  return dynamics::Shaper({0.0, t2 * period, period}, {a1, a2, a3});
}

void MinimaxBand::validate() const {
  if (!std::isfinite(lower_ratio) || !(lower_ratio > 0.0)) {
    throw std::invalid_argument("minimax lower_ratio = " + fmt(lower_ratio) +
                                ": expected a finite ratio omega_L/omega_d > 0");
  }
  if (!std::isfinite(upper_ratio) || !(upper_ratio > lower_ratio)) {
    throw std::invalid_argument("minimax upper_ratio = " + fmt(upper_ratio) +
                                ": expected a finite ratio > lower_ratio = " + fmt(lower_ratio));
  }
}

namespace {
// cos(π ω_L/ω_c) with ω_c the band centre.
double edge_cosine(const MinimaxBand& band) {
  band.validate();
  const double centre = 0.5 * (band.lower_ratio + band.upper_ratio);
  return std::cos(std::numbers::pi * band.lower_ratio / centre);
}
}  // namespace

dynamics::Shaper minimax(const Mode& mode, const MinimaxBand& band) {
  mode.validate();
  const double c = edge_cosine(band);
  const double a0 = 1.0 / (3.0 - c);
  const double centre =
      0.5 * (band.lower_ratio + band.upper_ratio) * mode.damped_angular_frequency();
  const double t1 = std::numbers::pi / centre;
  return dynamics::Shaper({0.0, t1, 2.0 * t1}, {a0, 1.0 - 2.0 * a0, a0});
}

double minimax_ripple(const MinimaxBand& band) {
  const double c = edge_cosine(band);
  return (1.0 + c) / (3.0 - c);
}

dynamics::Shaper cascade_modes(const std::vector<Mode>& modes,
                               const std::function<dynamics::Shaper(const Mode&)>& per_mode) {
  if (modes.empty()) throw std::invalid_argument("modes = []: expected at least one mode");
  std::vector<dynamics::Shaper> parts;
  parts.reserve(modes.size());
  for (const Mode& m : modes) parts.push_back(per_mode(m));
  return cascade(parts);
}

std::vector<NamedShaper> classic_set(const std::vector<Mode>& modes, const MinimaxBand& band) {
  return {{"nonrobust", cascade_modes(modes, zv)},
          {"robust", cascade_modes(modes, zvd)},
          {"minimax", cascade_modes(modes, [&band](const Mode& m) { return minimax(m, band); })}};
}

}  // namespace gsashape::shaping
