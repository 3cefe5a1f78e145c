#pragma once
// The swing peaks as the trust region's first-order model (trust_region.cpp):
// each node's range R = max_j P_j - min_l Q_l over the peaks of its record,
// each peak's value smooth in the box parameters x, so R and every statistic
// built on it linearise exactly to first order at any x, kinks included.
// Here the data of that linearisation and the curved step on it.
#include <limits>
#include <vector>

#include <Eigen/Core>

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

/// The curved model at a step d [box units] from the centre:
///   F(d) = sum_b w_b (max_j (P_j - P_0 + p_j d) - min_l (Q_l - Q_0 + q_l d)) + d'Md/2,
/// w_b = lin.grads.f(r_b, o_b): the change of the linearised objective plus
/// the metric's quadratic term (F(0) = 0). NaN propagates.
double curved_model(const PeakLinearisation& lin, const Eigen::MatrixXd& M, const Eigen::VectorXd& d);

/// The curved step: d minimising curved_model for a symmetric positive
/// definite M (no box: the caller imposes its radius through M and clamps).
struct CurvedStep {
  Eigen::VectorXd d;  ///< empty when not solved
  /// -F(d) >= 0: the model's decrease; NaN when not solved.
  double predicted = std::numeric_limits<double>::quiet_NaN();
  /// F(d) minus the dual value reached, >= 0: F(d) exceeds the model's minimum by at most this.
  double gap = std::numeric_limits<double>::quiet_NaN();
};

/// Solves for the curved step in the dual: max over one simplex per block
/// side of a(lambda) - g(lambda)' M^-1 g(lambda) / 2, d = -M^-1 g, by
/// Frank-Wolfe with the exact line search of a quadratic. Not solved (empty
/// d) when there are no blocks, a weight w_b is negative or not finite (the
/// model is then not convex), M is not finite or not positive definite.
CurvedStep solve_curved(const PeakLinearisation& lin, const Eigen::MatrixXd& M);

}  // namespace gsashape::design
