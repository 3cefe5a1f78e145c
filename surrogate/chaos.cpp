#include "surrogate/chaos.hpp"

#include <stdexcept>
#include <string>

namespace gsashape::surrogate {

ChaosExpansion::ChaosExpansion(PolynomialBasis basis, Eigen::VectorXd coefficients)
    : basis_(std::move(basis)), coefficients_(std::move(coefficients)) {
  if (static_cast<std::size_t>(coefficients_.size()) != basis_.size()) {
    throw std::invalid_argument("coefficients: " + std::to_string(coefficients_.size()) +
                                " given: expected one per basis term (" +
                                std::to_string(basis_.size()) + ")");
  }
  const auto c = basis_.indices().find(MultiIndex(basis_.dimension(), 0));
  if (!c) throw std::invalid_argument("basis: no constant term: expected the zero multi-index");
  constant_ = *c;
}

double ChaosExpansion::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  return basis_.evaluate(z).dot(coefficients_);
}

Eigen::VectorXd ChaosExpansion::evaluate_rows(
    const Eigen::Ref<const Eigen::MatrixXd>& points) const {
  Eigen::VectorXd out(points.rows());
  Eigen::VectorXd psi(static_cast<Eigen::Index>(basis_.size()));
  for (Eigen::Index k = 0; k < points.rows(); ++k) {
    basis_.evaluate(points.row(k).transpose(), psi);
    out[k] = psi.dot(coefficients_);
  }
  return out;
}

double ChaosExpansion::mean() const { return coefficients_[static_cast<Eigen::Index>(constant_)]; }

template <class W>
double ChaosExpansion::weighted_sum(W&& weight) const {
  double s = 0.0;
  const auto& idx = basis_.indices();
  for (std::size_t j = 0; j < idx.size(); ++j) {
    if (j == constant_) continue;
    const double c = coefficients_[static_cast<Eigen::Index>(j)];
    s += weight(idx[j]) * c * c;
  }
  return s;
}

double ChaosExpansion::variance() const {
  return weighted_sum([](const MultiIndex&) { return 1.0; });
}

void ChaosExpansion::check_input(std::size_t input) const {
  if (input >= dimension()) {
    throw std::invalid_argument("input = " + std::to_string(input) + ": expected < " +
                                std::to_string(dimension()));
  }
}

void ChaosExpansion::check_mask(const std::vector<bool>& mask) const {
  if (mask.size() != dimension()) {
    throw std::invalid_argument("mask: length " + std::to_string(mask.size()) + ": expected " +
                                std::to_string(dimension()));
  }
}

namespace {
double ratio(double part, double total) { return total > 0.0 ? part / total : 0.0; }
}  // namespace

double ChaosExpansion::sobol_first(std::size_t input) const {
  check_input(input);
  std::vector<bool> mask(dimension(), false);
  mask[input] = true;
  return sobol_interaction(mask);
}

double ChaosExpansion::sobol_total(std::size_t input) const {
  check_input(input);
  std::vector<bool> mask(dimension(), false);
  mask[input] = true;
  return sobol_total(mask);
}

double ChaosExpansion::sobol_closed(const std::vector<bool>& mask) const {
  check_mask(mask);
  const double part = weighted_sum([&](const MultiIndex& a) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i] > 0 && !mask[i]) return 0.0;
    return 1.0;
  });
  return ratio(part, variance());
}

double ChaosExpansion::sobol_total(const std::vector<bool>& mask) const {
  check_mask(mask);
  const double part = weighted_sum([&](const MultiIndex& a) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i] > 0 && mask[i]) return 1.0;
    return 0.0;
  });
  return ratio(part, variance());
}

double ChaosExpansion::sobol_interaction(const std::vector<bool>& mask) const {
  check_mask(mask);
  const double part = weighted_sum([&](const MultiIndex& a) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if ((a[i] > 0) != mask[i]) return 0.0;
    return 1.0;
  });
  return ratio(part, variance());
}

double ChaosExpansion::shapley(std::size_t input) const {
  check_input(input);
  const double part = weighted_sum([&](const MultiIndex& a) {
    if (a[input] == 0) return 0.0;
    double support = 0.0;
    for (unsigned k : a) support += k > 0;
    return 1.0 / support;
  });
  return ratio(part, variance());
}

Eigen::VectorXd ChaosExpansion::sobol_first() const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(dimension()));
  for (std::size_t i = 0; i < dimension(); ++i) v[static_cast<Eigen::Index>(i)] = sobol_first(i);
  return v;
}

Eigen::VectorXd ChaosExpansion::sobol_total() const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(dimension()));
  for (std::size_t i = 0; i < dimension(); ++i) v[static_cast<Eigen::Index>(i)] = sobol_total(i);
  return v;
}

Eigen::VectorXd ChaosExpansion::shapley() const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(dimension()));
  for (std::size_t i = 0; i < dimension(); ++i) v[static_cast<Eigen::Index>(i)] = shapley(i);
  return v;
}

}  // namespace gsashape::surrogate
