#include "shaping/identify.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "dynamics/flight.hpp"
#include "test_support.hpp"

using namespace gsashape::shaping;
using gsashape::test::kEps;

namespace {

constexpr double kPi = std::numbers::pi;

// A free decay sampled like a flight trace: x(t) = a e^{−ζω_n t} sin(ω_d t + φ) + offset.
std::vector<double> damped_sinusoid(double f, double zeta, double dt, double duration,
                                    double offset = 0.0, double phase = 0.3) {
  const double wd = 2 * kPi * f, sigma = zeta * wd / std::sqrt(1 - zeta * zeta);
  std::vector<double> x;
  for (int i = 0; i * dt <= duration; ++i) {
    const double t = i * dt;
    x.push_back(7.0 * std::exp(-sigma * t) * std::sin(wd * t + phase) + offset);
  }
  return x;
}

// Issue #4's acceptance: f within 0.1 %, ζ within 2 % (relative).
constexpr double kFrequencyTol = 1e-3;
constexpr double kDampingTol = 2e-2;

}  // namespace

TEST_CASE("amplitude spectrum of a bin-centred sinusoid shows its amplitude", "[identify]") {
  // 256 samples, 8 cycles exactly: bin 8 (×1 padding), amplitude 3 with either window.
  const double dt = 0.01;
  std::vector<double> x(256);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 3.0 * std::cos(2 * kPi * 8 * i / 256.0);
  const Spectrum s = amplitude_spectrum(x, dt, {Window::kRectangular, 1});
  REQUIRE(s.amplitude.size() == 129);
  CHECK_NEAR(s.frequency_hz[8], 8 / (256 * dt), 4 * kEps * 8 / (256 * dt));
  // Detrending removes the cosine's projection on the straight line, of relative size
  // O(1/N); otherwise FFT rounding is O(eps log2 N).
  constexpr double kDetrend = 3.0 * 2.0 / 256;
  CHECK_NEAR(s.amplitude[8], 3.0, kDetrend);
  CHECK_NEAR(s.amplitude[9], 0.0, kDetrend);
  CHECK(s.amplitude[8] > 100 * s.amplitude[20]);
  // Hann: the window of length N with sin²(πn/(N−1)) is not exactly periodic in N, so the
  // bin holds the amplitude to O(1/N).
  const Spectrum h = amplitude_spectrum(x, dt, {Window::kHann, 1});
  CHECK_NEAR(h.amplitude[8], 3.0, 3.0 * 2.0 / 256);
  // Zero padding refines the grid: 8× gives 8× as many bins.
  CHECK(amplitude_spectrum(x, dt, {Window::kHann, 8}).amplitude.size() == 1025);
}

TEST_CASE("synthetic damped sinusoid: f within 0.1 %, zeta within 2 %", "[identify]") {
  // The paper's two modes, sampled at 100 Hz over 10 s (the length of a flight's free swing).
  for (const Mode truth : {Mode{0.56294, 0.033}, Mode{0.49667, 0.0711}, Mode{1.2, 0.01}}) {
    const std::vector<double> x =
        damped_sinusoid(truth.frequency_hz, truth.damping_ratio, 0.01, 10.0, 0.4);
    // Hann window, either interpolation, any padding. (A rectangular window is biased by
    // ~0.3-0.7 % on a decaying record: its leakage is skewed by the decay.)
    for (const auto interp :
         {PeakInterpolation::kLogParabolic, PeakInterpolation::kDtftGoldenSection}) {
      for (const int padding : {4, 8, 16}) {
        INFO("f = " << truth.frequency_hz << ", zeta = " << truth.damping_ratio
                    << ", interpolation " << static_cast<int>(interp) << ", padding " << padding);
        IdentifyOptions opt;
        opt.peak.interpolation = interp;
        opt.peak.spectrum.zero_padding = padding;
        const ModeEstimate m = identify_mode(x, 0.01, opt);
        REQUIRE(m.ok);
        CHECK(gsashape::test::near_rel(m.mode.frequency_hz, truth.frequency_hz, kFrequencyTol));
        CHECK(gsashape::test::near_rel(m.mode.damping_ratio, truth.damping_ratio, kDampingTol));
        // Extrema are spaced exactly by the damped half period: a sharper cross-check.
        CHECK(gsashape::test::near_rel(m.decrement.frequency_hz, truth.frequency_hz, 1e-4));
      }
    }
  }
}

TEST_CASE("log decrement ignores noise below its floor and survives a missed extremum",
          "[identify]") {
  std::vector<double> x = damped_sinusoid(0.5, 0.05, 0.01, 12.0);
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (double& v : x) v += noise(rng);
  const DecrementResult r = logarithmic_decrement(x, 0.01, 0.5);
  REQUIRE(r.ok);
  CHECK(gsashape::test::near_rel(r.damping_ratio, 0.05, kDampingTol));
  CHECK(r.extrema >= 10);
  // A flat signal has no oscillation to measure.
  const std::vector<double> flat(100, 1.0);
  CHECK_FALSE(logarithmic_decrement(flat, 0.01, 0.5).ok);
}

TEST_CASE("identification rejects bad samples", "[identify][bad-input]") {
  const std::vector<double> x = damped_sinusoid(0.5, 0.05, 0.01, 5.0);
  CHECK_THROWS_AS(amplitude_spectrum(std::vector<double>(4, 0.0), 0.01), std::invalid_argument);
  CHECK_THROWS_AS(amplitude_spectrum(x, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(amplitude_spectrum(x, 0.01, {Window::kHann, 0}), std::invalid_argument);
  std::vector<double> bad = x;
  bad[3] = std::nan("");
  CHECK_THROWS_AS(amplitude_spectrum(bad, 0.01), std::invalid_argument);
  PeakOptions band;
  band.f_min = 2.0;
  band.f_max = 1.0;
  CHECK_THROWS_AS(spectral_peak_hz(x, 0.01, band), std::invalid_argument);
  CHECK_THROWS_AS(logarithmic_decrement(x, 0.01, -1.0), std::invalid_argument);
}

TEST_CASE("nominal unshaped flight: the modes do not hinge on interpolation or padding",
          "[identify][flight]") {
  namespace dyn = gsashape::dynamics;
  dyn::FlightOptions options;
  options.trace_interval = 0.01;  // 100 Hz: ~180 samples per swing period
  const dyn::FlightResult flight = dyn::simulate_flight(dyn::PlantParams{}, dyn::ControllerParams{},
                                                        dyn::Reference::paper_step(), options);
  REQUIRE(flight.status == dyn::IntegrationStatus::kSuccess);
  const SwingModes base = identify_swing_modes(flight.trace);
  REQUIRE(base.alpha.ok);
  REQUIRE(base.beta.ok);
  // Spec §8: both modes near 0.56 Hz with ζ ≈ 0.03 (not the paper's 0.497 Hz β mode).
  for (const ModeEstimate* m : {&base.alpha, &base.beta}) {
    CHECK(m->mode.frequency_hz > 0.54);
    CHECK(m->mode.frequency_hz < 0.59);
    CHECK(m->mode.damping_ratio > 0.02);
    CHECK(m->mode.damping_ratio < 0.04);
  }
  // Interpolation and zero padding change the frequency by less than 1e-4 relative (the
  // two interpolations differ by ~2e-5 on this record); ζ does not depend on them at all.
  constexpr double kInterpolationTol = 1e-4;
  IdentifyOptions golden;
  golden.peak.interpolation = PeakInterpolation::kDtftGoldenSection;
  IdentifyOptions padded;
  padded.peak.spectrum.zero_padding = 32;
  for (const IdentifyOptions& opt : {golden, padded}) {
    const SwingModes other = identify_swing_modes(flight.trace, {}, opt);
    CHECK(gsashape::test::near_rel(other.alpha.mode.frequency_hz, base.alpha.mode.frequency_hz,
                                   kInterpolationTol));
    CHECK(gsashape::test::near_rel(other.beta.mode.frequency_hz, base.beta.mode.frequency_hz,
                                   kInterpolationTol));
    CHECK(other.alpha.mode.damping_ratio == base.alpha.mode.damping_ratio);
  }
  // A later time window (3 s instead of 2 s) moves f by < 2 % and ζ by < 5 %: the flight is
  // not a pure free decay (the z loop is still settling), which bounds what any window can
  // claim. The extrema spacing agrees with the spectral peak to the same 2 %.
  constexpr double kTimeWindowFrequencyTol = 2e-2, kTimeWindowDampingTol = 5e-2;
  const SwingModes later = identify_swing_modes(flight.trace, {3.0, 15.0});
  for (const auto& [a, b] :
       {std::pair{&later.alpha, &base.alpha}, std::pair{&later.beta, &base.beta}}) {
    CHECK(gsashape::test::near_rel(a->mode.frequency_hz, b->mode.frequency_hz,
                                   kTimeWindowFrequencyTol));
    CHECK(gsashape::test::near_rel(a->mode.damping_ratio, b->mode.damping_ratio,
                                   kTimeWindowDampingTol));
    CHECK(gsashape::test::near_rel(b->decrement.frequency_hz, b->mode.frequency_hz,
                                   kTimeWindowFrequencyTol));
  }
}
