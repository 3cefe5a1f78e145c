#include "dynamics/flight_observer.hpp"
#include "dynamics/vern98.hpp"

namespace gsashape::dynamics::detail {

FlightResult fly_vern98(const PlantParams& plant, const ControllerParams& ctrl,
                        const Reference& reference, const FlightOptions& options,
                        const std::vector<double>& breaks, double t_residual) {
  return fly<Vern98<kStateSize>>(plant, ctrl, reference, options, breaks, t_residual);
}

}  // namespace gsashape::dynamics::detail
