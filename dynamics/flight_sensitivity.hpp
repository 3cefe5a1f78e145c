#pragma once
// Forward sensitivities of a flight with respect to its shaper (issue 13): the gradients of
// the swing angles' extremes and ranges with respect to every impulse time T_i and
// amplitude A_i, from one flight instead of 2N + 1.
//
// For a step reference shaped by impulses (T_i, A_i) the command is
// p_cmd(t) = Σ_i A_i p_base(t − T_i), p_base = p0 before the step time t_s, pf from it on,
// v_cmd = 0. The state sensitivities s = ∂x/∂θ solve the variational equation
//   A_i: s(0) = 0,  s' = J(t) s + (∂f/∂p_cmd) p_base(t − T_i);
//   T_i: s = 0 before t_s + T_i; s(t_s + T_i +) = f(x, p_cmd − A_i (pf − p0)) − f(x, p_cmd)
//        (f is affine in the command, so this is the jump f⁻ − f⁺ of impulse i alone); then
//        s' = J(t) s.
// J s is the directional difference (f(x + ε s, p_cmd + ε δp) − f(x, p_cmd)) / ε of the
// right-hand side ("internal numerical differentiation", Bock), with ε such that the largest
// relative perturbation max_i ε |s_i| / (1 + |x_i|) (and likewise of p_cmd by ε δp) is
// sqrt(machine eps): one extra evaluation per nonzero column per stage, on the nominal flight's own
// DOP853 steps and tableau (the sensitivities carry no error control), so the nominal flight is
// simulate_flight's to the bit.
#include <Eigen/Core>
#include <vector>

#include "dynamics/flight.hpp"

namespace gsashape::dynamics {

/// A flight with the gradients of its swing extremes. Gradient vectors have 2N entries
/// (or one per column of the `directions` given to simulate_flight_sensitivity),
/// N = reference.shaper().size(): first d/dT_0 .. d/dT_{N-1} [deg/s], then d/dA_0 ..
/// d/dA_{N-1} [deg per unit amplitude], each a partial derivative with every other T_j,
/// A_j held (Σ A_j = 1 is the caller's constraint: a feasible direction δ has Σ δA_j = 0,
/// and its derivative is gradient · δ).
struct FlightSensitivity {
  /// The flight, bit-identical to simulate_flight's with options.record_extremes = true
  /// (the extremes are always recorded here).
  FlightResult flight;
  /// One gradient per entry of flight.alpha_extremes (beta_extremes), in the same order: the
  /// derivative of that entry's value_deg. For an interior extremum (kind ±1, dα/dt = 0) it
  /// is the sensitivity of α at its time (the envelope theorem); for t = 0 it is 0; for the
  /// end point and step-end points it is the sensitivity at that fixed time.
  std::vector<Eigen::VectorXd> alpha_extremes_gradient, beta_extremes_gradient;
  /// dR_α/dθ = d(max α)/dθ − d(min α)/dθ at the extremes that attain the range [deg/s,
  /// deg]; likewise R_β. Where two extremes tie for the max or min, R is not differentiable
  /// and this is the gradient of the one the flight found first.
  Eigen::VectorXd range_alpha_gradient, range_beta_gradient;
  /// Sensitivities of the final state x(t_reached), 28 x 2N (or 28 x k) (state units per s
  /// or per unit amplitude).
  Eigen::MatrixXd final_state_sensitivity;
  /// Right-hand-side evaluations spent on the sensitivities (beyond flight.rhs_evaluations).
  long sensitivity_rhs_evaluations = 0;
};

/// True when simulate_flight_sensitivity takes `reference`: a shaped step (one piece, at rest).
bool is_shaped_step(const Reference& reference);

/// Flies the reference like simulate_flight and integrates the forward sensitivities of
/// the state with respect to the shaper's impulse times and amplitudes along the same steps
/// (see the file comment). Scope: a shaped step (Reference::step / paper_step, any p0, pf,
/// step time and shaper). The derivative with respect to an impulse time is the one-sided
/// derivative from the right where the impulse lands on t = 0 or on another impulse (the
/// flight starts at t = 0: moving such an impulse earlier changes nothing). An impulse
/// after options.duration has zero gradient. If the flight fails (flight.status is not
/// kSuccess) every gradient entry is NaN.
///
/// `directions` (optional, 2N x k): integrate the derivatives along its k columns, each a
/// direction (δT_0..δT_{N-1}, δA_0..δA_{N-1}), instead of along the 2N coordinates (the
/// default, the identity); every gradient then has k entries, gradient_(T,A) · column. The
/// design passes d(T, A)/dx of its parameterisation and gets d/dx of its box directly, for
/// k instead of 2N columns of work.
/// Cost: about 1 + (number of nonzero columns) times the right-hand-side work of a flight:
/// the same as k + 1 flights' forward differences (see docs/benchmarks.md).
/// Thread-safe: shares nothing mutable.
/// @throws std::invalid_argument as simulate_flight, and for a reference that is not a
///         shaped step, naming the field: "reference.pieces has 2 entries: expected 1 (a
///         shaped step)" or "reference.pieces[0].velocity = ...: expected 0 (a step)"; for
///         `directions` with other than 2N rows or a non-finite entry ("sensitivity.directions
///         has 3 rows: expected 2N = 18 ...").
FlightSensitivity simulate_flight_sensitivity(const PlantParams& plant,
                                              const ControllerParams& ctrl,
                                              const Reference& reference,
                                              const FlightOptions& options,
                                              const Eigen::MatrixXd& directions = {});

}  // namespace gsashape::dynamics
