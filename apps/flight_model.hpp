#pragma once
// The flight as a model of the uncertain inputs x = (mass [kg], length [m]):
// outputs (R_alpha, R_beta) [deg]. A failed flight throws, which the batch
// evaluator records as that sample's failure.
#include "apps/flight_setup.hpp"
#include "shaping/design_estimator.hpp"
#include "uq/batch.hpp"

namespace gsashape::app {

/// The setup's own shaper and mission, flown at x = (m, L).
uq::Model flight_model(const FlightSetup& setup);

/// The setup's mission shaped by the shaper given per call, flown at x = (m, L).
shaping::ShapedModel shaped_flight_model(const FlightSetup& setup);

}  // namespace gsashape::app
