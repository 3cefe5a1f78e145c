#include "surrogate/fit.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace gsashape::surrogate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Index constant_position(const PolynomialBasis& basis) {
  const auto c = basis.indices().find(MultiIndex(basis.dimension(), 0));
  if (!c) throw std::invalid_argument("basis: no constant term: expected the zero multi-index");
  return static_cast<Eigen::Index>(*c);
}

void check_values(const Eigen::Ref<const Eigen::MatrixXd>& values, Eigen::Index runs) {
  if (values.rows() != runs) {
    throw std::invalid_argument("values: " + std::to_string(values.rows()) +
                                " rows: expected one per run (" + std::to_string(runs) + ")");
  }
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      if (!std::isfinite(values(i, j))) {
        throw std::invalid_argument("values: run " + std::to_string(i) + ", output " +
                                    std::to_string(j) + " is not finite: expected finite values");
      }
    }
  }
}

double empirical_variance(const Eigen::Ref<const Eigen::VectorXd>& y) {
  const double n = static_cast<double>(y.size());
  return (y.array() - y.mean()).square().sum() / (n - 1.0);
}

double relative(double err, double var) {
  if (var > 0.0) return err / var;
  return err > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

}  // namespace

std::string to_string(FitMethod method) {
  switch (method) {
    case FitMethod::kProjection:
      return "projection";
    case FitMethod::kOls:
      return "ols";
    case FitMethod::kLars:
      return "lars";
    case FitMethod::kOmp:
      return "omp";
  }
  return "?";
}

FitMethod fit_method_from_string(const std::string& name) {
  for (FitMethod m : {FitMethod::kProjection, FitMethod::kOls, FitMethod::kLars, FitMethod::kOmp}) {
    if (to_string(m) == name) return m;
  }
  throw std::invalid_argument("method = " + name + ": expected projection, ols, lars or omp");
}

void FitOptions::validate() const {
  least_squares.validate();
  sparse.validate();
}

void AdaptiveOptions::validate() const {
  if (min_degree > max_degree) {
    throw std::invalid_argument("degree: min " + std::to_string(min_degree) + " > max " +
                                std::to_string(max_degree) + ": expected min <= max");
  }
  if (qnorms.empty()) throw std::invalid_argument("qnorms: empty: expected at least one q");
  for (double q : qnorms) {
    if (!(q > 0.0 && q <= 1.0)) {
      throw std::invalid_argument("qnorms = " + std::to_string(q) + ": expected 0 < q <= 1");
    }
  }
  if (patience == 0) throw std::invalid_argument("patience = 0: expected at least 1");
  fit.validate();
}

Fitter::Fitter(PolynomialBasis basis, const Eigen::Ref<const Eigen::MatrixXd>& points,
               FitOptions options)
    : basis_(std::move(basis)), options_(std::move(options)) {
  options_.validate();
  if (options_.method == FitMethod::kProjection) {
    throw std::invalid_argument(
        "method = projection: expected a quadrature rule (use the Fitter(basis, rule) "
        "constructor)");
  }
  psi_ = basis_.design_matrix(points);
  if (options_.method == FitMethod::kOls) {
    ls_.emplace(psi_, options_.least_squares);
  } else {
    sparse_.emplace(psi_, constant_position(basis_));
  }
}

Fitter::Fitter(PolynomialBasis basis, QuadratureRule rule) : basis_(std::move(basis)) {
  options_.method = FitMethod::kProjection;
  psi_ = basis_.design_matrix(rule.nodes);
  weights_ = std::move(rule.weights);
  constant_position(basis_);
}

const LeastSquaresReport& Fitter::report() const { return ls_ ? ls_->report() : default_report_; }

OutputFit Fitter::finish_regression(const PolynomialBasis& basis,
                                    const LeastSquaresFactorization& ls,
                                    const Eigen::Ref<const Eigen::MatrixXd>& psi,
                                    const Eigen::Ref<const Eigen::VectorXd>& y) const {
  OutputFit out;
  out.report = ls.report();
  if (!ls.ok()) {
    out.loo_error = out.empirical_error = kNaN;
    return out;
  }
  const Eigen::VectorXd c = ls.solve(y);
  const Eigen::VectorXd r = y - psi * c;
  const double n = static_cast<double>(psi.rows()), p = static_cast<double>(psi.cols());
  const double var = empirical_variance(y);
  out.empirical_error = relative(r.squaredNorm() / n, var);
  if (n > p) {
    const Eigen::ArrayXd loo = r.array() / (1.0 - ls.leverage().array()).max(1e-300);
    const double correction = n / (n - p) * (1.0 + ls.trace_inverse_gram());
    out.loo_error = relative(loo.square().mean() * correction, var);
  } else {
    out.loo_error = std::numeric_limits<double>::infinity();  // interpolation: no LOO information
  }
  out.expansion.emplace(basis, c);
  return out;
}

OutputFit Fitter::fit_one(const Eigen::Ref<const Eigen::VectorXd>& values) const {
  check_values(values, psi_.rows());
  switch (options_.method) {
    case FitMethod::kProjection: {
      OutputFit out;
      const Eigen::VectorXd c = psi_.transpose() * (weights_.array() * values.array()).matrix();
      const Eigen::VectorXd r = values - psi_ * c;
      const double mean = weights_.dot(values);
      const double var = weights_.dot((values.array() - mean).square().matrix());
      out.empirical_error = relative(weights_.dot(r.array().square().matrix()), var);
      if ((weights_.array() > 0.0).all()) {
        const Eigen::ArrayXd h = weights_.array() * psi_.rowwise().squaredNorm().array();
        out.loo_error = (h < 1.0 - 1e-12).all()
                            ? relative(weights_.dot((r.array() / (1.0 - h)).square().matrix()), var)
                            : std::numeric_limits<double>::infinity();
      } else {
        out.loo_error = kNaN;
      }
      out.report.rows = psi_.rows();
      out.report.cols = out.report.rank = psi_.cols();
      out.report.condition = kNaN;
      out.expansion.emplace(basis_, c);
      return out;
    }
    case FitMethod::kOls:
      return finish_regression(basis_, *ls_, psi_, values);
    case FitMethod::kLars:
    case FitMethod::kOmp: {
      const auto sel = sparse_->select(
          values, options_.method == FitMethod::kLars ? SparseMethod::kLars : SparseMethod::kOmp,
          options_.sparse);
      std::vector<std::size_t> positions(sel.columns.begin(), sel.columns.end());
      const PolynomialBasis sub = basis_.subset(positions);
      // Subset columns in the subset basis's graded order.
      Eigen::MatrixXd psi_sub(psi_.rows(), static_cast<Eigen::Index>(sub.size()));
      for (std::size_t k = 0; k < sub.size(); ++k) {
        psi_sub.col(static_cast<Eigen::Index>(k)) =
            psi_.col(static_cast<Eigen::Index>(*basis_.indices().find(sub.indices()[k])));
      }
      const LeastSquaresFactorization ls(psi_sub, options_.least_squares);
      return finish_regression(sub, ls, psi_sub, values);
    }
  }
  return {};
}

std::vector<OutputFit> Fitter::fit(const Eigen::Ref<const Eigen::MatrixXd>& values) const {
  check_values(values, psi_.rows());
  std::vector<OutputFit> out;
  out.reserve(static_cast<std::size_t>(values.cols()));
  for (Eigen::Index j = 0; j < values.cols(); ++j) out.push_back(fit_one(values.col(j)));
  return out;
}

Eigen::MatrixXd project(const PolynomialBasis& basis, const QuadratureRule& rule,
                        const Eigen::Ref<const Eigen::MatrixXd>& values) {
  check_values(values, rule.nodes.rows());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(basis.size()), values.cols());
  Eigen::VectorXd psi(static_cast<Eigen::Index>(basis.size()));
  for (Eigen::Index k = 0; k < rule.nodes.rows(); ++k) {
    basis.evaluate(rule.nodes.row(k).transpose(), psi);
    c.noalias() += (rule.weights[k] * psi) * values.row(k);
  }
  return c;
}

AdaptiveFit fit_adaptive(const std::vector<OrthonormalFamily>& families,
                         const Eigen::Ref<const Eigen::MatrixXd>& points,
                         const Eigen::Ref<const Eigen::MatrixXd>& values,
                         const AdaptiveOptions& options) {
  options.validate();
  const auto m = static_cast<std::size_t>(values.cols());
  AdaptiveFit best;
  best.outputs.resize(m);
  best.degree.assign(m, 0);
  best.qnorm.assign(m, 0.0);
  std::vector<double> best_loo(m, std::numeric_limits<double>::infinity());
  for (double q : options.qnorms) {
    // Stall counting is per q-norm: a rise is relative to this q's best so far.
    std::vector<unsigned> rises(m, 0);
    std::vector<double> run_best(m, std::numeric_limits<double>::infinity());
    for (unsigned p = options.min_degree; p <= options.max_degree; ++p) {
      PolynomialBasis basis(families, MultiIndexSet::hyperbolic(families.size(), p, q));
      if (options.fit.method == FitMethod::kOls &&
          static_cast<Eigen::Index>(basis.size()) >= points.rows()) {
        break;  // no more runs than terms: OLS cannot go higher
      }
      const Fitter fitter(std::move(basis), points, options.fit);
      const auto fits = fitter.fit(values);
      bool all_stalled = true;
      for (std::size_t j = 0; j < m; ++j) {
        const double loo =
            fits[j].ok() ? fits[j].loo_error : std::numeric_limits<double>::infinity();
        if (fits[j].ok() && (loo < best_loo[j] || !best.outputs[j].ok())) {
          best_loo[j] = loo;
          best.outputs[j] = fits[j];
          best.degree[j] = p;
          best.qnorm[j] = q;
        }
        if (loo < run_best[j]) {
          run_best[j] = loo;
          rises[j] = 0;
        } else {
          ++rises[j];
        }
        if (rises[j] < options.patience) all_stalled = false;
      }
      if (all_stalled) break;
    }
  }
  for (std::size_t j = 0; j < m; ++j) {
    if (!best.outputs[j].ok()) {
      throw std::invalid_argument("runs = " + std::to_string(points.rows()) +
                                  ": expected enough well-spread runs for a degree-" +
                                  std::to_string(options.min_degree) + " basis (output " +
                                  std::to_string(j) + " could not be fitted)");
    }
  }
  return best;
}

Validation validate(const ChaosExpansion& expansion,
                    const Eigen::Ref<const Eigen::MatrixXd>& points,
                    const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (points.rows() != values.size() || values.size() < 2) {
    throw std::invalid_argument("values: " + std::to_string(values.size()) + " for " +
                                std::to_string(points.rows()) +
                                " points: expected one value per point and at least 2");
  }
  const Eigen::VectorXd pred = expansion.evaluate_rows(points);
  const double sse = (values - pred).squaredNorm();
  const double sst = (values.array() - values.mean()).square().sum();
  const double n = static_cast<double>(values.size());
  Validation v;
  v.relative_rmse = std::sqrt(sse / n) / std::sqrt(sst / n);
  v.q2 = 1.0 - sse / sst;
  return v;
}

MultiFit fit_outputs(const std::vector<OrthonormalFamily>& families,
                     const Eigen::Ref<const Eigen::MatrixXd>& points,
                     const Eigen::Ref<const Eigen::MatrixXd>& values, const FitRequest& request) {
  const auto outputs = static_cast<std::size_t>(values.cols());
  MultiFit out;
  if (request.rule != nullptr || request.degree >= 0) {
    if (request.degree < 0) {
      throw std::invalid_argument("degree = " + std::to_string(request.degree) +
                                  ": projection needs a degree >= 0");
    }
    const auto p = static_cast<unsigned>(request.degree);
    PolynomialBasis basis(families, MultiIndexSet::hyperbolic(families.size(), p, request.qnorm));
    const Fitter fitter = request.rule != nullptr
                              ? Fitter(std::move(basis), *request.rule)
                              : Fitter(std::move(basis), points, request.options);
    out.outputs = fitter.fit(values);
    out.degree.assign(outputs, p);
    return out;
  }
  AdaptiveOptions ao;
  ao.fit = request.options;
  ao.qnorms = {request.qnorm};
  auto a = fit_adaptive(families, points, values, ao);
  out.outputs = std::move(a.outputs);
  out.degree = std::move(a.degree);
  return out;
}

}  // namespace gsashape::surrogate
