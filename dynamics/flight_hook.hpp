#pragma once
// Internal (detail): the events of simulate_flight's loop, for a flight that carries more
// than its 28 states along the same steps (simulate_flight_sensitivity). Not a user API.
#include "dynamics/flight.hpp"

namespace gsashape::dynamics::detail {

/// Where a swing angle's range attained its min (lo) and max (hi) so far [rad, s].
struct RangeSoFar {
  double lo, hi, t_lo, t_hi;
};

/// Observes one flight of simulate_flight_hooked. Calls come from the flight's thread.
class FlightHook {
 public:
  virtual ~FlightHook() = default;
  /// Before the piece [a, b] between two command discontinuities is integrated, with the
  /// piece's command and the state at a.
  virtual void on_piece(double a, double b, const Reference::AffineCommand& command,
                        const State& x) = 0;
  /// Every right-hand-side evaluation of the integrator, in order (also of rejected steps
  /// and of the dense output): the stage's t [s], state and dx/dt.
  virtual void on_rhs(double t, const State& x, const State& dxdt) = 0;
  /// After every accepted step, once simulate_flight has scanned it: `result`'s extremes
  /// (recorded when options.record_extremes) include the step's, and alpha, beta are the
  /// ranges so far.
  virtual void on_step(const Dop853<kStateSize>::Step& step, const FlightResult& result,
                       const RangeSoFar& alpha, const RangeSoFar& beta) = 0;
};

/// simulate_flight, reporting its events to `hook`. Its result is bit-identical to
/// simulate_flight's for the same arguments (the same code, the same steps).
/// @throws as simulate_flight.
FlightResult simulate_flight_hooked(const PlantParams& plant, const ControllerParams& ctrl,
                                    const Reference& reference, const FlightOptions& options,
                                    FlightHook& hook);

}  // namespace gsashape::dynamics::detail
