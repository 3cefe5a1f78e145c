#include "shaping/identify.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dynamics/format.hpp"

namespace gsashape::shaping {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

using dynamics::detail::fmt;

void check_signal(std::span<const double> x, double dt) {
  if (x.size() < 8) {
    throw std::invalid_argument("signal length = " + std::to_string(x.size()) +
                                ": expected at least 8 samples");
  }
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    throw std::invalid_argument("sample interval = " + fmt(dt) + ": expected a finite dt > 0 s");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw std::invalid_argument("signal[" + std::to_string(i) + "] = " + fmt(x[i]) +
                                  ": expected a finite sample");
    }
  }
}

// x minus its least-squares line a + b n.
std::vector<double> detrended(std::span<const double> x) {
  const double n = static_cast<double>(x.size());
  const double mean_i = 0.5 * (n - 1.0);
  double mean_x = 0.0;
  for (double v : x) mean_x += v;
  mean_x /= n;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double di = static_cast<double>(i) - mean_i;
    sxy += di * (x[i] - mean_x);
    sxx += di * di;
  }
  const double slope = sxy / sxx;
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    y[i] = x[i] - mean_x - slope * (static_cast<double>(i) - mean_i);
  }
  return y;
}

std::vector<double> window_weights(Window window, std::size_t n) {
  std::vector<double> w(n, 1.0);
  if (window == Window::kHann) {
    for (std::size_t i = 0; i < n; ++i) {
      const double s = std::sin(kPi * static_cast<double>(i) / static_cast<double>(n - 1));
      w[i] = s * s;
    }
  }
  return w;
}

// In-place iterative radix-2 FFT (length a power of two), X_k = Σ x_n e^{−2πi kn/N}.
void fft(std::vector<Complex>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * kPi / static_cast<double>(len);
    for (std::size_t i = 0; i < n; i += len) {
      for (std::size_t k = 0; k < len / 2; ++k) {
        // Twiddles computed directly (not by recurrence) to keep rounding at O(eps log N).
        const Complex w = std::polar(1.0, angle * static_cast<double>(k));
        const Complex u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
}

struct Windowed {
  std::vector<double> wx;  // w_n x_n (detrended)
  double gain;             // Σ w_n
};

Windowed prepare(std::span<const double> signal, Window window) {
  const std::vector<double> y = detrended(signal);
  const std::vector<double> w = window_weights(window, y.size());
  Windowed out{std::vector<double>(y.size()), 0.0};
  for (std::size_t i = 0; i < y.size(); ++i) {
    out.wx[i] = w[i] * y[i];
    out.gain += w[i];
  }
  return out;
}

// |Σ w_n x_n e^{−2πi f n dt}| (the windowed DTFT), f in Hz.
double dtft_magnitude(const std::vector<double>& wx, double dt, double f) {
  Complex sum = 0.0;
  const double step = -2.0 * kPi * f * dt;
  for (std::size_t i = 0; i < wx.size(); ++i)
    sum += wx[i] * std::polar(1.0, step * static_cast<double>(i));
  return std::abs(sum);
}

}  // namespace

void SpectrumOptions::validate() const {
  if (zero_padding < 1 || zero_padding > 64) {
    throw std::invalid_argument("zero_padding = " + std::to_string(zero_padding) +
                                ": expected an integer in [1, 64]");
  }
}

Spectrum amplitude_spectrum(std::span<const double> signal, double dt,
                            const SpectrumOptions& options) {
  check_signal(signal, dt);
  options.validate();
  const Windowed in = prepare(signal, options.window);
  std::size_t n = 1;
  while (n < static_cast<std::size_t>(options.zero_padding) * signal.size()) n <<= 1;
  std::vector<Complex> a(n, 0.0);
  for (std::size_t i = 0; i < in.wx.size(); ++i) a[i] = in.wx[i];
  fft(a);
  Spectrum s;
  const std::size_t half = n / 2;
  s.frequency_hz.resize(half + 1);
  s.amplitude.resize(half + 1);
  for (std::size_t k = 0; k <= half; ++k) {
    s.frequency_hz[k] = static_cast<double>(k) / (static_cast<double>(n) * dt);
    const double scale = (k == 0 || k == half) ? 1.0 : 2.0;
    s.amplitude[k] = scale * std::abs(a[k]) / in.gain;
  }
  return s;
}

double spectral_peak_hz(std::span<const double> signal, double dt, const PeakOptions& options) {
  const Spectrum s = amplitude_spectrum(signal, dt, options.spectrum);
  if (!(options.f_max > options.f_min) || std::isnan(options.f_min)) {
    throw std::invalid_argument("peak band f_max = " + fmt(options.f_max) +
                                ": expected > f_min = " + fmt(options.f_min));
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k + 1 < s.amplitude.size(); ++k) {
    const double f = s.frequency_hz[k];
    if (f < options.f_min || f > options.f_max) continue;
    if (best == 0 || s.amplitude[k] > s.amplitude[best]) best = k;
  }
  if (best == 0) {
    throw std::invalid_argument("peak band [" + fmt(options.f_min) + ", " + fmt(options.f_max) +
                                "] Hz: expected at least one spectral bin inside (0, Nyquist)");
  }
  const double df = s.frequency_hz[1];
  if (options.interpolation == PeakInterpolation::kLogParabolic) {
    const double a = std::log(s.amplitude[best - 1]), b = std::log(s.amplitude[best]),
                 c = std::log(s.amplitude[best + 1]);
    const double denom = a - 2.0 * b + c;
    const double p = denom < 0.0 ? 0.5 * (a - c) / denom : 0.0;
    return (static_cast<double>(best) + p) * df;
  }
  // Golden section on the DTFT magnitude between the neighbouring bins: the highest bin
  // of a padded spectrum lies within the main lobe, where the magnitude is unimodal.
  const Windowed in = prepare(signal, options.spectrum.window);
  const double invphi = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = s.frequency_hz[best - 1], hi = s.frequency_hz[best + 1];
  double x1 = hi - invphi * (hi - lo), x2 = lo + invphi * (hi - lo);
  double m1 = dtft_magnitude(in.wx, dt, x1), m2 = dtft_magnitude(in.wx, dt, x2);
  while (hi - lo > 1e-10 * s.frequency_hz[best]) {
    if (m1 > m2) {
      hi = x2;
      x2 = x1;
      m2 = m1;
      x1 = hi - invphi * (hi - lo);
      m1 = dtft_magnitude(in.wx, dt, x1);
    } else {
      lo = x1;
      x1 = x2;
      m1 = m2;
      x2 = lo + invphi * (hi - lo);
      m2 = dtft_magnitude(in.wx, dt, x2);
    }
  }
  return 0.5 * (lo + hi);
}

DecrementResult logarithmic_decrement(std::span<const double> signal, double dt,
                                      double frequency_hz, const DecrementOptions& options) {
  check_signal(signal, dt);
  if (!std::isfinite(frequency_hz) || !(frequency_hz > 0.0)) {
    throw std::invalid_argument("frequency_hz = " + fmt(frequency_hz) +
                                ": expected a finite frequency > 0 Hz");
  }
  if (!(options.min_relative_amplitude >= 0.0 && options.min_relative_amplitude < 1.0)) {
    throw std::invalid_argument("min_relative_amplitude = " + fmt(options.min_relative_amplitude) +
                                ": expected a fraction in [0, 1)");
  }
  // Extrema of the raw signal, alternating maximum and minimum. No detrending here: the
  // line fitted to a decaying oscillation is itself biased, and peak-to-peak amplitudes
  // cancel a constant offset exactly (and a slow drift to first order) anyway.
  struct Extremum {
    double t, value;
    bool is_max;
  };
  std::vector<Extremum> kept;
  const double min_gap = 0.25 / frequency_hz;  // half of a half period
  for (std::size_t i = 1; i + 1 < signal.size(); ++i) {
    const double a = signal[i - 1], b = signal[i], c = signal[i + 1];
    const bool is_max = b >= a && b > c;
    const bool is_min = b <= a && b < c;
    if (!is_max && !is_min) continue;
    // Parabola through three samples: vertex offset p ∈ [−½, ½] samples.
    const double denom = a - 2.0 * b + c;
    const double p = denom != 0.0 ? 0.5 * (a - c) / denom : 0.0;
    const Extremum e{(static_cast<double>(i) + p) * dt, b - 0.25 * (a - c) * p, is_max};
    if (!kept.empty()) {
      Extremum& last = kept.back();
      if (last.is_max == e.is_max) {
        // Two of a kind in a row: a wiggle; keep the more extreme one.
        if (e.is_max ? e.value > last.value : e.value < last.value) last = e;
        continue;
      }
      if (e.t - last.t < min_gap) continue;  // a wiggle within a half period
    }
    kept.push_back(e);
  }
  // Half-cycle peak-to-peak amplitudes d_j = |x_j − x_{j+1}| = a_j (1 + e^{−δ/2}) for a
  // damped oscillation: a geometric sequence with ratio e^{−δ/2}, offset-free.
  struct Swing {
    double t, amplitude;
  };
  std::vector<Swing> swings;
  for (std::size_t j = 0; j + 1 < kept.size(); ++j) {
    swings.push_back(
        {0.5 * (kept[j].t + kept[j + 1].t), std::abs(kept[j].value - kept[j + 1].value)});
  }
  double largest = 0.0;
  for (const Swing& e : swings) largest = std::max(largest, e.amplitude);
  std::vector<Swing> used;
  for (const Swing& e : swings) {
    if (e.amplitude > 0.0 && e.amplitude >= options.min_relative_amplitude * largest) {
      used.push_back(e);
    }
  }
  DecrementResult r;
  r.extrema = static_cast<int>(used.size());
  if (used.size() < 3) {
    r.message = "found " + std::to_string(used.size()) +
                " half-cycle swings above the noise floor: expected at least 3";
    return r;
  }
  // Half-period index from the time since the first swing (robust to a dropped one).
  const double half_period = 0.5 / frequency_hz;
  double sj = 0, st = 0, sl = 0, sjj = 0, sjt = 0, sjl = 0;
  const double m = static_cast<double>(used.size());
  for (const Swing& e : used) {
    const double j = std::round((e.t - used.front().t) / half_period);
    const double l = std::log(e.amplitude);
    sj += j;
    st += e.t;
    sl += l;
    sjj += j * j;
    sjt += j * e.t;
    sjl += j * l;
  }
  const double var = sjj - sj * sj / m;
  const double slope_l = (sjl - sj * sl / m) / var;  // ln amplitude per half period
  const double slope_t = (sjt - sj * st / m) / var;  // seconds per half period
  r.log_decrement = -2.0 * slope_l;
  r.damping_ratio =
      r.log_decrement / std::sqrt(4.0 * kPi * kPi + r.log_decrement * r.log_decrement);
  r.frequency_hz = 0.5 / slope_t;
  r.ok = std::isfinite(r.damping_ratio) && r.damping_ratio >= 0.0 && r.damping_ratio < 1.0;
  if (!r.ok) r.message = "log decrement " + fmt(r.log_decrement) + ": the oscillation grows";
  return r;
}

ModeEstimate identify_mode(std::span<const double> signal, double dt,
                           const IdentifyOptions& options) {
  ModeEstimate m;
  m.mode.frequency_hz = spectral_peak_hz(signal, dt, options.peak);
  m.decrement = logarithmic_decrement(signal, dt, m.mode.frequency_hz, options.decrement);
  m.mode.damping_ratio = m.decrement.damping_ratio;
  m.ok = m.decrement.ok;
  m.message = m.decrement.message;
  return m;
}

TraceSegment trace_segment(const dynamics::Trace& trace, const FlightWindow& window) {
  if (trace.size() < 8) {
    throw std::invalid_argument("trace length = " + std::to_string(trace.size()) +
                                ": expected a uniformly sampled trace of at least 8 samples");
  }
  const double dt = trace.t[1] - trace.t[0];
  for (std::size_t i = 1; i < trace.size(); ++i) {
    if (std::abs(trace.t[i] - trace.t[i - 1] - dt) > 1e-9 * std::max(1.0, trace.t[i])) {
      throw std::invalid_argument("trace.t[" + std::to_string(i) + "] = " + fmt(trace.t[i]) +
                                  ": expected uniform sampling with dt = " + fmt(dt));
    }
  }
  if (!(window.t_end > window.t_start) || !std::isfinite(window.t_start)) {
    throw std::invalid_argument("window t_end = " + fmt(window.t_end) +
                                ": expected > t_start = " + fmt(window.t_start));
  }
  const auto first = std::lower_bound(trace.t.begin(), trace.t.end(), window.t_start - 1e-12);
  const auto last = std::upper_bound(trace.t.begin(), trace.t.end(), window.t_end + 1e-12);
  const std::size_t i0 = static_cast<std::size_t>(first - trace.t.begin());
  const std::size_t i1 = static_cast<std::size_t>(last - trace.t.begin());
  if (i1 < i0 + 8) {
    throw std::invalid_argument("window [" + fmt(window.t_start) + ", " + fmt(window.t_end) +
                                "] s: expected at least 8 trace samples inside");
  }
  return {dt, trace.t[i0], trace.t[i1 - 1],
          std::span<const double>(trace.alpha_deg.data() + i0, i1 - i0),
          std::span<const double>(trace.beta_deg.data() + i0, i1 - i0)};
}

SwingModes identify_swing_modes(const dynamics::Trace& trace, const FlightWindow& window,
                                const IdentifyOptions& options) {
  const TraceSegment seg = trace_segment(trace, window);
  return {identify_mode(seg.alpha_deg, seg.dt, options),
          identify_mode(seg.beta_deg, seg.dt, options)};
}

FlightIdentification identify_flight(const dynamics::PlantParams& plant,
                                     const dynamics::ControllerParams& controller,
                                     const dynamics::Reference& reference,
                                     dynamics::FlightOptions options, const FlightWindow& window,
                                     const IdentifyOptions& identify) {
  if (options.trace_interval == 0.0) options.trace_interval = 0.01;
  FlightIdentification out;
  out.flight = dynamics::simulate_flight(plant, controller, reference, options);
  if (out.flight.status != dynamics::IntegrationStatus::kSuccess) {
    out.modes.alpha.message = out.modes.beta.message = "flight failed: " + out.flight.message;
    return out;
  }
  const TraceSegment seg = trace_segment(out.flight.trace, window);
  out.used = {seg.t_start, seg.t_end};
  out.modes = {identify_mode(seg.alpha_deg, seg.dt, identify),
               identify_mode(seg.beta_deg, seg.dt, identify)};
  return out;
}

ScenarioModes identify_scenario_modes(dynamics::FlightScenario scenario) {
  // 10 ms resolves the ~0.5 Hz swing with ~200 samples per period, far more
  // than the spectrum and the logarithmic decrement need.
  constexpr double kIdentificationInterval = 0.01;  // [s]
  scenario.shaper = {};
  scenario.options.trace_interval = kIdentificationInterval;
  const auto id = identify_flight(scenario.plant, scenario.controller, scenario.reference(),
                                  scenario.options);
  ScenarioModes out;
  if (id.flight.status != dynamics::IntegrationStatus::kSuccess) {
    out.message = "identification flight: " + id.flight.message;
    return out;
  }
  for (const auto* e : {&id.modes.alpha, &id.modes.beta}) {
    if (!e->ok) {
      out.message = "identification failed: " + e->message;
      out.modes.clear();
      return out;
    }
    out.modes.push_back(e->mode);
  }
  return out;
}

}  // namespace gsashape::shaping
