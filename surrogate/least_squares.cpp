#include "surrogate/least_squares.hpp"

#include <Eigen/QR>
#include <SuiteSparseQR.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace gsashape::surrogate {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Largest singular value of the upper-triangular T by power iteration on T^T T.
// 50 iterations from a fixed start give 2-3 correct digits, plenty for a
// condition *estimate* used to refuse hopeless designs.
double sigma_max(const Eigen::MatrixXd& t) {
  Eigen::VectorXd v = Eigen::VectorXd::Ones(t.cols()).normalized();
  double s = 0.0;
  for (int it = 0; it < 50; ++it) {
    Eigen::VectorXd w =
        t.triangularView<Eigen::Upper>().transpose() * (t.triangularView<Eigen::Upper>() * v);
    const double n = w.norm();
    if (!(n > 0.0)) return 0.0;
    s = std::sqrt(n);
    v = w / n;
  }
  return s;
}

// RAII for cholmod objects.
struct Cholmod {
  cholmod_common cc;
  Cholmod() { cholmod_l_start(&cc); }
  ~Cholmod() { cholmod_l_finish(&cc); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
};

}  // namespace

std::string to_string(QrBackend backend) {
  switch (backend) {
    case QrBackend::kAuto:
      return "auto";
    case QrBackend::kHouseholder:
      return "householder";
    case QrBackend::kColPivHouseholder:
      return "colpiv";
    case QrBackend::kSuiteSparse:
      return "spqr";
  }
  return "?";
}

QrBackend qr_backend_from_string(const std::string& name) {
  for (QrBackend b : {QrBackend::kAuto, QrBackend::kHouseholder, QrBackend::kColPivHouseholder,
                      QrBackend::kSuiteSparse}) {
    if (to_string(b) == name) return b;
  }
  throw std::invalid_argument("solver = " + name + ": expected auto, householder, colpiv or spqr");
}

QrBackend choose_backend(const LeastSquaresOptions& options, Eigen::Index rows, Eigen::Index cols,
                         double density) {
  if (options.backend != QrBackend::kAuto) return options.backend;
  if (density <= options.sparse_density &&
      static_cast<double>(rows) * static_cast<double>(cols) >= options.sparse_min_entries) {
    return QrBackend::kSuiteSparse;
  }
  return QrBackend::kHouseholder;
}

void LeastSquaresOptions::validate() const {
  if (!(max_condition >= 1.0)) {
    throw std::invalid_argument("max_condition = " + std::to_string(max_condition) +
                                ": expected a condition number >= 1");
  }
  if (!(sparse_density >= 0.0 && sparse_density <= 1.0)) {
    throw std::invalid_argument("sparse_density = " + std::to_string(sparse_density) +
                                ": expected a fraction in [0, 1]");
  }
  if (!(sparse_min_entries >= 0.0)) {
    throw std::invalid_argument("sparse_min_entries = " + std::to_string(sparse_min_entries) +
                                ": expected a number of entries >= 0");
  }
}

LeastSquaresFactorization::LeastSquaresFactorization(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                                     const LeastSquaresOptions& options) {
  options.validate();
  const Eigen::Index n = a.rows(), p = a.cols();
  if (n < p || p == 0) {
    throw std::invalid_argument("runs = " + std::to_string(n) + ": expected at least " +
                                std::to_string(p) +
                                " (the number of basis terms) for least squares; lower the degree "
                                "or use a sparse method (lars, omp)");
  }
  if (!a.allFinite()) {
    throw std::invalid_argument("design: a non-finite entry: expected finite basis values");
  }
  report_.rows = n;
  report_.cols = p;
  const Eigen::Index nnz = (a.array() != 0.0).count();
  report_.density = static_cast<double>(nnz) / static_cast<double>(n * p);
  report_.backend = choose_backend(options, n, p, report_.density);
  // SPQR's default rank tolerance, 20 (m + n) eps max_j ||a_j||, used by every backend.
  const double max_col = a.colwise().norm().maxCoeff();
  const double tol = 20.0 * static_cast<double>(n + p) * kEps * max_col;
  perm_ = Eigen::VectorXi::LinSpaced(p, 0, static_cast<int>(p - 1));

  Eigen::MatrixXd r;
  switch (report_.backend) {
    case QrBackend::kAuto:
    case QrBackend::kHouseholder: {
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
      r = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
      Eigen::Index rank = 0;
      for (Eigen::Index k = 0; k < p; ++k) rank += std::abs(r(k, k)) > tol;
      report_.rank = rank;
      if (rank == p) q_ = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
      break;
    }
    case QrBackend::kColPivHouseholder: {
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
      qr.setThreshold(tol / std::max(max_col, std::numeric_limits<double>::min()));
      report_.rank = qr.rank();
      r = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
      perm_ = qr.colsPermutation().indices();
      if (report_.rank == p) q_ = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
      break;
    }
    case QrBackend::kSuiteSparse: {
      Cholmod cm;
      cholmod_sparse* as = cholmod_l_allocate_sparse(n, p, nnz, 1, 1, 0, CHOLMOD_REAL, &cm.cc);
      auto* col = static_cast<SuiteSparse_long*>(as->p);
      auto* row = static_cast<SuiteSparse_long*>(as->i);
      auto* val = static_cast<double*>(as->x);
      SuiteSparse_long k = 0;
      for (Eigen::Index j = 0; j < p; ++j) {
        col[j] = k;
        for (Eigen::Index i = 0; i < n; ++i) {
          if (a(i, j) != 0.0) {
            row[k] = i;
            val[k++] = a(i, j);
          }
        }
      }
      col[p] = k;
      cholmod_sparse *qs = nullptr, *rs = nullptr;
      SuiteSparse_long* e = nullptr;
      const SuiteSparse_long rank =
          SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, tol, p, as, &qs, &rs, &e, &cm.cc);
      cholmod_l_free_sparse(&as, &cm.cc);
      if (rank < 0) {
        throw std::runtime_error("SuiteSparseQR failed (status " + std::to_string(cm.cc.status) +
                                 ")");
      }
      report_.rank = rank;
      auto to_dense = [&](cholmod_sparse* s) {
        cholmod_dense* d = cholmod_l_sparse_to_dense(s, &cm.cc);
        Eigen::MatrixXd m = Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(d->x),
                                                        static_cast<Eigen::Index>(d->nrow),
                                                        static_cast<Eigen::Index>(d->ncol));
        cholmod_l_free_dense(&d, &cm.cc);
        return m;
      };
      if (rank == p) {
        q_ = to_dense(qs).leftCols(p);
        r = to_dense(rs).topRows(p);
      }
      if (e) {
        for (Eigen::Index j = 0; j < p; ++j) perm_[j] = static_cast<int>(e[j]);
        cholmod_l_free(p, sizeof(SuiteSparse_long), e, &cm.cc);
      }
      cholmod_l_free_sparse(&qs, &cm.cc);
      cholmod_l_free_sparse(&rs, &cm.cc);
      break;
    }
  }
  if (report_.rank < p) {
    report_.status = LeastSquaresStatus::kRankDeficient;
    std::ostringstream msg;
    msg << "design matrix " << n << " x " << p << " has numerical rank " << report_.rank << " < "
        << p << " terms (" << to_string(report_.backend)
        << " QR): the runs cannot identify every coefficient; use more or better-spread runs, "
           "a lower degree or a sparse method";
    report_.message = msg.str();
    report_.condition = std::numeric_limits<double>::infinity();
    q_.resize(0, 0);
    return;
  }
  finish(r, options);
}

void LeastSquaresFactorization::finish(const Eigen::Ref<const Eigen::MatrixXd>& r,
                                       const LeastSquaresOptions& options) {
  const Eigen::Index p = r.cols();
  r_inv_ = r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  trace_inverse_gram_ = r_inv_.squaredNorm();
  report_.condition = sigma_max(r) * sigma_max(r_inv_);
  leverage_ = q_.rowwise().squaredNorm();
  if (!(report_.condition <= options.max_condition)) {
    report_.status = LeastSquaresStatus::kIllConditioned;
    std::ostringstream msg;
    msg << "design matrix " << report_.rows << " x " << p << " has condition estimate "
        << report_.condition << " > " << options.max_condition
        << ": the coefficients would be dominated by rounding; use more runs or a lower degree";
    report_.message = msg.str();
  }
}

Eigen::MatrixXd LeastSquaresFactorization::solve(const Eigen::Ref<const Eigen::MatrixXd>& b) const {
  if (!ok())
    throw std::logic_error("least squares: solve() on a failed factorisation: " + report_.message);
  if (b.rows() != q_.rows()) {
    throw std::invalid_argument("values: " + std::to_string(b.rows()) + " rows: expected " +
                                std::to_string(q_.rows()) + " (one per run)");
  }
  const Eigen::MatrixXd y = r_inv_.triangularView<Eigen::Upper>() * (q_.transpose() * b);
  Eigen::MatrixXd x(y.rows(), y.cols());
  for (Eigen::Index k = 0; k < y.rows(); ++k) x.row(perm_[k]) = y.row(k);
  return x;
}

}  // namespace gsashape::surrogate
