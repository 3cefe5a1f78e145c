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
//    forward differences of full flights (n shapers in one batch), or, with
//    OptimizerOptions::peaks_sensitivity_model, exactly from one flight per node
//    with forward sensitivities (the same cost; the peaks' gradients of 3b and
//    4 then come from the same flights), the cheap
//    model is corrected to first order there (value and Jacobian), and its
//    minimum within the radius is the trial point (one estimate); the step is
//    accepted on the ratio of actual to predicted decrease of the exact
//    L1-penalty merit f + mu * sum of violations, and the radius grows or
//    shrinks. Between Jacobians the correction's Jacobian follows Broyden's
//    rank-one update from every trial, so most iterations cost one estimate;
//    a fresh Jacobian comes every few steps, or when the updated model stalls.
// 3. At every Jacobian it stops converged when the KKT residual (projected on
//    the box and the active constraints, multipliers by non-negative least
//    squares) is below kkt_tolerance (1 + |f|) and the constraints hold. Each
//    range is a max minus a min over the swing's peaks, so the objective has
//    kinks and at a minimum it sits on one; the residual tested is therefore
//    the least one over the Goldstein subdifferential at radius 1e-2 (box
//    units), measured two ways and the smaller taken: (a) convex combinations
//    of the residuals at the centres within that radius (gradient sampling),
//    and (b) with OptimizerOptions::peaks_model, the peaks themselves: every
//    peak that can overtake a node's max (min) within the radius contributes
//    its own forward-difference gradient (one more estimate per Jacobian),
//    and Frank-Wolfe finds the least projected residual of the chain rule over
//    those hulls.
// 4. Peak steps (with a peaks model): after the test, every peak of every
//    node (up to kPeakCandidates per side) is a smooth function of x with a
//    forward-difference gradient, so R = max - min is linearised exactly to
//    first order, kinks included. The linearised merit is minimised within
//    a max-norm radius by a linear programme (GLPK's dual simplex; Madsen's
//    trust-region method for minimax problems) and the step is flown; it is
//    taken on the same ratio test, else the radius shrinks and the programme
//    is solved again without new flights. The programme starts from the
//    extremes' rows and adds a candidate peak's row only when its solution
//    violates it (row generation, warm-started; the optimum is the full
//    programme's), and is bounded by an iteration count, never by time, so
//    a step does not depend on the machine's speed. With
//    OptimizerOptions::curved_steps (the default) a second trial is flown in
//    the same batch: the curved step, the same linearised merit plus d'Md/2
//    with M the cheap model's Hessian of the Lagrangian (central differences
//    of its exact gradients, the multipliers of the last KKT test, eigenvalues
//    floored), rescaled after every trial by the curvature the flights showed
//    along it, minimised in the dual by pairwise Frank-Wolfe (peak_model.hpp)
//    within its own radius. The
//    programme's steps go to a corner of their radius, where the peaks'
//    curvature undoes most of the predicted decrease, so alone they crawl;
//    each trial is judged by its own ratio and the larger accepted decrease
//    is taken. A taken step is followed by a new
//    Jacobian; a failed one hands the centre to the cheap model (2.). Where
//    that also stalls at a kink, a step along the negative of (b)'s residual
//    (four lengths around the radius, one batch) moves the centre, and a new
//    Jacobian follows. Otherwise it stops,
//    not converged, when two cycles (Jacobian to Jacobian) in a row each gain
//    less than stall_tolerance of the merit, the radius falls below
//    min_radius at an exact Jacobian, or the budget ends.
// Gradients of the statistics with respect to Y are exact for the cheap
// steps up to rounding: from_outputs is differentiated along each column of
// dY/dx by central differences, which are exact for the mean (linear in Y)
// and the variances (quadratic), and O(h^2) for their ratios.
#include "shaping/design/estimator.hpp"
#include "shaping/design/optimizer.hpp"
#include "shaping/design/superposition.hpp"

namespace gsashape::design {

/// First-order stationarity of one shaper, measured as the trust region does
/// at a Jacobian (see 3. above).
struct Stationarity {
  double objective = 0.0;  ///< by the estimator
  /// Max-norm KKT residual of the forward-difference gradients [objective units
  /// per unit box parameter].
  double kkt_residual = 0.0;
  /// The least residual over the peaks' subdifferential (NaN without a peaks model
  /// or when a node's extreme has no matching peak in a probe).
  double peak_measure = 0.0;
  double threshold = 0.0;      ///< kkt_tolerance (1 + |objective|)
  std::size_t estimates = 0;   ///< estimates flown
};

/// Flies `shaper` and its forward-difference probes (fd_step of `options`) at
/// the estimator's points and measures its stationarity for `problem`.
/// @throws std::invalid_argument for an invalid problem, options or shaper
/// (ShaperParameterization::from_shaper); std::runtime_error if a flight fails.
Stationarity stationarity_at(const DesignProblem& problem, const NodeEstimator& estimator,
                             const ShapedModel& peaks_model,
                             const dynamics::Shaper& shaper,
                             const OptimizerOptions& options);

/// @throws std::invalid_argument for an invalid problem or options, or if
/// the cheap model's points differ from the estimator's design points.
DesignResult optimize_trust_region(const DesignProblem& problem, const NodeEstimator& estimator,
                                   const SuperpositionModel& cheap,
                                   const OptimizerOptions& options);

}  // namespace gsashape::design
