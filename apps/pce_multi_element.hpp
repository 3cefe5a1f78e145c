#pragma once
// gsashape pce --method multi-element: the adaptive multi-element PCE of the
// flight outputs (surrogate/adaptive_multi_element.hpp), its statistics and
// its elements.
#include "apps/cli.hpp"
#include "dynamics/scenario.hpp"
#include "uq/distribution.hpp"

namespace gsashape::app {

struct MultiElementRequest {
  uq::JointDistribution inputs;
  dynamics::FlightScenario flight;
  long max_flights = 100;   ///< the adaptation's budget
  double tolerance = 1e-4;  ///< stop when the estimated relative MSE is below
  unsigned degree = 3;      ///< of the first element (children inherit it)
  unsigned threads = 0;
};

/// Runs the adaptation and prints (text or JSON). @throws UsageError for bad
/// settings, ComputationError when flights fail.
int run_multi_element_pce(const Context& ctx, const MultiElementRequest& request);

}  // namespace gsashape::app
