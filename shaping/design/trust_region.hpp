#pragma once
// The multi-fidelity trust-region shaper optimiser (the default design
// algorithm). Two models of the node outputs Y (rows = design points,
// columns = outputs) as functions of the box parameters x:
//   full:  flights of the shaped mission at the estimator's design points;
//   cheap: the linearised superposition model (superposition.hpp), microseconds.
// Statistics are the estimator's from_outputs(Y), so both models give the
// same kind of objective and constraints.
//
// 1. Multi-start: every start is flown (full), the cheap model is corrected
//    to the full one there (Y_cheap + (Y_full - Y_cheap)(x_start)) and
//    minimised over the whole box with SLSQP on exact gradients; each result
//    is flown. The best of starts and results (feasible first) is the first
//    centre. Every start's course is reported.
// 2. Trust region from that centre: the node Jacobian dY/dx is taken by
//    forward differences of full flights (n shapers in one batch), the cheap
//    model is corrected to first order there (value and Jacobian), and its
//    minimum within the radius is the trial point (one estimate); the step is
//    accepted on the ratio of actual to predicted decrease of the exact
//    L1-penalty merit f + mu * sum of violations, and the radius grows or
//    shrinks. Between Jacobians the correction's Jacobian follows Broyden's
//    rank-one update from every trial, so most iterations cost one estimate;
//    a fresh Jacobian comes every few steps, or when the updated model stalls.
// 3. At every Jacobian it stops converged when the KKT residual (projected on
//    the box and the active constraints, multipliers by non-negative least
//    squares; the least convex combination of the residuals at the centres
//    within a hundredth of the box, since the objective has kinks) is below
//    kkt_tolerance (1 + |f|) and the constraints hold; otherwise it stops,
//    not converged, when a whole cycle gains less than stall_tolerance, the
//    radius falls below min_radius at an exact Jacobian, or the budget ends.
// Gradients of the statistics with respect to Y are exact for the cheap
// steps up to rounding: from_outputs is differentiated along each column of
// dY/dx by central differences, which are exact for the mean (linear in Y)
// and the variances (quadratic), and O(h^2) for their ratios.
#include "shaping/design/estimator.hpp"
#include "shaping/design/optimizer.hpp"
#include "shaping/design/superposition.hpp"

namespace gsashape::design {

/// @throws std::invalid_argument for an invalid problem or options, or if
/// the cheap model's points differ from the estimator's design points.
DesignResult optimize_trust_region(const DesignProblem& problem, const NodeEstimator& estimator,
                                   const SuperpositionModel& cheap,
                                   const OptimizerOptions& options);

}  // namespace gsashape::design
