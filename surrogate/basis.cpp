#include "surrogate/basis.hpp"

#include <stdexcept>
#include <string>

namespace gsashape::surrogate {

PolynomialBasis::PolynomialBasis(std::vector<OrthonormalFamily> families, MultiIndexSet indices)
    : families_(std::move(families)), indices_(std::move(indices)) {
  if (families_.size() != indices_.dimension()) {
    throw std::invalid_argument("families: " + std::to_string(families_.size()) +
                                " given: expected one per input (" +
                                std::to_string(indices_.dimension()) + ")");
  }
  offsets_.resize(families_.size());
  for (std::size_t i = 0; i < families_.size(); ++i) {
    const unsigned deg = indices_.max_degrees()[i];
    if (deg > families_[i].max_degree()) {
      throw std::invalid_argument("indices: degree " + std::to_string(deg) + " in input " +
                                  std::to_string(i) +
                                  ": expected <= " + std::to_string(families_[i].max_degree()));
    }
    offsets_[i] = scratch_size_;
    scratch_size_ += deg + 1;
  }
}

void PolynomialBasis::fill_univariate(const Eigen::Ref<const Eigen::VectorXd>& z,
                                      std::vector<double>& s) const {
  if (static_cast<std::size_t>(z.size()) != dimension()) {
    throw std::invalid_argument("point: length " + std::to_string(z.size()) + ": expected " +
                                std::to_string(dimension()));
  }
  s.resize(scratch_size_);
  for (std::size_t i = 0; i < families_.size(); ++i) {
    const unsigned deg = indices_.max_degrees()[i];
    families_[i].evaluate(z[i], deg, std::span<double>(s.data() + offsets_[i], deg + 1));
  }
}

void PolynomialBasis::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z,
                               Eigen::Ref<Eigen::VectorXd> out) const {
  std::vector<double> s;
  fill_univariate(z, s);
  for (std::size_t j = 0; j < indices_.size(); ++j) {
    const MultiIndex& a = indices_[j];
    double v = 1.0;
    for (std::size_t i = 0; i < a.size(); ++i) v *= s[offsets_[i] + a[i]];
    out[static_cast<Eigen::Index>(j)] = v;
  }
}

Eigen::VectorXd PolynomialBasis::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd out(static_cast<Eigen::Index>(size()));
  evaluate(z, out);
  return out;
}

Eigen::MatrixXd PolynomialBasis::design_matrix(
    const Eigen::Ref<const Eigen::MatrixXd>& points) const {
  if (static_cast<std::size_t>(points.cols()) != dimension()) {
    throw std::invalid_argument("points: " + std::to_string(points.cols()) +
                                " columns: expected one per input (" + std::to_string(dimension()) +
                                ")");
  }
  Eigen::MatrixXd psi(points.rows(), static_cast<Eigen::Index>(size()));
  std::vector<double> s;
  for (Eigen::Index k = 0; k < points.rows(); ++k) {
    fill_univariate(points.row(k).transpose(), s);
    for (std::size_t j = 0; j < indices_.size(); ++j) {
      const MultiIndex& a = indices_[j];
      double v = 1.0;
      for (std::size_t i = 0; i < a.size(); ++i) v *= s[offsets_[i] + a[i]];
      psi(k, static_cast<Eigen::Index>(j)) = v;
    }
  }
  return psi;
}

PolynomialBasis PolynomialBasis::subset(const std::vector<std::size_t>& positions) const {
  return PolynomialBasis(families_, indices_.subset(positions));
}

}  // namespace gsashape::surrogate
