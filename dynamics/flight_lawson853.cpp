#include "dynamics/flight_observer.hpp"
#include "dynamics/lawson853.hpp"

namespace gsashape::dynamics::detail {
namespace {

// The controller's derivative filters as the linear part: v̇_f = N (v − v_f) exactly, and
// ω̇_f = N (η̇ − ω_f), where η̇ stands in for ω = W(η) η̇ (equal at level attitude; the
// difference N (ω − η̇) stays in the explicit part). With `diagonal`, only −N x_f (the
// coupling N v, N ω then stays explicit). No filter dynamics with the controller off.
FilterLinearPart<kStateSize> filter_linear_part(const ControllerParams& ctrl, bool diagonal) {
  FilterLinearPart<kStateSize> lin;
  if (!ctrl.enabled) return lin;
  lin.rate = ctrl.derivative_filter;
  for (int i = 0; i < 3; ++i) {
    lin.dst[lin.count] = kStateVelocityFilter + i;
    lin.src[lin.count++] = diagonal ? -1 : kStateQd + kX + i;
    lin.dst[lin.count] = kStateRateFilter + i;
    lin.src[lin.count++] = diagonal ? -1 : kStateQd + kPhi + i;
  }
  return lin;
}

// Lawson853 that takes its linear part from the controller of the piece it integrates.
class FlightLawson853 : public Lawson853<kStateSize> {
 public:
  explicit FlightLawson853(const IntegratorOptions& options)
      : Lawson853(options), diagonal_(options.method == IntegrationMethod::kLawson853Diagonal) {}
  template <class Obs>
  IntegrationStatus integrate(const ClosedLoop& sys, double t0, double t1, State& y, Obs&& obs) {
    set_linear_part(filter_linear_part(sys.ctrl, diagonal_));
    return Lawson853::integrate(sys, t0, t1, y, obs);
  }

 private:
  bool diagonal_;
};

}  // namespace

FlightResult fly_lawson853(const PlantParams& plant, const ControllerParams& ctrl,
                           const Reference& reference, const FlightOptions& options,
                           const std::vector<double>& breaks, double t_residual) {
  return fly<FlightLawson853>(plant, ctrl, reference, options, breaks, t_residual);
}

}  // namespace gsashape::dynamics::detail
