#include "surrogate/sparse_regression.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace gsashape::surrogate {

SparseDesign::SparseDesign(const Eigen::Ref<const Eigen::MatrixXd>& psi, Eigen::Index constant)
    : constant_(constant) {
  const Eigen::Index n = psi.rows();
  if (n < 3) {
    throw std::invalid_argument("runs = " + std::to_string(n) +
                                ": expected at least 3 for sparse regression");
  }
  x_.resize(n, psi.cols() - 1);
  for (Eigen::Index j = 0, c = 0; j < psi.cols(); ++j) {
    if (j == constant) continue;
    Eigen::VectorXd col = psi.col(j).array() - psi.col(j).mean();
    const double norm = col.norm();
    // A column constant over the design cannot be told from the constant term.
    const bool degenerate = !(norm > 1e-12 * std::sqrt(static_cast<double>(n)) *
                                         std::max(1.0, psi.col(j).cwiseAbs().maxCoeff()));
    degenerate_.push_back(degenerate);
    x_.col(c) = degenerate ? Eigen::VectorXd::Zero(n)
                           : Eigen::VectorXd(col * (std::sqrt(static_cast<double>(n)) / norm));
    map_.push_back(j);
    ++c;
  }
}

void SparseOptions::validate() const {
  if (stall_steps == 0) {
    throw std::invalid_argument("stall_steps = 0: expected at least 1 step without improvement");
  }
}

SparseDesign::Selection SparseDesign::select(const Eigen::Ref<const Eigen::VectorXd>& y,
                                             SparseMethod method,
                                             const SparseOptions& options) const {
  options.validate();
  const Eigen::Index n = x_.rows(), p = x_.cols();
  const double dn = static_cast<double>(n);
  if (y.size() != n || !y.allFinite()) {
    throw std::invalid_argument("values: " + std::to_string(y.size()) + " entries: expected " +
                                std::to_string(n) + " finite values");
  }
  const Eigen::VectorXd yc = y.array() - y.mean();
  const double var = yc.squaredNorm() / (dn - 1.0);
  Eigen::Index kmax = std::min<Eigen::Index>(p, n - 2);
  if (options.max_terms > 0)
    kmax = std::min<Eigen::Index>(kmax, static_cast<Eigen::Index>(options.max_terms));

  Selection best;
  best.columns = {constant_};
  // Constant-only model: leverages 1/N, LOO = N/(N-1) * residual (exact), T = N/(N-1) (1 + 1/N).
  auto relative = [&](double loo) {
    if (var > 0.0) return loo / var;
    return loo > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  };
  {
    const double factor = dn / (dn - 1.0);
    const double loo = (yc.array() * factor).square().mean() * dn / (dn - 1.0) * (1.0 + 1.0 / dn);
    best.loo_error = relative(loo);
  }
  if (var == 0.0) return best;

  std::vector<Eigen::Index> active;
  std::vector<bool> used(degenerate_);
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(kmax, kmax);       // Cholesky of X_A^T X_A
  Eigen::MatrixXd linv = Eigen::MatrixXd::Zero(kmax, kmax);    // its inverse
  Eigen::MatrixXd z(kmax, n);                                  // L^-1 X_A^T
  Eigen::VectorXd t(kmax);                                     // L^-1 X_A^T y
  Eigen::VectorXd h = Eigen::VectorXd::Constant(n, 1.0 / dn);  // leverages incl. constant
  Eigen::VectorXd r = yc;                                      // OLS residual
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(n);               // LARS fit
  double trace_inv = 1.0 / dn;                                 // tr((Psi^T Psi)^-1)
  std::size_t since_best = 0;
  const double exact_fit = 1e-26 * yc.squaredNorm();  // residual at rounding level

  while (static_cast<Eigen::Index>(active.size()) < kmax) {
    const Eigen::VectorXd c =
        x_.transpose() * (method == SparseMethod::kLars ? Eigen::VectorXd(yc - mu) : r);
    // Candidates by decreasing |c|; take the first that is not collinear with the active set.
    Eigen::Index j = -1;
    const auto k = static_cast<Eigen::Index>(active.size());
    Eigen::VectorXd lrow;
    double d = 0.0;
    for (;;) {
      double cmax = -1.0;
      j = -1;
      for (Eigen::Index q = 0; q < p; ++q) {
        if (!used[q] && std::abs(c[q]) > cmax) {
          cmax = std::abs(c[q]);
          j = q;
        }
      }
      if (j < 0) break;
      Eigen::VectorXd g(k);
      for (Eigen::Index a = 0; a < k; ++a) g[a] = x_.col(active[a]).dot(x_.col(j));
      lrow = linv.topLeftCorner(k, k).triangularView<Eigen::Lower>() * g;
      const double d2 = dn - lrow.squaredNorm();
      used[j] = true;
      if (d2 > 1e-10 * dn) {
        d = std::sqrt(d2);
        break;
      }
      j = -1;  // collinear: excluded for good, try the next candidate
    }
    if (j < 0) break;
    // Extend L, L^-1, Z, t, leverages, residual and the trace by one column.
    l.row(k).head(k) = lrow.transpose();
    l(k, k) = d;
    const Eigen::RowVectorXd li =
        -(lrow.transpose() * linv.topLeftCorner(k, k).triangularView<Eigen::Lower>()) / d;
    linv.row(k).head(k) = li;
    linv(k, k) = 1.0 / d;
    const Eigen::RowVectorXd zk = (x_.col(j).transpose() - lrow.transpose() * z.topRows(k)) / d;
    z.row(k) = zk;
    t[k] = zk.dot(y);  // zk is orthogonal to the constant, so y or yc give the same
    h += zk.transpose().cwiseAbs2();
    r -= t[k] * zk.transpose();
    trace_inv += li.squaredNorm() + 1.0 / (d * d);
    active.push_back(j);

    const double terms = static_cast<double>(k + 2);  // active + constant
    const Eigen::ArrayXd loo_res = r.array() / (1.0 - h.array()).max(1e-300);
    const double correction = dn / (dn - terms) * (1.0 + trace_inv);
    const double loo = relative(loo_res.square().mean() * correction);
    best.path_loo.push_back(loo);
    if (loo < best.loo_error) {
      best.loo_error = loo;
      best.columns.assign(1, constant_);
      for (Eigen::Index a : active) best.columns.push_back(map_[a]);
      since_best = 0;
    } else if (++since_best >= options.stall_steps) {
      break;
    }
    if (r.squaredNorm() <= exact_fit) break;  // interpolating the data already

    if (method == SparseMethod::kLars) {
      // Equiangular direction of the active set, signs s = sign(c_A).
      const Eigen::Index ka = k + 1;
      const Eigen::VectorXd cc = x_.transpose() * (yc - mu);
      Eigen::VectorXd s(ka);
      for (Eigen::Index a = 0; a < ka; ++a) s[a] = cc[active[a]] >= 0 ? 1.0 : -1.0;
      const auto li_full = linv.topLeftCorner(ka, ka).triangularView<Eigen::Lower>();
      const Eigen::VectorXd w = li_full.transpose() * (li_full * s);
      const double aa = 1.0 / std::sqrt(s.dot(w));
      Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
      for (Eigen::Index a = 0; a < ka; ++a) u += (aa * w[a]) * x_.col(active[a]);
      const Eigen::VectorXd av = x_.transpose() * u;
      double cbig = 0.0;
      for (Eigen::Index a = 0; a < ka; ++a) cbig = std::max(cbig, std::abs(cc[active[a]]));
      double gamma = cbig / aa;
      for (Eigen::Index q = 0; q < p; ++q) {
        if (used[q]) continue;
        for (double g : {(cbig - cc[q]) / (aa - av[q]), (cbig + cc[q]) / (aa + av[q])}) {
          if (g > 1e-15 && g < gamma) gamma = g;
        }
      }
      mu += gamma * u;
    }
  }
  return best;
}

}  // namespace gsashape::surrogate
