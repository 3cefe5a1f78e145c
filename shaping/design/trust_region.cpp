#include "shaping/design/trust_region.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <limits>
#include <nlopt.hpp>
#include <optional>
#include <stdexcept>
#include <thread>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Dense>
#include <glpk.h>

#include "shaping/design/flight_model.hpp"
#include "shaping/design/peak_model.hpp"

namespace gsashape::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A parameter this close to 0 or 1 is on its bound for the KKT test.
constexpr double kOnBound = 1e-9;
// Central differences of from_outputs along dY/dx: the step moves the node
// outputs by this fraction of their scale, far above rounding (1e-16 relative)
// and small enough that O(h^2) terms of the ratios (Sobol, Shapley) stay ~1e-12.
constexpr double kDirectionalStep = 1e-6;
// Gradients sampled at centres within this distance (box units) form the
// bundle of the stationarity measure: a point is called stationary when no
// descent direction survives at this scale, a hundredth of the box.
constexpr double kBundleRadius = 1e-2;
// Step lengths of a bundle step: 2, 1, 1/2, 1/4 of the radius (max norm).
constexpr int kBundleTrials = 4;

// Objective, constraint values and merit of one set of node outputs.
struct Values {
  bool ok = false;
  Estimate estimate;
  double f = 0.0;
  std::vector<double> c;
  double violation = 0.0;  // sum of max(0, violation) (the L1 penalty's argument)
  double worst = 0.0;      // max violation
};

// Node outputs Y and their derivatives D_i = dY/dx_i.
struct Linearised {
  Eigen::MatrixXd Y;
  std::vector<Eigen::MatrixXd> D;
};

class Problem {
 public:
  // `cheap` may be null for measurements without steps (stationarity_at).
  Problem(const DesignProblem& p, const NodeEstimator& e, const SuperpositionModel* cheap,
          const OptimizerOptions& o)
      : problem(p), estimator(e), cheap(cheap), options(o), param(p) {}

  const DesignProblem& problem;
  const NodeEstimator& estimator;
  const SuperpositionModel* cheap;
  const OptimizerOptions& options;
  const ShaperParameterization param;

  Values values(const Eigen::MatrixXd& Y) const {
    Values v;
    v.estimate = estimator.from_outputs(Y);
    if (!v.estimate.ok()) return v;
    v.ok = true;
    v.f = objective_value(problem, v.estimate);
    v.c = constraint_values(problem, v.estimate);
    for (std::size_t k = 0; k < v.c.size(); ++k) {
      const double g = problem.constraints[k].excess(v.c[k]);
      v.violation += std::max(0.0, g);
      v.worst = std::max(v.worst, g);
    }
    return v;
  }

  // Gradients of f and of every constraint g_k = sign (c_k - limit) with respect to x,
  // by the chain rule through from_outputs (see the header).
  void gradients(const Eigen::MatrixXd& Y, const std::vector<Eigen::MatrixXd>& D,
                 std::vector<double>& gf, std::vector<std::vector<double>>& gg) const {
    const std::size_t n = D.size(), m = problem.constraints.size();
    gf.assign(n, 0.0);
    gg.assign(m, std::vector<double>(n, 0.0));
    const double scale = std::max(1.0, Y.cwiseAbs().maxCoeff());
    for (std::size_t i = 0; i < n; ++i) {
      const double dmax = D[i].cwiseAbs().maxCoeff();
      if (!(dmax > 0.0)) continue;
      const double h = kDirectionalStep * scale / dmax;
      const Values up = values(Y + h * D[i]), dn = values(Y - h * D[i]);
      if (!up.ok || !dn.ok) continue;
      gf[i] = (up.f - dn.f) / (2.0 * h);
      for (std::size_t k = 0; k < m; ++k) {
        const double sign = problem.constraints[k].upper ? 1.0 : -1.0;
        gg[k][i] = sign * (up.c[k] - dn.c[k]) / (2.0 * h);
      }
    }
  }

  // The cheap model's outputs at x, with dY/dx when asked.
  Linearised cheap_at(const std::vector<double>& x, bool derivatives) const {
    const auto shaper = param.to_shaper(x);
    const auto ev = cheap->evaluate(shaper, derivatives);
    Linearised out{ev.outputs, {}};
    if (!derivatives) return out;
    const Eigen::MatrixXd J = param.jacobian(x);
    const Eigen::Index N = static_cast<Eigen::Index>(shaper.size());
    for (Eigen::Index i = 0; i < J.cols(); ++i) {
      Eigen::MatrixXd Di(ev.outputs.rows(), ev.outputs.cols());
      for (Eigen::Index o = 0; o < Di.cols(); ++o) {
        const auto uo = static_cast<std::size_t>(o);
        Di.col(o) = ev.d_times[uo] * J.col(i).head(N) + ev.d_amplitudes[uo] * J.col(i).tail(N);
      }
      out.D.push_back(std::move(Di));
    }
    return out;
  }
};

// The cheap model corrected to the full one at a centre xc:
//   Y(x) = Y_cheap(x) + B + sum_i C_i (x_i - xc_i).
struct Corrected {
  const Problem* p = nullptr;
  std::vector<double> xc;
  Eigen::MatrixXd B;
  std::vector<Eigen::MatrixXd> C;  // empty: zeroth order
  double mu = 0.0;                 // penalty weight of the merit

  Linearised at(const std::vector<double>& x, bool derivatives) const {
    Linearised l = p->cheap_at(x, derivatives || !C.empty());
    l.Y += B;
    for (std::size_t i = 0; i < C.size(); ++i) {
      l.Y += (x[i] - xc[i]) * C[i];
      if (derivatives) l.D[i] += C[i];
    }
    return l;
  }
};

// Minimises the corrected model (objective with the constraints) within
// |x - xc|_inf <= radius in the box, by SLSQP on its exact gradients. Returns the
// point with the lowest merit seen (xc itself if nothing is better).
struct SubproblemData {
  const Corrected* model;
  std::vector<double> last_x;
  Linearised last;
  Values last_v;
  std::vector<double> gf;
  std::vector<std::vector<double>> gg;
  bool have_grad = false;
  int evaluations = 0;
  std::vector<double> best_x;
  double best_merit = kInf;

  void at(const std::vector<double>& x, bool grad) {
    if (x == last_x && (!grad || have_grad)) return;
    last = model->at(x, grad);
    last_v = model->p->values(last.Y);
    last_x = x;
    have_grad = false;
    ++evaluations;
    if (grad && last_v.ok) {
      model->p->gradients(last.Y, last.D, gf, gg);
      have_grad = true;
    }
    if (last_v.ok) {
      const double merit = last_v.f + model->mu * last_v.violation;
      if (merit < best_merit) {
        best_merit = merit;
        best_x = x;
      }
    }
  }
};

double sub_objective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<SubproblemData*>(data);
  d->at(std::vector<double>(x, x + n), grad != nullptr);
  if (!d->last_v.ok) throw nlopt::forced_stop();
  if (grad != nullptr) std::copy(d->gf.begin(), d->gf.end(), grad);
  return d->last_v.f;
}

struct SubConstraint {
  SubproblemData* data;
  std::size_t k;
};

double sub_constraint(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<SubConstraint*>(data);
  SubproblemData* d = c->data;
  d->at(std::vector<double>(x, x + n), grad != nullptr);
  if (!d->last_v.ok) throw nlopt::forced_stop();
  const auto& dc = d->model->p->problem.constraints[c->k];
  if (grad != nullptr) std::copy(d->gg[c->k].begin(), d->gg[c->k].end(), grad);
  return dc.excess(d->last_v.c[c->k]);
}

struct SubproblemResult {
  std::vector<double> x;
  double merit = kInf;  // of the corrected model at x
};

SubproblemResult solve_subproblem(const Corrected& model, double radius) {
  const Problem& p = *model.p;
  const auto n = static_cast<unsigned>(model.xc.size());
  SubproblemData data{&model, {}, {}, {}, {}, {}, false, 0, model.xc, kInf};
  data.at(model.xc, false);  // the centre's merit: a step must beat it
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  std::vector<double> lo(n), hi(n);
  for (unsigned i = 0; i < n; ++i) {
    lo[i] = std::max(0.0, model.xc[i] - radius);
    hi[i] = std::min(1.0, model.xc[i] + radius);
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(sub_objective, &data);
  std::vector<SubConstraint> cons;
  cons.reserve(p.problem.constraints.size());
  for (std::size_t k = 0; k < p.problem.constraints.size(); ++k) cons.push_back({&data, k});
  for (auto& c : cons) opt.add_inequality_constraint(sub_constraint, &c, 0.0);
  opt.set_maxeval(p.options.cheap_evaluations);
  opt.set_xtol_abs(1e-9);
  opt.set_ftol_rel(1e-12);
  std::vector<double> x = model.xc;
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // SLSQP's roundoff or a forced stop: the best point seen stands.
  }
  return {data.best_x, data.best_merit};
}

// The components of a gradient-like vector that the box does not absorb: at a
// lower bound pushing below 0 is absorbed, at an upper bound pushing above 1.
Eigen::VectorXd projected(Eigen::VectorXd v, const std::vector<double>& x) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (x[static_cast<std::size_t>(i)] <= kOnBound) v(i) = std::min(v(i), 0.0);
    if (x[static_cast<std::size_t>(i)] >= 1.0 - kOnBound) v(i) = std::max(v(i), 0.0);
  }
  return v;
}

// Multipliers of the active constraints by non-negative least squares on the
// free parameters, and the KKT residual: the largest component of
// grad f + sum lambda_k grad g_k that the box does not absorb.
Eigen::VectorXd kkt_residual(const std::vector<double>& x, const std::vector<double>& gf,
                             const std::vector<std::vector<double>>& gg, const Values& v,
                             const DesignProblem& problem, double active_tolerance,
                             std::vector<double>& lambda) {
  const std::size_t n = x.size();
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < problem.constraints.size(); ++k) {
    if (problem.constraints[k].excess(v.c[k]) >= -active_tolerance) active.push_back(k);
  }
  lambda.assign(problem.constraints.size(), 0.0);
  std::vector<std::size_t> free;
  for (std::size_t i = 0; i < n; ++i) {
    if (x[i] > kOnBound && x[i] < 1.0 - kOnBound) free.push_back(i);
  }
  // Active-set NNLS: few constraints, so drop the most negative multiplier and repeat.
  while (!active.empty() && !free.empty()) {
    Eigen::MatrixXd A(free.size(), active.size());
    Eigen::VectorXd b(free.size());
    for (std::size_t r = 0; r < free.size(); ++r) {
      b(static_cast<Eigen::Index>(r)) = -gf[free[r]];
      for (std::size_t c = 0; c < active.size(); ++c) {
        A(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = gg[active[c]][free[r]];
      }
    }
    const Eigen::VectorXd l = A.colPivHouseholderQr().solve(b);
    Eigen::Index worst = 0;
    if (l.minCoeff(&worst) >= 0.0) {
      for (std::size_t c = 0; c < active.size(); ++c) lambda[active[c]] = l(static_cast<Eigen::Index>(c));
      break;
    }
    active.erase(active.begin() + worst);
  }
  Eigen::VectorXd res(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double r = gf[i];
    for (std::size_t k = 0; k < lambda.size(); ++k) r += lambda[k] * gg[k][i];
    res(static_cast<Eigen::Index>(i)) = r;
  }
  return projected(std::move(res), x);
}

// The swing range is a max minus a min, so the objective has kinks wherever
// the extreme of some node's swing moves from one peak to another, and at a
// minimum it typically sits on one: its gradient does not vanish there, only
// a convex combination of the gradients around it does (Clarke
// stationarity). The measure is therefore the smallest norm of a convex
// combination of the KKT residuals at the recent centres within `radius`
// (gradient sampling, Burke, Lewis and Overton, SIAM J. Optim. 15, 2005),
// computed by Frank-Wolfe with exact line search on the simplex.
double bundle_measure(const std::vector<std::pair<std::vector<double>, Eigen::VectorXd>>& bundle,
                      const std::vector<double>& xc, double radius) {
  std::vector<const Eigen::VectorXd*> g;
  for (const auto& [x, r] : bundle) {
    double d = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) d = std::max(d, std::abs(x[i] - xc[i]));
    if (d <= radius) g.push_back(&r);
  }
  if (g.empty()) return kInf;
  Eigen::VectorXd p = *g.back();  // the centre's own residual
  constexpr int kIterations = 2000;  // ample for a handful of vectors in ~15 dimensions
  for (int it = 0; it < kIterations; ++it) {
    std::size_t best = 0;
    double lowest = kInf;
    for (std::size_t k = 0; k < g.size(); ++k) {
      const double v = g[k]->dot(p);
      if (v < lowest) {
        lowest = v;
        best = k;
      }
    }
    const Eigen::VectorXd d = *g[best] - p;
    const double dd = d.squaredNorm();
    if (dd <= 0.0) break;
    const double t = std::clamp(-p.dot(d) / dd, 0.0, 1.0);
    if (t <= 0.0) break;
    p += t * d;
  }
  return p.lpNorm<Eigen::Infinity>();
}

// The swing ranges' one-sided structure, measured directly: R = max_j P_j -
// min_l Q_l over the peaks of each node's record, and each peak's value is
// smooth in x (its time moves, its value follows by the envelope theorem). So
// the Clarke subdifferential of R at x is conv{grad P_j} - conv{grad Q_l} over
// the peaks that tie for the max (min), and the Goldstein one at radius rho
// takes every peak that can overtake within rho: P_0 - P_j <= rho |grad P_j -
// grad P_0|_1 (the box ball is a max-norm ball). Through the chain rule the
// Lagrangian's subdifferential is the sum over nodes of W_ko times those sets,
// W = dL/dY; the measure is the least projected residual of that sum, by
// Frank-Wolfe over the product of simplices (one per node, output and side),
// alternated with the multipliers' least squares.
struct PeakFlights {
  Eigen::MatrixXd centre;              // shaped_peaks_model rows at the centre
  std::vector<Eigen::MatrixXd> probes;  // and at xc + h_i e_i
  std::vector<double> steps;            // h_i
};

// Gradients of the candidates of one side (column `at` of the layout) at node r.
PeakSide peak_side(const PeakFlights& pf, Eigen::Index r, Eigen::Index at, int side, double rho) {
  constexpr double kMatchWindow = 0.05;  // [s]; a peak moves ~h |dt/dx| ~ 1e-3 s per probe
  const std::size_t n = pf.probes.size();
  PeakSide out;
  std::vector<double> values;
  for (std::size_t j = 0; j < kPeakCandidates; ++j) {
    const double t = pf.centre(r, at + 2 * static_cast<Eigen::Index>(j));
    const double v = pf.centre(r, at + 2 * static_cast<Eigen::Index>(j) + 1);
    if (t == kNoPeak) break;
    Eigen::VectorXd g(static_cast<Eigen::Index>(n));
    bool matched = true;
    for (std::size_t i = 0; i < n && matched; ++i) {
      double best_dt = kMatchWindow, value = 0.0;
      matched = false;
      for (std::size_t q = 0; q < kPeakCandidates; ++q) {
        const double tq = pf.probes[i](r, at + 2 * static_cast<Eigen::Index>(q));
        if (tq == kNoPeak) break;
        if (std::abs(tq - t) <= best_dt) {
          best_dt = std::abs(tq - t);
          value = pf.probes[i](r, at + 2 * static_cast<Eigen::Index>(q) + 1);
          matched = true;
        }
      }
      if (matched) g(static_cast<Eigen::Index>(i)) = (value - v) / pf.steps[i];
    }
    if (!matched) {
      if (j == 0) return {};  // the extreme itself lost: no peak structure here
      continue;
    }
    if (j > 0) {
      const double gap = side * (values.front() - v);
      if (gap > rho * (g - out.grads.front()).lpNorm<1>()) continue;
    }
    out.grads.push_back(std::move(g));
    values.push_back(v);
  }
  out.values = std::move(values);
  return out;
}

// Every node's two outputs with the candidates that can overtake within rho
// (kInf: every matched candidate); empty if some node's extreme has no match
// in a probe or the rows are not the two ranges with their peaks.
std::vector<PeakBlock> peak_blocks(const PeakFlights& pf, Eigen::Index nodes, double rho) {
  if (pf.centre.cols() != static_cast<Eigen::Index>(2 + 8 * kPeakCandidates)) return {};
  std::vector<PeakBlock> out;
  for (Eigen::Index r = 0; r < nodes; ++r) {
    for (Eigen::Index o = 0; o < 2; ++o) {
      const Eigen::Index at = 2 + o * static_cast<Eigen::Index>(4 * kPeakCandidates);
      PeakBlock b;
      b.r = r;
      b.o = o;
      b.max = peak_side(pf, r, at, 1, rho);
      b.min = peak_side(pf, r, at + static_cast<Eigen::Index>(2 * kPeakCandidates), -1, rho);
      if (b.max.grads.empty() || b.min.grads.empty()) return {};
      out.push_back(std::move(b));
    }
  }
  return out;
}

// dL/dY entry by entry: central differences, exact for the mean (linear) and
// the variance (quadratic), O(h^2) for ratios. g[k] is of g_k = sign (c_k - limit).
OutputGradients output_gradients(const Problem& p, const Eigen::MatrixXd& Yc) {
  const Eigen::Index N = Yc.rows(), O = Yc.cols();
  const std::size_t m = p.problem.constraints.size();
  const double h = kDirectionalStep * std::max(1.0, Yc.cwiseAbs().maxCoeff());
  OutputGradients out;
  out.f.resize(N, O);
  out.g.assign(m, Eigen::MatrixXd(N, O));
  for (Eigen::Index r = 0; r < N; ++r) {
    for (Eigen::Index o = 0; o < O; ++o) {
      Eigen::MatrixXd up = Yc, dn = Yc;
      up(r, o) += h;
      dn(r, o) -= h;
      const Values vu = p.values(up), vd = p.values(dn);
      if (!vu.ok || !vd.ok) return out;
      out.f(r, o) = (vu.f - vd.f) / (2.0 * h);
      for (std::size_t k = 0; k < m; ++k) {
        const double sign = p.problem.constraints[k].upper ? 1.0 : -1.0;
        out.g[k](r, o) = sign * (vu.c[k] - vd.c[k]) / (2.0 * h);
      }
    }
  }
  out.ok = true;
  return out;
}

// The measure (max norm of the least projected residual) and that residual,
// whose negative is the descent direction of the Goldstein subdifferential;
// chi is NaN when the node outputs are not the two ranges or a peak structure
// is missing.
struct PeakMeasure {
  double chi = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd residual;
};

PeakMeasure peak_measure(const Problem& p, const std::vector<double>& x, const Eigen::MatrixXd& Yc,
                    const Values& vc, const PeakFlights& pf, double rho,
                    std::vector<double> lambda, const OutputGradients& og) {
  const PeakMeasure nan;
  const Eigen::Index N = Yc.rows(), O = Yc.cols();
  const std::size_t n = x.size(), m = p.problem.constraints.size();
  if (O != 2 || pf.centre.cols() != static_cast<Eigen::Index>(2 + 8 * kPeakCandidates)) return nan;
  if (!og.ok) return nan;
  const Eigen::MatrixXd& Gf = og.f;
  const std::vector<Eigen::MatrixXd>& Gg = og.g;
  // Candidates per node, output and side.
  struct Block : PeakBlock {
    std::size_t a = 0, b = 0;     // FW vertex of each side (for the LMO)
    Eigen::VectorXd A, B;         // current convex combinations
  };
  std::vector<Block> blocks;
  for (auto& pb : peak_blocks(pf, N, rho)) {
    Block b;
    static_cast<PeakBlock&>(b) = std::move(pb);
    b.A = b.max.grads.front();
    b.B = b.min.grads.front();
    blocks.push_back(std::move(b));
  }
  if (blocks.empty()) return nan;
  PeakMeasure best;
  best.chi = std::numeric_limits<double>::infinity();
  // 80 golden-section steps bracket the step to 0.618^80 ~ 2e-17 of its range.
  constexpr int kRounds = 3, kIterations = 400, kLineSearch = 80;
  for (int round = 0; round < kRounds; ++round) {
    Eigen::MatrixXd W = Gf;
    for (std::size_t k = 0; k < m; ++k) W += lambda[k] * Gg[k];
    auto sum = [&](auto&& pick) {
      Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
      for (const auto& b : blocks) v += W(b.r, b.o) * pick(b);
      return v;
    };
    Eigen::VectorXd v = sum([](const Block& b) { return Eigen::VectorXd(b.A - b.B); });
    for (int it = 0; it < kIterations; ++it) {
      const Eigen::VectorXd P = projected(v, x);
      for (auto& b : blocks) {
        const double w = W(b.r, b.o);
        auto pick = [&](const PeakSide& side, double sign) {
          std::size_t arg = 0;
          double lowest = std::numeric_limits<double>::infinity();
          for (std::size_t j = 0; j < side.grads.size(); ++j) {
            const double val = sign * w * side.grads[j].dot(P);
            if (val < lowest) lowest = val, arg = j;
          }
          return arg;
        };
        b.a = pick(b.max, 1.0);
        b.b = pick(b.min, -1.0);
      }
      const Eigen::VectorXd s =
          sum([](const Block& b) { return Eigen::VectorXd(b.max.grads[b.a] - b.min.grads[b.b]); });
      const Eigen::VectorXd d = s - v;
      if (!(P.dot(-d) > 1e-14 * (1.0 + P.squaredNorm()))) break;  // FW gap closed
      double lo = 0.0, hi = 1.0;
      for (int ls = 0; ls < kLineSearch; ++ls) {
        const double t1 = lo + (hi - lo) * 0.382, t2 = lo + (hi - lo) * 0.618;
        if (projected(v + t1 * d, x).squaredNorm() < projected(v + t2 * d, x).squaredNorm()) {
          hi = t2;
        } else {
          lo = t1;
        }
      }
      const double t = 0.5 * (lo + hi);
      v += t * d;
      for (auto& b : blocks) {
        b.A = (1.0 - t) * b.A + t * b.max.grads[b.a];
        b.B = (1.0 - t) * b.B + t * b.min.grads[b.b];
      }
    }
    // The multipliers for this selection, and the residual they leave.
    std::vector<double> gf(n, 0.0);
    std::vector<std::vector<double>> gg(m, std::vector<double>(n, 0.0));
    for (const auto& b : blocks) {
      const Eigen::VectorXd sel = b.A - b.B;
      for (std::size_t i = 0; i < n; ++i) {
        gf[i] += Gf(b.r, b.o) * sel(static_cast<Eigen::Index>(i));
        for (std::size_t k = 0; k < m; ++k) gg[k][i] += Gg[k](b.r, b.o) * sel(static_cast<Eigen::Index>(i));
      }
    }
    const Eigen::VectorXd res = kkt_residual(x, gf, gg, vc, p.problem, 1e-3, lambda);
    if (res.lpNorm<Eigen::Infinity>() < best.chi) best = {res.lpNorm<Eigen::Infinity>(), res};
    if (m == 0) break;  // no multipliers to alternate with
  }
  return best;
}

// Every matched candidate, not only those within a radius: the programme
// decides which can overtake within its own radius.
PeakLinearisation peak_linearisation(const PeakFlights& pf, const Eigen::MatrixXd& Yc,
                                     const OutputGradients& og) {
  PeakLinearisation lin;
  if (Yc.cols() != 2) return lin;
  lin.blocks = peak_blocks(pf, Yc.rows(), kInf);
  if (!lin.blocks.empty()) lin.grads = og;
  return lin;
}

// The minimax linear programme of one peak step: within |d|_inf <= radius in
// the box, minimise the linearised merit
//   f + sum_b Wf_b dR_b(d) + mu sum_k max(0, g_k + sum_b Wg_kb dR_b(d)),
// dR_b(d) = max_j (P_j + p_j d) - P_0 - (min_l (Q_l + q_l d) - Q_0),
// with epigraph variables u_b >= P_j + p_j d and l_b <= Q_l + q_l d for every
// block whose objective and constraint weights are all >= 0 (where the
// programme is convex); any other block keeps its current extremes
// (linearised). Returns the step and the model merit at it (NaN if a
// coefficient is not finite or the solver failed).
struct PeakStep {
  std::vector<double> x;
  double merit = std::numeric_limits<double>::quiet_NaN();
};

// Whether a candidate peak `gap` below (above) the extreme of its side can
// overtake it for some step d in [lo, hi]: max_d diff . d >= gap, diff the
// candidate's gradient minus the extreme's (signed so that a positive diff . d
// closes the gap). One that cannot is implied by the extreme's row everywhere
// in the box, so it is never a row of the programme. The margin keeps rows
// that touch within rounding.
bool can_overtake(double gap, const Eigen::VectorXd& diff, const Eigen::VectorXd& lo,
                  const Eigen::VectorXd& hi) {
  const double reach = diff.cwiseMax(0.0).dot(hi) + diff.cwiseMin(0.0).dot(lo);
  return !(gap > reach + 1e-12 * (1.0 + std::abs(gap)));
}

// A candidate peak's row, kept out of the programme until the solution
// violates it: P_j + p_j d <= u_b (side +1) or Q_l + q_l d >= l_b (side -1).
struct PendingRow {
  int col = 0;  // u_b or l_b
  int side = 1;
  const Eigen::VectorXd* grad = nullptr;
  double value = 0.0;
};
// A pending row is added when the solution violates it by more than this
// (relative to 1 + |value| [deg]): far below the programme's own feasibility
// tolerance (GLPK's 1e-7), so the final solution satisfies every row as the
// full programme's would.
constexpr double kRowViolation = 1e-9;
// Rounds of row generation; each adds every violated row, so the count is
// bounded by the candidates, and in practice a few rounds end it.
constexpr int kMaxRowRounds = 100;
// Below this a coefficient is rounding of a difference quotient; it would
// only worsen the programme's scaling.
constexpr double kCoefficientFloor = 1e-10;

// Adds a candidate's row, P + p d - u <= 0 (side +1) or Q + q d - l >= 0
// (side -1), without its coefficients; returns its number.
int add_candidate_row(glp_prob* lp, const PendingRow& r) {
  const int row = glp_add_rows(lp, 1);
  if (r.side > 0) {
    glp_set_row_bnds(lp, row, GLP_UP, 0.0, -r.value);
  } else {
    glp_set_row_bnds(lp, row, GLP_LO, -r.value, 0.0);
  }
  return row;
}

// Solves the loaded programme, adding each pending row its solution violates
// (row generation, warm-started), until none is; the step clamped to its box
// and the model merit (constant + the programme's objective). An empty step
// when the solver fails or the rounds run out.
PeakStep solve_with_row_generation(glp_prob* lp, std::vector<PendingRow>& pending,
                                   const std::vector<double>& xc, const Eigen::VectorXd& lo_d,
                                   const Eigen::VectorXd& hi_d, double constant) {
  const int n = static_cast<int>(xc.size());
  PeakStep out;
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  // No presolve: each round starts from the last round's basis, which stays
  // valid (a new row's slack enters it) and dual feasible, so the dual simplex
  // only repairs the new rows' violations.
  parm.presolve = GLP_OFF;
  parm.meth = GLP_DUALP;  // the dual simplex, primal if it fails
  // A bound on a degenerate programme's cycling: one that does not solve in
  // this many iterations is given up (no step). An iteration count, not a time
  // limit: a time limit made the step depend on the machine's speed and load.
  parm.it_lim = 20000;
  std::vector<int> ind(static_cast<std::size_t>(n) + 2);
  std::vector<double> val(static_cast<std::size_t>(n) + 2);
  std::vector<double> d(static_cast<std::size_t>(n));
  for (int round = 0;; ++round) {
    glp_scale_prob(lp, GLP_SF_AUTO);
    if (glp_simplex(lp, &parm) != 0 || glp_get_status(lp) != GLP_OPT) return out;
    for (int i = 0; i < n; ++i) d[static_cast<std::size_t>(i)] = glp_get_col_prim(lp, i + 1);
    std::size_t added = 0;
    for (std::size_t q = 0; q < pending.size();) {
      const PendingRow& r = pending[q];
      double lhs = r.value - glp_get_col_prim(lp, r.col);
      for (int i = 0; i < n; ++i) lhs += (*r.grad)(i) * d[static_cast<std::size_t>(i)];
      if (!(r.side * lhs > kRowViolation * (1.0 + std::abs(r.value)))) {
        ++q;
        continue;
      }
      const int row = add_candidate_row(lp, r);
      int len = 0;
      for (int i = 0; i < n; ++i) {
        if (!(std::abs((*r.grad)(i)) >= kCoefficientFloor)) continue;
        ++len;
        ind[static_cast<std::size_t>(len)] = i + 1;
        val[static_cast<std::size_t>(len)] = (*r.grad)(i);
      }
      ++len;
      ind[static_cast<std::size_t>(len)] = r.col;
      val[static_cast<std::size_t>(len)] = -1.0;
      glp_set_mat_row(lp, row, len, ind.data(), val.data());
      pending[q] = pending.back();
      pending.pop_back();
      ++added;
    }
    if (added == 0) break;
    if (round + 1 >= kMaxRowRounds) return out;
  }
  out.x = xc;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    // Clamped to the programme's bounds: the simplex may leave them by its
    // feasibility tolerance.
    out.x[ui] = std::clamp(xc[ui] + std::clamp(d[ui], lo_d(i), hi_d(i)), 0.0, 1.0);
  }
  out.merit = constant + glp_get_obj_val(lp);
  if (std::getenv("GSASHAPE_DEBUG_TR")) {
    std::fprintf(stderr, "TR peak LP rows %d pending %zu\n", glp_get_num_rows(lp), pending.size());
  }
  return out;
}

PeakStep solve_peak_lp(const PeakLinearisation& lin, const std::vector<double>& xc,
                       const Values& vc, const DesignProblem& problem, double mu, double radius) {
  const int n = static_cast<int>(xc.size());
  const std::size_t m = problem.constraints.size();
  glp_term_out(GLP_OFF);  // GLPK prints to stdout, which carries the command's JSON
  glp_prob* lp = glp_create_prob();
  // The problem and GLPK's per-thread environment go on every return: nothing
  // of GLPK outlives the call (so no allocation of it is left at exit either).
  struct Guard {
    glp_prob* p;
    ~Guard() {
      glp_delete_prob(p);
      glp_free_env();
    }
  } guard{lp};
  glp_set_obj_dir(lp, GLP_MIN);
  // Columns: d (1..n), then u_b, l_b of the convex blocks, then the slacks s_k.
  glp_add_cols(lp, n);
  Eigen::VectorXd lo_d(n), hi_d(n);  // the step's box: lo <= 0 <= hi (xc is in the box)
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double lo = std::max(-radius, -xc[ui]), hi = std::min(radius, 1.0 - xc[ui]);
    lo_d(i) = lo;
    hi_d(i) = hi;
    if (hi > lo) {
      glp_set_col_bnds(lp, i + 1, GLP_DB, lo, hi);
    } else {
      glp_set_col_bnds(lp, i + 1, GLP_FX, 0.0, 0.0);
    }
  }
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  bool finite = lin.grads.f.allFinite() && std::isfinite(mu) && std::isfinite(vc.f);
  for (const auto& g : lin.grads.g) finite = finite && g.allFinite();
  for (double c : vc.c) finite = finite && std::isfinite(c);
  auto kept = [](double v) { return std::abs(v) >= kCoefficientFloor; };
  auto put = [&](int row, int col, double v) {
    finite = finite && std::isfinite(v);
    if (!kept(v)) return;
    ia.push_back(row);
    ja.push_back(col);
    ar.push_back(v);
  };
  // dR_b as a sparse row: coefficients on d and on (u_b, l_b) or a d-only linear form.
  struct Term {
    int u = 0, l = 0;       // columns of u_b and l_b (0: none)
    double shift = 0.0;     // -(P_0 - Q_0) when u, l exist
    Eigen::VectorXd dlin;   // d-coefficients otherwise
  };
  std::vector<Term> terms(lin.blocks.size());
  std::vector<PendingRow> pending;
  std::vector<double> dobj(static_cast<std::size_t>(n), 0.0);
  double constant = vc.f;
  for (std::size_t b = 0; b < lin.blocks.size(); ++b) {
    const PeakBlock& blk = lin.blocks[b];
    const double w = lin.grads.f(blk.r, blk.o);
    Term& t = terms[b];
    // The epigraph is exact only where every use of R_b has a non-negative
    // weight (a bound u_b >= max pushed down from everywhere); elsewhere the
    // programme could raise u_b to buy a constraint, so R_b keeps its extremes.
    if (convex_block(lin, blk)) {
      t.u = glp_add_cols(lp, 2);
      t.l = t.u + 1;
      glp_set_col_bnds(lp, t.u, GLP_FR, 0.0, 0.0);
      glp_set_col_bnds(lp, t.l, GLP_FR, 0.0, 0.0);
      glp_set_obj_coef(lp, t.u, w);
      glp_set_obj_coef(lp, t.l, -w);
      t.shift = -(blk.max.values.front() - blk.min.values.front());
      constant += w * t.shift;
      // The extremes' rows now; a candidate's only once a solution violates it
      // (row generation: most of the ~2,400 candidates never bind).
      for (int side : {1, -1}) {
        const PeakSide& ps = side > 0 ? blk.max : blk.min;
        const int col = side > 0 ? t.u : t.l;
        for (std::size_t j = 0; j < ps.grads.size(); ++j) {
          for (double v : ps.grads[j]) finite = finite && std::isfinite(v);
          const PendingRow r{col, side, &ps.grads[j], ps.values[j]};
          if (j == 0) {
            const int row = add_candidate_row(lp, r);
            for (int i = 0; i < n; ++i) put(row, i + 1, ps.grads[j](i));
            put(row, col, -1.0);
          } else if (can_overtake(side * (ps.values.front() - ps.values[j]),
                                  side * (ps.grads[j] - ps.grads.front()), lo_d, hi_d)) {
            pending.push_back(r);
          }
        }
      }
    } else {
      t.dlin = blk.max.grads.front() - blk.min.grads.front();
      for (int i = 0; i < n; ++i) dobj[static_cast<std::size_t>(i)] += w * t.dlin(i);
    }
  }
  for (int i = 0; i < n; ++i) glp_set_obj_coef(lp, i + 1, dobj[static_cast<std::size_t>(i)]);
  // The constraints, each with its slack: g_k + sum_b Wg_kb dR_b - s_k <= 0.
  for (std::size_t k = 0; k < m; ++k) {
    const double g0 = problem.constraints[k].excess(vc.c[k]);
    const int s_col = glp_add_cols(lp, 1);
    glp_set_col_bnds(lp, s_col, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(lp, s_col, mu);
    const int row = glp_add_rows(lp, 1);
    double rhs = -g0;
    std::vector<double> dcoef(static_cast<std::size_t>(n), 0.0);
    for (std::size_t b = 0; b < lin.blocks.size(); ++b) {
      const double w = lin.grads.g[k](lin.blocks[b].r, lin.blocks[b].o);
      const Term& t = terms[b];
      if (t.u != 0) {
        put(row, t.u, w);
        put(row, t.l, -w);
        rhs -= w * t.shift;
      } else {
        for (int i = 0; i < n; ++i) dcoef[static_cast<std::size_t>(i)] += w * t.dlin(i);
      }
    }
    for (int i = 0; i < n; ++i) put(row, i + 1, dcoef[static_cast<std::size_t>(i)]);
    put(row, s_col, -1.0);
    glp_set_row_bnds(lp, row, GLP_UP, 0.0, rhs);
  }
  for (const auto& blk : lin.blocks) {
    for (double v : blk.max.values) finite = finite && std::isfinite(v);
    for (double v : blk.min.values) finite = finite && std::isfinite(v);
  }
  if (!finite) return {};
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  return solve_with_row_generation(lp, pending, xc, lo_d, hi_d, constant);
}

// The first-order measurements at a centre: the node Jacobian (by_differences
// or by_sensitivities below), the KKT residual of its gradients with their
// multipliers, and the peak measure.
struct Measured {
  std::string failure;  // empty on success
  std::vector<Eigen::MatrixXd> D;
  Eigen::VectorXd residual;
  std::vector<double> lambda;
  PeakMeasure peaks;
  PeakLinearisation linear;  // empty blocks: no peaks model, or a peak structure missing
  int extra_estimates = 0;   // estimates to count beyond the flights flown
};

using FlyFn = std::function<NodeEstimator::Runs(const std::vector<std::vector<double>>&,
                                                const ShapedModel&)>;

// The Jacobian's flights at a centre: dY/dx per box parameter and, with a
// peaks model, the peaks' flights that give their gradients.
struct JacobianFlights {
  std::string failure;  // empty on success
  std::vector<Eigen::MatrixXd> D;
  std::optional<PeakFlights> peaks;
  int extra_estimates = 0;  // estimates to count beyond the flights flown
};

// Forward differences: n probes in one batch (with the peaks model, the centre
// once more, for its peaks).
JacobianFlights by_differences(const Problem& p, const std::vector<double>& xc,
                               const Eigen::MatrixXd& Yc, const ShapedModel& peaks_model,
                               const FlyFn& fly) {
  const std::size_t n = xc.size();
  const double fd = p.options.fd_step;
  std::vector<std::vector<double>> probes;
  std::vector<double> steps;
  for (std::size_t i = 0; i < n; ++i) {
    auto xi = xc;
    const double h = xi[i] + fd <= 1.0 ? fd : -fd;
    xi[i] += h;
    probes.push_back(xi);
    steps.push_back(h);
  }
  // The centre with its peaks: the same flights, so its ranges are Yc's.
  const bool peaks = static_cast<bool>(peaks_model);
  if (peaks) probes.push_back(xc);
  const auto runs = fly(probes, peaks_model);
  JacobianFlights j;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (!runs.failures[i].empty()) {
      j.failure = "gradient flights: " + runs.failures[i];
      return j;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    j.D.push_back((runs.outputs[i].leftCols(Yc.cols()) - Yc) / steps[i]);
  }
  if (peaks) {
    j.peaks = PeakFlights{
        runs.outputs[n],
        {runs.outputs.begin(), runs.outputs.begin() + static_cast<std::ptrdiff_t>(n)},
        steps};
  }
  return j;
}

// Exact: one flight per node with forward sensitivities (options'
// peaks_sensitivity_model), written as the forward-difference probes they
// replace (probe i = centre + h d/dx_i, the peaks' times kept), so that
// everything downstream reads one layout. It costs what the n probes did, so
// it counts as them.
JacobianFlights by_sensitivities(const Problem& p, const std::vector<double>& xc,
                                 const Eigen::MatrixXd& Yc, const FlyFn& fly) {
  const std::size_t n = xc.size();
  const auto k = static_cast<Eigen::Index>(n);
  const auto runs = fly({xc}, p.options.peaks_sensitivity_model(p.param.jacobian(xc)));
  JacobianFlights j;
  if (!runs.failures[0].empty()) {
    j.failure = "gradient flights: " + runs.failures[0];
    return j;
  }
  const Eigen::MatrixXd& S = runs.outputs[0];
  const Eigen::MatrixXd centre = S.leftCols(static_cast<Eigen::Index>(kPeakColumns));
  const double h = p.options.fd_step;
  std::vector<Eigen::MatrixXd> probes(n, centre);
  for (Eigen::Index i = 0; i < k; ++i) {
    Eigen::MatrixXd D(Yc.rows(), Yc.cols());
    for (Eigen::Index o = 0; o < Yc.cols(); ++o) D.col(o) = S.col(range_sensitivity_column(o, i, k));
    auto& pr = probes[static_cast<std::size_t>(i)];
    pr.leftCols(Yc.cols()) += h * D;
    for (Eigen::Index slot = 0; slot < static_cast<Eigen::Index>(4 * kPeakCandidates); ++slot) {
      pr.col(3 + 2 * slot) += h * S.col(peak_sensitivity_column(slot, i, k));
    }
    j.D.push_back(std::move(D));
  }
  j.peaks = PeakFlights{centre, std::move(probes), std::vector<double>(n, h)};
  j.extra_estimates = static_cast<int>(n);
  return j;
}

Measured measure_at(const Problem& p, const std::vector<double>& xc, const Eigen::MatrixXd& Yc,
                    const Values& vc, const ShapedModel& peaks_model, const FlyFn& fly) {
  JacobianFlights j = peaks_model && p.options.peaks_sensitivity_model
                          ? by_sensitivities(p, xc, Yc, fly)
                          : by_differences(p, xc, Yc, peaks_model, fly);
  Measured m;
  m.extra_estimates = j.extra_estimates;
  if (!j.failure.empty()) {
    m.failure = std::move(j.failure);
    return m;
  }
  m.D = std::move(j.D);
  std::vector<double> gf;
  std::vector<std::vector<double>> gg;
  p.gradients(Yc, m.D, gf, gg);
  m.residual = kkt_residual(xc, gf, gg, vc, p.problem, 1e-3, m.lambda);
  if (j.peaks) {
    const OutputGradients og = output_gradients(p, Yc);
    m.peaks = peak_measure(p, xc, Yc, vc, *j.peaks, kBundleRadius, m.lambda, og);
    if (og.ok) m.linear = peak_linearisation(*j.peaks, Yc, og);
  }
  return m;
}

}  // namespace

namespace {

// One trust-region design: the state the phases share (see the header).
class TrustRegionRun {
 public:
  TrustRegionRun(const DesignProblem& problem, const NodeEstimator& estimator,
                 const SuperpositionModel& cheap, const OptimizerOptions& options)
      : problem(problem),
        options(options),
        p(problem, estimator, &cheap, options),
        n(p.param.size()),
        per(estimator.flights_per_estimate()),
        t_start(std::chrono::steady_clock::now()) {
    result.algorithm = DesignAlgorithm::kTrustRegion;
  }

  DesignResult run() {
    if (!p.cheap->failure().empty()) return fail(p.cheap->failure());
    if (!multi_start()) return result;
    if (!iterate()) return result;
    return finish();
  }

 private:
  const DesignProblem& problem;
  const OptimizerOptions& options;
  const Problem p;
  const std::size_t n;
  const std::size_t per;
  const std::chrono::steady_clock::time_point t_start;
  DesignResult result;
  int used = 0;
  bool budget_hit = false;
  std::vector<std::pair<double, double>> history;
  double mu = 0.0;
  std::size_t best = 0;
  int S = 0;
  std::vector<double> xc;
  Values vc;
  Eigen::MatrixXd Yc;
  std::string status;
  bool converged = false;
  double chi = std::numeric_limits<double>::quiet_NaN();

  double merit(const Values& v) const { return v.f + mu * v.violation; }

  // The residual of the peak measure at the last Jacobian's centre (empty: none).
  Eigen::VectorXd descent;
  bool need_jacobian = true;

  // Where the corrected cheap model stalls at a kink, a step along the
  // Goldstein descent direction (-descent, the least element of the sampled
  // subdifferential) of a few lengths around the sampling radius, flown in one
  // batch; the best is taken if it lowers the merit. True: moved (a new
  // Jacobian is due).
  bool bundle_step() {
    const double vmax = descent.size() ? descent.lpNorm<Eigen::Infinity>() : 0.0;
    if (!(vmax > 0.0) || used + kBundleTrials > options.max_evaluations) return false;
    std::vector<std::vector<double>> trials;
    for (int k = 0; k < kBundleTrials; ++k) {
      const double t = kBundleRadius * std::ldexp(2.0, -k) / vmax;
      std::vector<double> x = xc;
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = std::clamp(xc[i] - t * descent(static_cast<Eigen::Index>(i)), 0.0, 1.0);
      }
      trials.push_back(std::move(x));
    }
    descent = Eigen::VectorXd();
    const auto runs = fly(trials);
    int arg = -1;
    Values best_v;
    for (int k = 0; k < kBundleTrials; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (!runs.failures[uk].empty()) continue;
      const Values v = p.values(runs.outputs[uk]);
      if (!v.ok) continue;
      note(v, used - kBundleTrials + k + 1);
      if (merit(v) < (arg < 0 ? merit(vc) : merit(best_v))) arg = k, best_v = v;
    }
    if (arg < 0) return false;
    xc = trials[static_cast<std::size_t>(arg)];
    vc = best_v;
    Yc = runs.outputs[static_cast<std::size_t>(arg)];
    need_jacobian = true;
    ++result.bundle_steps;
    return true;
  }

  // The peaks' linearisation at the current centre (empty blocks: none).
  PeakLinearisation linear;

  // The curvature metric of the curved candidate: the Hessian of the cheap
  // model's Lagrangian at the centre, sum_b W_b d2R_b, by central differences
  // of its exact gradients (2n cheap evaluations, microseconds per node),
  // with eigenvalues floored to keep it positive definite. The cheap model's
  // values are far off, but its curvature along the peak steps was within a
  // factor 1.6 of the flights' on the paper's problem (2026-12-24), and
  // curvature_scale corrects it from every trial.
  std::optional<Eigen::MatrixXd> cheap_curvature() const {
    constexpr double kStep = 2e-3;   // box units: ~7 ms of impulse time, beyond the grid's hops
    constexpr double kFloor = 1e-3;  // of the largest eigenvalue
    // The Lagrangian's weights: the objective's plus the multipliers' of the
    // constraints (their own curvature in the node outputs is left to
    // curvature_scale).
    Eigen::MatrixXd W = linear.grads.f;
    for (std::size_t k = 0; k < linear.grads.g.size() && k < lambda.size(); ++k) {
      W += lambda[k] * linear.grads.g[k];
    }
    auto grad = [&](const std::vector<double>& x) {
      const Linearised l = p.cheap_at(x, true);
      Eigen::VectorXd g(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) {
        g(static_cast<Eigen::Index>(i)) = W.cwiseProduct(l.D[i]).sum();
      }
      return g;
    };
    Eigen::MatrixXd H(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> xp = xc, xm = xc;
      xp[i] = std::min(1.0, xc[i] + kStep);
      xm[i] = std::max(0.0, xc[i] - kStep);
      H.col(static_cast<Eigen::Index>(i)) = (grad(xp) - grad(xm)) / (xp[i] - xm[i]);
    }
    H = (0.5 * (H + H.transpose())).eval();
    if (!H.allFinite()) return std::nullopt;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
    const double top = es.eigenvalues().cwiseAbs().maxCoeff();
    if (!(top > 0.0)) return std::nullopt;
    const Eigen::VectorXd lam = es.eigenvalues().cwiseMax(kFloor * top);
    return Eigen::MatrixXd(es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose());
  }

  // One trial of a peak step: the point, the model's predicted decrease,
  // and for the curved model its linear part and the metric's quadratic part.
  struct Candidate {
    bool curved = false;
    std::vector<double> x;
    double predicted = 0.0, step = 0.0, linear_decrease = 0.0, quadratic = 0.0;
  };

  // The linear programme's candidate at peak_radius (none if it predicts no decrease).
  std::optional<Candidate> lp_candidate() const {
    const PeakStep st = solve_peak_lp(linear, xc, vc, problem, mu, peak_radius);
    Candidate c;
    c.predicted = merit(vc) - st.merit;
    if (!(c.predicted > 1e-12 * (1.0 + std::abs(merit(vc))))) return std::nullopt;
    c.x = st.x;
    for (std::size_t i = 0; i < n; ++i) c.step = std::max(c.step, std::abs(c.x[i] - xc[i]));
    return c;
  }

  // The curved model's candidate: its radius imposed by a Levenberg shift nu
  // of the metric (doubled until the step fits), then clamped into the box.
  std::optional<Candidate> curved_candidate(const Eigen::MatrixXd& H) const {
    const auto N = static_cast<Eigen::Index>(n);
    const Eigen::MatrixXd M = curvature_scale * H;
    CurvedPenalty penalty;
    penalty.mu = mu;
    for (std::size_t k = 0; k < problem.constraints.size(); ++k) {
      penalty.g0.push_back(problem.constraints[k].excess(vc.c[k]));
    }
    const CurvedStep st = solve_curved(linear, M, penalty, curved_radius);
    if (std::getenv("GSASHAPE_DEBUG_TR")) {
      std::fprintf(stderr, "TR curved solve nu %.3g size %d predicted %.3g gap %.3g\n", st.nu,
                   static_cast<int>(st.d.size()), st.predicted, st.gap);
    }
    if (!st.d.size() || !st.d.allFinite()) return std::nullopt;
    Candidate c;
    c.curved = true;
    c.x = xc;
    Eigen::VectorXd d(N);
    for (std::size_t i = 0; i < n; ++i) {
      const auto ei = static_cast<Eigen::Index>(i);
      c.x[i] = std::clamp(xc[i] + st.d(ei), 0.0, 1.0);
      d(ei) = c.x[i] - xc[i];
    }
    c.step = d.lpNorm<Eigen::Infinity>();
    const Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(N, N);
    c.linear_decrease = curved_model(linear, Z, Eigen::VectorXd::Zero(N), penalty) -
                        curved_model(linear, Z, d, penalty);
    c.quadratic = 0.5 * d.dot(M * d);
    c.predicted = c.linear_decrease - c.quadratic;
    if (!(c.predicted > 1e-12 * (1.0 + std::abs(merit(vc))))) return std::nullopt;
    return c;
  }

  // Peak steps at the current centre: the minimax linear programme of the
  // peaks (Madsen's trust-region method, exact to first order at the kinks,
  // where the corrected cheap model is not) and the same linearisation with
  // the cheap model's curvature (solve_curved). Both trials are flown in one
  // batch; each is judged by its own ratio of actual to predicted decrease
  // (taken at a tenth), each model keeps its own radius, and the larger
  // accepted decrease moves the centre.
  // Measured on the paper's problem (docs/benchmarks.md): the programme alone
  // crawls, since the peaks' curvature undoes its corner steps; the curved
  // steps carry the run to the KKT test; on piecewise-linear peaks the
  // programme's step is exact. True: moved (a new Jacobian is due).
  bool peak_step() {
    if (linear.blocks.empty()) return false;
    const std::optional<Eigen::MatrixXd> H =
        options.curved_steps ? cheap_curvature() : std::nullopt;
    // A radius that failed at an earlier centre is not carried below a few
    // minimum radii: a new centre gets a new chance.
    if (peak_radius < options.min_radius) peak_radius = 16.0 * options.min_radius;
    if (curved_radius < options.min_radius) curved_radius = 16.0 * options.min_radius;
    while (true) {
      std::vector<Candidate> trials;
      if (peak_radius >= options.min_radius) {
        if (auto c = lp_candidate()) trials.push_back(std::move(*c));
      }
      if (H && curved_radius >= options.min_radius) {
        if (auto c = curved_candidate(*H)) trials.push_back(std::move(*c));
      }
      if (trials.empty() || used + static_cast<int>(trials.size()) > options.max_evaluations) {
        return false;
      }
      std::vector<std::vector<double>> xs;
      for (const auto& c : trials) xs.push_back(c.x);
      const auto runs = fly(xs);
      const double phi_c = merit(vc);
      int best = -1;
      double best_decrease = 0.0;
      std::vector<Values> vs;
      for (std::size_t k = 0; k < trials.size(); ++k) {
        // A failed flight or estimate ends the design, as for any trial (the
        // caller sees `failed`): never skipped silently.
        if (!runs.failures[k].empty()) {
          fail("peak-step trial flights: " + runs.failures[k]);
          return false;
        }
        vs.push_back(p.values(runs.outputs[k]));
        if (!vs.back().ok) {
          fail(vs.back().estimate.message);
          return false;
        }
        note(vs.back(), used - static_cast<int>(trials.size()) + static_cast<int>(k) + 1);
        const Candidate& c = trials[k];
        const double actual = phi_c - merit(vs.back());
        const double rho = actual / c.predicted;
        double& radius_k = c.curved ? curved_radius : peak_radius;
        if (c.curved) {
          // The flights' curvature along the step against the metric's: the
          // metric is rescaled by their ratio, damped by a square root and
          // kept within [1/4, 4] per trial.
          const double observed = c.linear_decrease - actual;
          const double ratio = observed > 0.0 && c.quadratic > 0.0 ? observed / c.quadratic : 0.25;
          curvature_scale *= std::sqrt(std::clamp(ratio, 0.25, 4.0));
        }
        if (std::getenv("GSASHAPE_DEBUG_TR")) {
          std::fprintf(stderr, "TR %s step radius %.3g step %.3g predicted %.3g actual %.3g\n",
                       c.curved ? "curved" : "peak", radius_k, c.step, c.predicted, actual);
        }
        if (rho >= 0.1) {
          if (rho >= 0.75 && c.step >= 0.8 * radius_k) radius_k = std::min(1.0, 2.0 * radius_k);
          if (actual > best_decrease) best = static_cast<int>(k), best_decrease = actual;
        } else {
          radius_k = 0.25 * c.step;
        }
      }
      if (best >= 0) {
        const auto b = static_cast<std::size_t>(best);
        xc = trials[b].x;
        vc = vs[b];
        Yc = runs.outputs[b];
        linear = {};
        need_jacobian = true;
        ++(trials[b].curved ? result.curved_steps : result.peak_steps);
        return true;
      }
    }
  }

  // The radii of the two peak steps (kept between calls, like a trust radius).
  double peak_radius = kBundleRadius;
  double curved_radius = kBundleRadius;
  // Multiplies the cheap model's curvature; corrected by every curved trial.
  double curvature_scale = 1.0;
  // The constraints' multipliers at the last Jacobian (the curvature's weights).
  std::vector<double> lambda;
  // Full flights of several points in one batch.
  NodeEstimator::Runs fly(const std::vector<std::vector<double>>& xs,
                          const ShapedModel& model = {}) {
    // (model empty: the estimator's own)
    std::vector<dynamics::Shaper> shapers;
    for (const auto& x : xs) shapers.push_back(p.param.to_shaper(x));
    auto runs = model ? p.estimator.fly(shapers, model) : p.estimator.fly(shapers);
    used += static_cast<int>(xs.size());
    result.flights += per * xs.size();
    return runs;
  }
  // `count` is the evaluation this value came from: in a batch of k, the
  // values arrive with used - k + 1, ..., used, so progress counts up by one.
  void note(const Values& v, int count = -1) {
    history.emplace_back(v.f, std::max(0.0, v.worst));
    if (options.progress) options.progress(count < 0 ? used : count, v.f, std::max(0.0, v.worst));
  }
  DesignResult fail(const std::string& why) {
    result.status = "stopped: " + why;
    result.evaluations = used;
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    failed = true;
    return result;
  }
  bool failed = false;

  // 1. Multi-start on the zeroth-order corrected cheap model. False: failed.
  bool multi_start() {
    // 1. Multi-start on the zeroth-order corrected cheap model.
    std::vector<NamedStart> starts = design_starts(problem, options);
    if (options.max_evaluations < 2) {
      throw std::invalid_argument("max_evaluations = " + std::to_string(options.max_evaluations) +
                                  ": expected >= 2 (a start and its cheap step)");
    }
    // Two estimates per start: a small budget keeps the first starts (robust first).
    starts.resize(std::min(starts.size(), static_cast<std::size_t>(options.max_evaluations / 2)));
    S = static_cast<int>(starts.size());
    std::vector<std::vector<double>> x0;
    for (const auto& s : starts) x0.push_back(s.x);
    const auto start_runs = fly(x0);
    std::vector<Values> start_values(starts.size());
    for (std::size_t s = 0; s < starts.size(); ++s) {
      if (!start_runs.failures[s].empty()) {
        fail(starts[s].name + ": " + start_runs.failures[s]);
        return false;
      }
      start_values[s] = p.values(start_runs.outputs[s]);
      if (!start_values[s].ok) {
        fail(starts[s].name + ": " + start_values[s].estimate.message);
        return false;
      }
      note(start_values[s], used - S + static_cast<int>(s) + 1);
    }
    mu = 10.0 * (1.0 + std::abs(start_values[0].f));
    std::vector<std::vector<double>> x1(starts.size());
    {
      // Independent subproblems: one thread each, as many at once as there are cores.
      std::vector<std::future<std::vector<double>>> jobs;
      const unsigned width = std::max(1u, std::thread::hardware_concurrency());
      for (std::size_t s = 0; s < starts.size(); ++s) {
        if (jobs.size() >= width) {
          for (std::size_t k = s - jobs.size(), j = 0; j < jobs.size(); ++j, ++k) x1[k] = jobs[j].get();
          jobs.clear();
        }
        jobs.push_back(std::async(std::launch::async, [&, s] {
          Corrected model{&p, starts[s].x, start_runs.outputs[s] - p.cheap_at(starts[s].x, false).Y,
                          {}, mu};
          return solve_subproblem(model, 1.0).x;
        }));
      }
      for (std::size_t k = starts.size() - jobs.size(), j = 0; j < jobs.size(); ++j, ++k) x1[k] = jobs[j].get();
    }
    const auto cheap_runs = fly(x1);
    for (std::size_t s = 0; s < starts.size(); ++s) {
      StartSummary sum;
      sum.name = starts[s].name;
      sum.start_objective = start_values[s].f;
      sum.evaluations = 2;
      Values v1;
      if (cheap_runs.failures[s].empty()) v1 = p.values(cheap_runs.outputs[s]);
      const bool improved = v1.ok && merit(v1) < merit(start_values[s]);
      const Values& vs = improved ? v1 : start_values[s];
      if (v1.ok) note(v1, used - S + static_cast<int>(s) + 1);
      sum.status = improved ? "multi-start: improved by the corrected cheap model"
                            : "multi-start: the cheap model's step did not improve the start";
      sum.objective = vs.f;
      sum.max_violation = std::max(0.0, vs.worst);
      sum.history = {{start_values[s].f, std::max(0.0, start_values[s].worst)}};
      if (v1.ok) sum.history.emplace_back(v1.f, std::max(0.0, v1.worst));
      result.starts.push_back(sum);
      const bool better = xc.empty() || (vs.worst <= options.constraint_tolerance &&
                                         vc.worst > options.constraint_tolerance) ||
                          ((vs.worst <= options.constraint_tolerance) ==
                               (vc.worst <= options.constraint_tolerance) &&
                           merit(vs) < merit(vc));
      if (better) {
        best = s;
        xc = improved ? x1[s] : starts[s].x;
        vc = vs;
        Yc = improved ? cheap_runs.outputs[s] : start_runs.outputs[s];
      }
    }
    {
      auto [lo, hi] = std::minmax_element(
          result.starts.begin(), result.starts.end(),
          [](const StartSummary& a, const StartSummary& b) { return a.objective < b.objective; });
      result.start_spread = hi->objective - lo->objective;
    }
    return true;
  }

  // 2. and 3. The trust region from the best. The Jacobian correction C of the
  // cheap model is exact after a finite-difference Jacobian of full flights (n
  // estimates) and is kept up to date by Broyden's rank-one update from every
  // trial (one estimate each) in between; a fresh Jacobian is taken for the
  // stationarity test, after kBroydenSteps updates, or when the updated model
  // stops predicting progress.
  static constexpr int kBroydenSteps = 6;
  enum class Next { kGoOn, kStop, kFailed };
  double radius = 0.0;
  std::vector<std::pair<std::vector<double>, Eigen::VectorXd>> bundle;
  Corrected model;
  bool exact_here = false;  // a finite-difference Jacobian was taken at this centre
  int broyden = 0;
  double phi_last_jacobian = std::numeric_limits<double>::quiet_NaN();
  int stalled_cycles = 0;

  // Broyden: the correction's Jacobian takes up the model's miss at a flown
  // trial x (outputs Y), whether or not the step is taken.
  void broyden_update(const std::vector<double>& x, const Eigen::MatrixXd& Y) {
    const Eigen::MatrixXd miss = Y - model.at(x, false).Y;
    double ss = 0.0;
    for (std::size_t i = 0; i < n; ++i) ss += std::pow(x[i] - model.xc[i], 2);
    if (!(ss > 0.0)) return;
    for (std::size_t i = 0; i < n; ++i) model.C[i] += ((x[i] - model.xc[i]) / ss) * miss;
  }
  // A taken step to x (outputs Y): the value correction is exact again there,
  // the Jacobian's is an update, and a fresh Jacobian is due after
  // kBroydenSteps of them.
  void recentre(const std::vector<double>& x, const Eigen::MatrixXd& Y) {
    model.xc = x;
    model.B = Y - p.cheap_at(x, false).Y;
    chi = std::numeric_limits<double>::quiet_NaN();  // measured at the next Jacobian
    exact_here = false;
    need_jacobian = ++broyden >= kBroydenSteps;
  }

  // To the stopping test. False: failed.
  bool iterate() {
    radius = options.initial_radius;
    model = Corrected{&p, xc, {}, {}, mu};
    while (true) {
      if (need_jacobian) {
        const Next next = at_jacobian();
        if (next == Next::kFailed) return false;
        if (next == Next::kStop) break;
        if (need_jacobian) continue;  // a peak or bundle step moved the centre
      }
      const Next next = cheap_step();
      if (next == Next::kFailed) return false;
      if (next == Next::kStop) break;
    }
    return true;
  }

  // A Jacobian at the centre, the stationarity and stall tests, then a peak
  // step, or else the cheap model corrected to first order here (need_jacobian
  // false on return). kStop with `status` set, or on the budget.
  Next at_jacobian() {
    if (used + static_cast<int>(n) + (options.peaks_model ? 1 : 0) > options.max_evaluations) {
      budget_hit = true;
      return Next::kStop;
    }
    const Measured m = measure_at(p, xc, Yc, vc, options.peaks_model,
                                  [this](const auto& xs, const ShapedModel& model) {
                                    return fly(xs, model);
                                  });
    // A sensitivity flight per node costs what the n probes' flights did: the
    // budget and the flight count stay in those units.
    used += m.extra_estimates;
    result.flights += per * static_cast<std::size_t>(m.extra_estimates);
    if (!m.failure.empty()) {
      fail(m.failure);
      return Next::kFailed;
    }
    ++result.iterations;
    // Each centre contributes its least element: the peaks' one where there
    // is a peak structure (an element of that centre's subdifferential),
    // else the forward differences' residual.
    const bool peaked = std::isfinite(m.peaks.chi);
    bundle.emplace_back(xc, peaked ? m.peaks.residual : m.residual);
    chi = std::min(m.residual.lpNorm<Eigen::Infinity>(), bundle_measure(bundle, xc, kBundleRadius));
    descent = peaked ? m.peaks.residual : Eigen::VectorXd();
    linear = m.linear;
    if (peaked) chi = std::min(chi, m.peaks.chi);
    for (double l : m.lambda) mu = std::max(mu, 2.0 * l);
    lambda = m.lambda;
    if (std::getenv("GSASHAPE_DEBUG_TR")) {
      std::fprintf(stderr, "TR jacobian %d f %.6f chi %.4g radius %.3g used %d\n",
                   result.iterations, vc.f, chi, radius, used);
    }
    if (chi <= options.kkt_tolerance * (1.0 + std::abs(vc.f)) &&
        vc.worst <= options.constraint_tolerance) {
      converged = true;
      status = "converged: KKT residual below tolerance";
      return Next::kStop;
    }
    // A cycle (Jacobian to Jacobian) that bought less than stall_tolerance
    // of the merit is stalled; two in a row stop the run, since each
    // further cycle costs n estimates for less. One stalled cycle gets a
    // second chance from the peaks' programme or a bundle step.
    const double phi_now = merit(vc);
    const bool stalled =
        std::isfinite(phi_last_jacobian) &&
        phi_last_jacobian - phi_now < options.stall_tolerance * (1.0 + std::abs(phi_now));
    phi_last_jacobian = phi_now;
    stalled_cycles = stalled ? stalled_cycles + 1 : 0;
    const char* stall_status =
        "stopped: two trust-region cycles in a row improved the merit by less than "
        "stall_tolerance (KKT test not passed)";
    if (stalled_cycles >= 2) {
      status = stall_status;
      return Next::kStop;
    }
    // The peaks' minimax programme first: exact to first order at the
    // kinks, where the corrected cheap model is not.
    if (peak_step()) return Next::kGoOn;
    if (failed) return Next::kFailed;
    if (stalled) {
      if (bundle_step()) return Next::kGoOn;
      status = stall_status;
      return Next::kStop;
    }
    const Linearised lc = p.cheap_at(xc, true);
    model = Corrected{&p, xc, Yc - lc.Y, {}, mu};
    for (std::size_t i = 0; i < n; ++i) model.C.push_back(m.D[i] - lc.D[i]);
    exact_here = true;
    broyden = 0;
    need_jacobian = false;
    return Next::kGoOn;
  }

  // One step of the corrected cheap model within the radius: its minimum is
  // flown and taken on the ratio test (Broyden-updating the correction), and
  // the radius follows. kStop with `status` set, or on the budget.
  Next cheap_step() {
    model.mu = mu;
    const SubproblemResult sub = solve_subproblem(model, radius);
    const double phi_c = merit(vc);
    const double predicted = phi_c - sub.merit;
    double step = 0.0;
    for (std::size_t i = 0; i < n; ++i) step = std::max(step, std::abs(sub.x[i] - xc[i]));
    if (!(predicted > 1e-12 * (1.0 + std::abs(phi_c))) || step == 0.0) {
      // No predicted progress: an updated model may be stale; an exact one is not.
      if (!exact_here) {
        need_jacobian = true;
        return Next::kGoOn;
      }
      radius *= 0.25;
    } else {
      if (used + 1 > options.max_evaluations) {
        budget_hit = true;
        return Next::kStop;
      }
      const auto trial = fly({sub.x});
      if (!trial.failures[0].empty()) {
        fail("trial flights: " + trial.failures[0]);
        return Next::kFailed;
      }
      const Values vt = p.values(trial.outputs[0]);
      if (!vt.ok) {
        fail(vt.estimate.message);
        return Next::kFailed;
      }
      note(vt);
      broyden_update(sub.x, trial.outputs[0]);
      const double rho = (phi_c - merit(vt)) / predicted;
      if (rho >= 0.1) {
        recentre(sub.x, trial.outputs[0]);
        xc = sub.x;
        vc = vt;
        Yc = trial.outputs[0];
        if (rho >= 0.75 && step >= 0.8 * radius) radius = std::min(1.0, 2.0 * radius);
      } else {
        radius = 0.25 * step;
      }
    }
    if (radius < options.min_radius) {
      if (!exact_here) {
        // Stalled on an updated model: one exact Jacobian decides.
        need_jacobian = true;
        radius = options.min_radius * 4.0;
        return Next::kGoOn;
      }
      if (bundle_step()) {
        radius = options.initial_radius;
        return Next::kGoOn;
      }
      status = "stopped: trust radius below min_radius before the KKT test passed";
      return Next::kStop;
    }
    return Next::kGoOn;
  }

  DesignResult finish() {
    if (budget_hit) status = "stopped early: max_evaluations reached";
    result.starts[best].history.insert(result.starts[best].history.end(), history.begin(),
                                       history.end());
    result.starts[best].evaluations = used - 2 * (S - 1);
    result.shaper = p.param.to_shaper(xc);
    result.estimate = vc.estimate;
    result.objective = vc.f;
    result.constraint_values = vc.c;
    result.feasible = vc.worst <= options.constraint_tolerance;
    result.status = status;
    result.converged = converged;
    result.optimality = chi;
    result.kkt_threshold = options.kkt_tolerance * (1.0 + std::abs(vc.f));
    result.evaluations = used;
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return result;
  }
};

}  // namespace

DesignResult optimize_trust_region(const DesignProblem& problem, const NodeEstimator& estimator,
                                   const SuperpositionModel& cheap,
                                   const OptimizerOptions& options) {
  problem.validate();
  options.validate();
  if (cheap.points() != static_cast<std::size_t>(estimator.design().rows())) {
    throw std::invalid_argument("cheap model: " + std::to_string(cheap.points()) +
                                " points, expected the estimator's " +
                                std::to_string(estimator.design().rows()));
  }
  return TrustRegionRun(problem, estimator, cheap, options).run();
}

Stationarity stationarity_at(const DesignProblem& problem, const NodeEstimator& estimator,
                             const ShapedModel& peaks_model,
                             const dynamics::Shaper& shaper,
                             const OptimizerOptions& options) {
  problem.validate();
  options.validate();
  const Problem p(problem, estimator, nullptr, options);
  const std::vector<double> x = p.param.from_shaper(shaper);
  auto fly = [&](const std::vector<std::vector<double>>& xs, const ShapedModel& model) {
    std::vector<dynamics::Shaper> shapers;
    for (const auto& xi : xs) shapers.push_back(p.param.to_shaper(xi));
    return model ? estimator.fly(shapers, model) : estimator.fly(shapers);
  };
  const auto centre = fly({x}, {});
  if (!centre.failures[0].empty()) throw std::runtime_error("stationarity: " + centre.failures[0]);
  const Values v = p.values(centre.outputs[0]);
  if (!v.ok) throw std::runtime_error("stationarity: " + v.estimate.message);
  const Measured m = measure_at(p, x, centre.outputs[0], v, peaks_model, fly);
  if (!m.failure.empty()) throw std::runtime_error("stationarity: " + m.failure);
  Stationarity out;
  out.objective = v.f;
  out.kkt_residual = m.residual.lpNorm<Eigen::Infinity>();
  out.peak_measure = m.peaks.chi;
  out.threshold = options.kkt_tolerance * (1.0 + std::abs(v.f));
  out.estimates = x.size() + 1 + (peaks_model ? 1 : 0);
  return out;
}

}  // namespace gsashape::design
