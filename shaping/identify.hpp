#pragma once
// Identification of a lightly damped mode from a sampled signal (spec §5):
// the frequency from the peak of the single-sided amplitude spectrum, the
// damping ratio from the logarithmic decrement of successive extrema.
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "dynamics/flight.hpp"
#include "dynamics/scenario.hpp"
#include "shaping/classic.hpp"

namespace gsashape::shaping {

enum class Window {
  kRectangular,
  kHann,  ///< w_n = sin²(π n/(N−1)): sidelobes −31 dB, so a slow drift does not mask the peak
};

/// How the spectral peak is located between FFT bins.
enum class PeakInterpolation {
  /// Parabola through the log magnitudes of the highest bin and its two
  /// neighbours (exact for a Gaussian lobe; bias ≪ 1e-3 bin for a Hann lobe
  /// sampled 8× finer than 1/(N Δt)).
  kLogParabolic,
  /// Golden-section maximisation of the windowed DTFT magnitude between the
  /// neighbouring bins: independent of zero padding, to 1e-10 relative.
  kDtftGoldenSection,
};

struct SpectrumOptions {
  Window window = Window::kHann;
  /// The FFT length is the smallest power of two ≥ zero_padding × N: finer
  /// bins for the interpolation (the resolution itself stays 1/(N Δt)).
  int zero_padding = 8;
  /// @throws std::invalid_argument unless zero_padding is in [1, 64].
  void validate() const;
};

/// Single-sided amplitude spectrum: frequency [Hz] and amplitude [signal
/// units], normalised by the window's coherent gain Σ w_n so that a sinusoid
/// of amplitude a centred on a bin shows a (DC and Nyquist are not doubled).
struct Spectrum {
  std::vector<double> frequency_hz;
  std::vector<double> amplitude;
};

/// The spectrum of `signal` (sample interval dt [s]) after removing its
/// least-squares straight line (detrending: mean and drift).
/// @throws std::invalid_argument for fewer than 8 samples, dt ≤ 0 or non-finite samples.
Spectrum amplitude_spectrum(std::span<const double> signal, double dt,
                            const SpectrumOptions& options = {});

struct PeakOptions {
  SpectrumOptions spectrum;
  PeakInterpolation interpolation = PeakInterpolation::kLogParabolic;
  double f_min = 0.0;                                      ///< [Hz] search band
  double f_max = std::numeric_limits<double>::infinity();  ///< [Hz]
};

/// Frequency [Hz] of the largest spectral peak in [f_min, f_max] (DC excluded).
/// @throws std::invalid_argument as amplitude_spectrum, or for an empty band.
double spectral_peak_hz(std::span<const double> signal, double dt, const PeakOptions& options = {});

/// Logarithmic decrement of the extrema of a detrended oscillation.
struct DecrementResult {
  bool ok = false;
  std::string message;         ///< why not ok (too few extrema)
  double log_decrement = 0.0;  ///< δ per full period (least-squares slope, ×2 per half period)
  double damping_ratio = 0.0;  ///< ζ = δ/√(4π² + δ²)
  double frequency_hz = 0.0;   ///< from the spacing of the extrema (half periods)
  int extrema = 0;             ///< number of half-cycle swings used
};

struct DecrementOptions {
  /// Extrema smaller than this fraction of the largest are ignored (noise floor).
  double min_relative_amplitude = 0.02;
};

/// δ from a least-squares fit of ln d_j against the half-period index j, where
/// d_j = |x_j − x_{j+1}| are the swings between successive extrema (maximum to
/// minimum and back): for a damped oscillation d_j ∝ e^{−δ j/2} exactly, and a
/// constant offset cancels. Each extremum is refined by a parabola through
/// three samples. `frequency_hz` (e.g. the spectral peak) sets the
/// expected half period: extrema closer than a quarter period are merged.
/// @throws std::invalid_argument for bad samples, dt or frequency.
DecrementResult logarithmic_decrement(std::span<const double> signal, double dt,
                                      double frequency_hz, const DecrementOptions& options = {});

struct IdentifyOptions {
  PeakOptions peak;
  DecrementOptions decrement;
};

/// A mode identified from one signal.
struct ModeEstimate {
  bool ok = false;
  std::string message;
  Mode mode;                  ///< spectral-peak frequency [Hz], decrement ζ
  DecrementResult decrement;  ///< details, incl. the extrema-spacing frequency
};

/// Spectral peak, then logarithmic decrement.
ModeEstimate identify_mode(std::span<const double> signal, double dt,
                           const IdentifyOptions& options = {});

/// The part of a flight used for identification. For the paper's step the
/// horizontal command transient (the acceleration that excites the swing) is
/// over by t ≈ 2 s, when the UAV first reaches its x-y target; the payload then
/// swings freely while the slower z loop settles. Starting later shortens the
/// record (7 cycles from 2 s to 15 s) and the estimate moves by ~2 % because
/// the z motion modulates the pendulum's effective gravity (docs/results.md).
struct FlightWindow {
  double t_start = 2.0;                                    ///< [s]
  double t_end = std::numeric_limits<double>::infinity();  ///< [s], clamped to the trace
};

struct SwingModes {
  ModeEstimate alpha, beta;
};

/// The samples of a uniformly sampled trace inside a window (views into it).
struct TraceSegment {
  double dt = 0.0;       ///< [s]
  double t_start = 0.0;  ///< time of the first sample used [s]
  double t_end = 0.0;    ///< time of the last sample used [s]
  std::span<const double> alpha_deg, beta_deg;
};

/// @throws std::invalid_argument if the trace is not uniform or the window
///         holds fewer than 8 samples.
TraceSegment trace_segment(const dynamics::Trace& trace, const FlightWindow& window);

/// α and β modes of a flight's uniformly sampled trace over `window`.
/// @throws std::invalid_argument if the trace is not uniform or the window
///         holds fewer than 8 samples.
SwingModes identify_swing_modes(const dynamics::Trace& trace, const FlightWindow& window = {},
                                const IdentifyOptions& options = {});

/// A flight flown for identification and the modes found in it.
struct FlightIdentification {
  dynamics::FlightResult flight;  ///< check flight.status before using `modes`
  SwingModes modes;               ///< empty estimates (ok = false) if the flight failed
  /// The times of the first and last samples used [s] (trace_segment() of
  /// flight.trace with this window gives the samples again).
  FlightWindow used;
};

/// Flies `reference` and identifies α and β over `window`. The trace is
/// sampled every options.trace_interval seconds, 0.01 s (≈180 samples per
/// swing period) if that is 0.
/// @throws std::invalid_argument as simulate_flight and identify_swing_modes.
FlightIdentification identify_flight(const dynamics::PlantParams& plant,
                                     const dynamics::ControllerParams& controller,
                                     const dynamics::Reference& reference,
                                     dynamics::FlightOptions options,
                                     const FlightWindow& window = {},
                                     const IdentifyOptions& identify = {});

/// The swing modes of a scenario's nominal flight, for the classic shapers.
struct ScenarioModes {
  std::vector<Mode> modes;  ///< (alpha, beta) when ok()
  std::string message;      ///< why identification failed; empty on success
  bool ok() const { return message.empty(); }
};

/// Flies the scenario unshaped (its shaper is ignored), recorded every 10 ms,
/// and identifies the alpha and beta modes (spec §5). A failed flight or
/// identification is a message in the result, not an exception.
/// @throws std::invalid_argument as identify_flight for invalid parameters.
ScenarioModes identify_scenario_modes(dynamics::FlightScenario scenario);

}  // namespace gsashape::shaping
