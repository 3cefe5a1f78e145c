#pragma once
// The swing peaks as the trust region's first-order model (trust_region.cpp):
// each node's range R = max_j P_j - min_l Q_l over the peaks of its record,
// each peak's value smooth in the box parameters x, so R and every statistic
// built on it linearise exactly to first order at any x, kinks included.
// Here the data of that linearisation and the curved step on it.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace gsashape::design {

/// One side (max or min) of one node output's range: the candidate peaks.
struct PeakSide {
  std::vector<Eigen::VectorXd> grads;  ///< d value / dx per candidate; [0] is the extreme itself
  std::vector<double> values;          ///< their values at the centre [deg]
};

/// One node's output (row r, output o of the node outputs): its max and min sides.
struct PeakBlock {
  Eigen::Index r = 0, o = 0;
  PeakSide max, min;
};

/// d objective / dY (f) and d g_k / dY (g[k], g_k = sign (c_k - limit)) per
/// node output: rows nodes, columns outputs.
struct OutputGradients {
  bool ok = false;
  Eigen::MatrixXd f;
  std::vector<Eigen::MatrixXd> g;
};

/// Every peak of every node as a linear function of the step, with the
/// objective's and constraints' gradients in the node outputs: the data of the
/// minimax linear programme of the peak steps (Madsen's trust-region method
/// for minimax problems) and of the curved step.
struct PeakLinearisation {
  OutputGradients grads;
  std::vector<PeakBlock> blocks;
};

/// Whether every use of block b (objective and constraints) has a weight >= 0
/// (NaN: no). Only then does its range enter the models as max - min over its
/// candidates (an epigraph bounded from every side); otherwise it keeps its
/// extremes, linearised.
bool convex_block(const PeakLinearisation& lin, const PeakBlock& b);

/// The merit's L1 penalty in the curved model: mu sum_k max(0, g0_k + sum_b
/// wg_kb dR_b(d)), g0_k = sign (c_k - limit) at the centre (one per
/// lin.grads.g; empty for a design without constraints).
struct CurvedPenalty {
  std::vector<double> g0;
  double mu = 0.0;
};

/// The curved model at a step d [box units] from the centre:
///   F(d) = sum_b wf_b dR_b(d) + penalty(d) + d'Md/2,
///   dR_b(d) = max_j (P_j - P_0 + p_j d) - min_l (Q_l - Q_0 + q_l d),
/// wf_b = lin.grads.f(r_b, o_b), wg_kb = lin.grads.g[k](r_b, o_b): the change of
/// the linearised merit plus the metric's quadratic term (F(0) = penalty at
/// the centre). A block with a negative weight anywhere keeps its extremes
/// (dR_b = (p_0 - q_0) d), as in the linear programme: the model is then
/// convex. NaN propagates.
double curved_model(const PeakLinearisation& lin, const Eigen::MatrixXd& M,
                    const Eigen::VectorXd& d, const CurvedPenalty& penalty = {});

/// The curved step: d minimising curved_model for the metric M + nu I, nu >= 0
/// the least (to a factor 2) that keeps |d|_inf within the radius.
struct CurvedStep {
  Eigen::VectorXd d;  ///< empty when not solved
  double nu = 0.0;    ///< the Levenberg shift that imposed the radius
  /// F(0) - F(d) >= 0 for the shifted metric: the model's decrease; NaN when not solved.
  double predicted = std::numeric_limits<double>::quiet_NaN();
  /// F(d) minus the dual value reached, >= 0: F(d) exceeds the model's minimum by at most this.
  double gap = std::numeric_limits<double>::quiet_NaN();
};

/// Solves for the curved step in the dual: max over the penalty switches
/// sigma in [0, 1]^m and one simplex per convex block side (scaled by the
/// block's weight wf_b + mu sum_k sigma_k wg_kb) of a - g' M^-1 g / 2,
/// d = -M^-1 g, by pairwise Frank-Wolfe with the exact line search of a
/// quadratic, warm-started across the shifts nu. No box: the caller clamps.
/// Not solved (empty d) when there are no blocks, a weight, g0 or mu is not
/// finite, g0 does not match lin.grads.g, mu < 0, the radius is not positive,
/// or M is not finite or not positive definite.
CurvedStep solve_curved(const PeakLinearisation& lin, const Eigen::MatrixXd& M,
                        const CurvedPenalty& penalty = {},
                        double radius = std::numeric_limits<double>::infinity());

}  // namespace gsashape::design
