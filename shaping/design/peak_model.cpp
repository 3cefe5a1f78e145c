#include "shaping/design/peak_model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace gsashape::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A candidate's value relative to its side's extreme, moved by d.
double moved(const PeakSide& s, std::size_t j, const Eigen::VectorXd& d) {
  return s.values[j] - s.values.front() + s.grads[j].dot(d);
}

}  // namespace

double curved_model(const PeakLinearisation& lin, const Eigen::MatrixXd& M, const Eigen::VectorXd& d) {
  double f = 0.5 * d.dot(M * d);
  for (const PeakBlock& b : lin.blocks) {
    double hi = -kInf, lo = kInf;
    for (std::size_t j = 0; j < b.max.grads.size(); ++j) hi = std::max(hi, moved(b.max, j, d));
    for (std::size_t l = 0; l < b.min.grads.size(); ++l) lo = std::min(lo, moved(b.min, l, d));
    f += lin.grads.f(b.r, b.o) * (hi - lo);
  }
  return f;
}

CurvedStep solve_curved(const PeakLinearisation& lin, const Eigen::MatrixXd& M) {
  CurvedStep out;
  if (lin.blocks.empty() || M.rows() != M.cols() || !M.allFinite()) return out;
  const Eigen::Index n = M.rows();
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) return out;
  // The dual point is kept only through g and a, which are affine in the
  // simplex weights; the start is every side's extreme (weight 1).
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  double a = 0.0;
  for (const PeakBlock& b : lin.blocks) {
    const double w = lin.grads.f(b.r, b.o);
    if (!(w >= 0.0) || !std::isfinite(w) || b.max.grads.empty() || b.min.grads.empty()) return out;
    g += w * (b.max.grads.front() - b.min.grads.front());
  }
  Eigen::VectorXd d = -llt.solve(g);
  // Frank-Wolfe closes the gap as 1/k; on the paper's problem (400 blocks,
  // 17 parameters) this many iterations of ~40k flops leave it below 1e-3 of
  // the predicted decrease, in a few milliseconds.
  constexpr int kIterations = 4000;
  for (int it = 0; it < kIterations; ++it) {
    // The linear oracle: per side, the candidate with the largest (max side)
    // or smallest (min side) moved value.
    Eigen::VectorXd gs = Eigen::VectorXd::Zero(n);
    double as = 0.0;
    for (const PeakBlock& b : lin.blocks) {
      const double w = lin.grads.f(b.r, b.o);
      std::size_t jb = 0, lb = 0;
      for (std::size_t j = 1; j < b.max.grads.size(); ++j) {
        if (moved(b.max, j, d) > moved(b.max, jb, d)) jb = j;
      }
      for (std::size_t l = 1; l < b.min.grads.size(); ++l) {
        if (moved(b.min, l, d) < moved(b.min, lb, d)) lb = l;
      }
      gs += w * (b.max.grads[jb] - b.min.grads[lb]);
      as += w * (b.max.values[jb] - b.max.values.front() - (b.min.values[lb] - b.min.values.front()));
    }
    const Eigen::VectorXd dg = gs - g;
    const double da = as - a;
    const double slope = da + dg.dot(d);  // the dual's derivative towards the vertex
    const double curvature = dg.dot(llt.solve(dg));
    if (!(slope > 0.0) || !(curvature > 0.0)) break;
    const double t = std::min(1.0, slope / curvature);
    g += t * dg;
    a += t * da;
    d = -llt.solve(g);
  }
  const double primal = curved_model(lin, M, d);
  const double dual = a - 0.5 * g.dot(llt.solve(g));
  out.d = std::move(d);
  out.predicted = -primal;
  out.gap = primal - dual;
  return out;
}

}  // namespace gsashape::design
