#include "shaping/design/peak_model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace gsashape::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A candidate's value relative to its side's extreme, moved by d.
double moved(const PeakSide& s, std::size_t j, const Eigen::VectorXd& d) {
  return s.values[j] - s.values.front() + s.grads[j].dot(d);
}

// The change of block b's range at d and the candidates that decide it: the
// largest moved max and smallest moved min where the block is convex, else
// the extremes themselves (their linearisation).
struct Change {
  double r = 0.0;
  std::size_t j = 0, l = 0;
};

Change change(const PeakBlock& b, bool convex, const Eigen::VectorXd& d) {
  Change c;
  if (convex) {
    for (std::size_t j = 1; j < b.max.grads.size(); ++j) {
      if (moved(b.max, j, d) > moved(b.max, c.j, d)) c.j = j;
    }
    for (std::size_t l = 1; l < b.min.grads.size(); ++l) {
      if (moved(b.min, l, d) < moved(b.min, c.l, d)) c.l = l;
    }
  }
  c.r = moved(b.max, c.j, d) - moved(b.min, c.l, d);
  return c;
}

}  // namespace

bool convex_block(const PeakLinearisation& lin, const PeakBlock& b) {
  bool convex = lin.grads.f(b.r, b.o) >= 0.0;
  for (const auto& g : lin.grads.g) convex = convex && g(b.r, b.o) >= 0.0;
  return convex;
}

double curved_model(const PeakLinearisation& lin, const Eigen::MatrixXd& M,
                    const Eigen::VectorXd& d, const CurvedPenalty& penalty) {
  double f = 0.5 * d.dot(M * d);
  std::vector<double> h = penalty.g0;
  h.resize(lin.grads.g.size(), 0.0);
  for (const PeakBlock& b : lin.blocks) {
    const double r = change(b, convex_block(lin, b), d).r;
    f += lin.grads.f(b.r, b.o) * r;
    for (std::size_t k = 0; k < h.size(); ++k) h[k] += lin.grads.g[k](b.r, b.o) * r;
  }
  for (double hk : h) f += penalty.mu * std::max(0.0, hk);
  return f;
}

namespace {

// The dual of the curved model over a fixed linearisation and penalty: the
// dual point (penalty switches sigma in [0, 1]^m, each block's candidate
// weights summing to its weight c_b(sigma) = wf_b + mu sum_k sigma_k wg_kb)
// enters the dual objective a - g' M^-1 g / 2 only through g and a, which are
// linear in it. It is kept as a convex combination of vertices (g_s, a_s) of
// that polytope, starting from sigma = 0 with every weight on the extremes.
// The polytope does not depend on M, so a solve for one metric warm-starts
// the next (the Levenberg shifts of solve_curved).
class CurvedDual {
 public:
  CurvedDual(const PeakLinearisation& lin, const CurvedPenalty& penalty, Eigen::Index n)
      : lin_(lin), penalty_(penalty), at_(lin.blocks.size()) {
    for (const PeakBlock& b : lin.blocks) convex_.push_back(convex_block(lin, b) ? 1 : 0);
    Vertex v;
    v.g = Eigen::VectorXd::Zero(n);
    v.w = 1.0;
    for (const PeakBlock& b : lin.blocks) {
      v.g += lin.grads.f(b.r, b.o) * (b.max.grads.front() - b.min.grads.front());
    }
    g_ = v.g;
    kept_.push_back(std::move(v));
  }

  // Pairwise Frank-Wolfe (Lacoste-Julien and Jaggi, NeurIPS 2015) for the
  // metric M: weight moves from the worst kept vertex to the oracle's, which
  // converges linearly on a polytope (plain Frank-Wolfe's 1/k stalled where a
  // penalty switch flips, measured on the paper's Shapley problem). Returns
  // the step d = -M^-1 g; `gap` is set to F(d) - dual.
  Eigen::VectorXd solve(const Eigen::LLT<Eigen::MatrixXd>& llt, double at_zero, double& gap) {
    // A thousandth of the decrease still to be had is far below the flights'
    // own agreement with the model (the ratio test takes a tenth).
    constexpr double kGapFraction = 1e-3;
    constexpr int kIterations = 500;  // each ~40k flops on the paper's problem
    Eigen::VectorXd d = -llt.solve(g_);
    for (int it = 0; it < kIterations; ++it) {
      Vertex s = oracle(d);
      // Linearised dual values: a_v + g_v . d (the dual's gradient is (1, d)).
      auto score = [&d](const Vertex& v) { return v.a + v.g.dot(d); };
      gap = score(s) - (a_ + g_.dot(d));
      const double dual = a_ + 0.5 * g_.dot(d);
      if (!(gap > kGapFraction * (at_zero - dual))) break;
      std::size_t away = 0;
      for (std::size_t v = 1; v < kept_.size(); ++v) {
        if (score(kept_[v]) < score(kept_[away])) away = v;
      }
      const Eigen::VectorXd dg = s.g - kept_[away].g;
      const double da = s.a - kept_[away].a;
      const double slope = da + dg.dot(d);
      const double curvature = dg.dot(llt.solve(dg));
      if (!(slope > 0.0) || !(curvature > 0.0)) break;
      const double t = std::min(kept_[away].w, slope / curvature);
      g_ += t * dg;
      a_ += t * da;
      d = -llt.solve(g_);
      kept_[away].w -= t;
      // The oracle sums in one fixed order, so a repeated vertex is bit-identical.
      auto same = std::find_if(kept_.begin(), kept_.end(),
                               [&s](const Vertex& v) { return v.a == s.a && v.g == s.g; });
      if (same != kept_.end()) {
        same->w += t;
      } else {
        s.w = t;
        kept_.push_back(std::move(s));
      }
      kept_.erase(
          std::remove_if(kept_.begin(), kept_.end(), [](const Vertex& v) { return !(v.w > 0.0); }),
          kept_.end());
      if (kept_.empty()) break;
    }
    gap = score_gap(d);
    return d;
  }

 private:
  struct Vertex {
    Eigen::VectorXd g;
    double a = 0.0, w = 0.0;
  };

  // The linear oracle: per block the candidates that decide its range at d,
  // and sigma_k = 1 where the linearised constraint is violated there.
  Vertex oracle(const Eigen::VectorXd& d) {
    const std::size_t m = lin_.grads.g.size();
    std::vector<double> h = penalty_.g0;
    for (std::size_t b = 0; b < lin_.blocks.size(); ++b) {
      const PeakBlock& blk = lin_.blocks[b];
      at_[b] = change(blk, convex_[b] != 0, d);
      for (std::size_t k = 0; k < m; ++k) h[k] += lin_.grads.g[k](blk.r, blk.o) * at_[b].r;
    }
    Vertex s;
    s.g = Eigen::VectorXd::Zero(d.size());
    for (std::size_t k = 0; k < m; ++k) {
      if (h[k] > 0.0) s.a += penalty_.mu * penalty_.g0[k];
    }
    for (std::size_t b = 0; b < lin_.blocks.size(); ++b) {
      const PeakBlock& blk = lin_.blocks[b];
      double c = lin_.grads.f(blk.r, blk.o);
      for (std::size_t k = 0; k < m; ++k) {
        if (h[k] > 0.0) c += penalty_.mu * lin_.grads.g[k](blk.r, blk.o);
      }
      s.g += c * (blk.max.grads[at_[b].j] - blk.min.grads[at_[b].l]);
      s.a += c * (blk.max.values[at_[b].j] - blk.max.values.front() -
                  (blk.min.values[at_[b].l] - blk.min.values.front()));
    }
    return s;
  }

  double score_gap(const Eigen::VectorXd& d) {
    const Vertex s = oracle(d);
    return s.a + s.g.dot(d) - (a_ + g_.dot(d));
  }

  const PeakLinearisation& lin_;
  const CurvedPenalty& penalty_;
  std::vector<char> convex_;
  std::vector<Change> at_;
  std::vector<Vertex> kept_;
  Eigen::VectorXd g_;
  double a_ = 0.0;
};

}  // namespace

CurvedStep solve_curved(const PeakLinearisation& lin, const Eigen::MatrixXd& M,
                        const CurvedPenalty& penalty, double radius) {
  CurvedStep out;
  const std::size_t m = lin.grads.g.size();
  if (lin.blocks.empty() || M.rows() != M.cols() || !M.allFinite()) return out;
  if (penalty.g0.size() != m || !(penalty.mu >= 0.0) || !std::isfinite(penalty.mu)) return out;
  if (!(radius > 0.0)) return out;
  for (double g : penalty.g0) {
    if (!std::isfinite(g)) return out;
  }
  for (const PeakBlock& b : lin.blocks) {
    bool finite = std::isfinite(lin.grads.f(b.r, b.o));
    for (const auto& g : lin.grads.g) finite = finite && std::isfinite(g(b.r, b.o));
    if (!finite || b.max.grads.empty() || b.min.grads.empty()) return out;
  }
  const Eigen::Index n = M.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) return out;
  CurvedDual dual(lin, penalty, n);
  const double at_zero = curved_model(lin, M, Eigen::VectorXd::Zero(n), penalty);
  double nu = 0.0, gap = 0.0;
  Eigen::VectorXd d = dual.solve(llt, at_zero, gap);
  // Doubling from a thousandth of the largest diagonal: 60 doublings reach
  // 1e15 of it, which fits any radius a run reaches.
  for (int k = 0; k < 60 && !(d.lpNorm<Eigen::Infinity>() <= radius); ++k) {
    nu = nu == 0.0 ? 1e-3 * M.diagonal().cwiseAbs().maxCoeff() : 2.0 * nu;
    llt.compute(M + nu * I);
    d = dual.solve(llt, at_zero, gap);
  }
  const Eigen::MatrixXd Mnu = M + nu * I;
  out.nu = nu;
  out.predicted = at_zero - curved_model(lin, Mnu, d, penalty);
  out.gap = gap;
  out.d = std::move(d);
  return out;
}

}  // namespace gsashape::design
