#include "surrogate/split_regression.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "surrogate/polynomials.hpp"

namespace gsashape::surrogate {
namespace {

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

}  // namespace

AdaptiveOptions SplitRegressionOptions::default_fit() {
  AdaptiveOptions a;
  a.fit.method = FitMethod::kLars;
  a.min_degree = 1;
  a.max_degree = 8;
  return a;
}

void SplitRegressionOptions::validate(const uq::JointDistribution& inputs) const {
  if (split_input >= inputs.dimension()) {
    throw std::invalid_argument("split_input = " + std::to_string(split_input) +
                                ": expected an input index < " +
                                std::to_string(inputs.dimension()));
  }
  const uq::Distribution& m = inputs.marginal(split_input);
  if (m.kind() != uq::Distribution::Kind::kUniform) {
    throw std::invalid_argument("split_input = " + inputs.names()[split_input] +
                                ": expected a uniform input (its elements are uniform on their "
                                "sub-intervals)");
  }
  for (std::size_t k = 0; k < breaks.size(); ++k) {
    const double lo = k == 0 ? m.lower() : breaks[k - 1];
    if (!(breaks[k] > lo && breaks[k] < m.upper())) {
      throw std::invalid_argument("breaks = " + text(breaks[k]) + ": expected increasing breaks of " +
                                  inputs.names()[split_input] + " inside (" + text(m.lower()) +
                                  ", " + text(m.upper()) + ")");
    }
  }
  if (runs.size() != breaks.size() + 1) {
    throw std::invalid_argument("runs: " + std::to_string(runs.size()) +
                                " entries, expected one per element (" +
                                std::to_string(breaks.size() + 1) + ")");
  }
  for (std::size_t n : runs) {
    if (n < 2) {
      throw std::invalid_argument("runs = " + std::to_string(n) +
                                  ": expected at least 2 runs in every element");
    }
  }
  fit.validate();
}

SplitRegression::SplitRegression(uq::JointDistribution inputs, SplitRegressionOptions options)
    : inputs_(std::move(inputs)), options_(std::move(options)) {
  options_.validate(inputs_);
  const std::size_t d = inputs_.dimension(), s = options_.split_input;
  const uq::Distribution& m = inputs_.marginal(s);
  std::vector<double> cuts{m.lower()};
  cuts.insert(cuts.end(), options_.breaks.begin(), options_.breaks.end());
  cuts.push_back(m.upper());
  std::size_t total = 0;
  for (std::size_t n : options_.runs) total += n;
  points_.resize(static_cast<Eigen::Index>(total), static_cast<Eigen::Index>(d));
  Eigen::Index row = 0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    edges_.push_back(m.to_germ(cuts[k]));
    std::vector<uq::Distribution> marginals;
    for (std::size_t i = 0; i < d; ++i) {
      marginals.push_back(i == s ? uq::Distribution::uniform(cuts[k], cuts[k + 1])
                                 : inputs_.marginal(i));
    }
    element_inputs_.emplace_back(inputs_.names(), std::move(marginals));
    // Each element its own design in its own box (seed + k: independent scramblings).
    const Eigen::MatrixXd u =
        uq::make_design(options_.design, options_.runs[k], d, options_.seed + k);
    const auto n = static_cast<Eigen::Index>(options_.runs[k]);
    points_.middleRows(row, n) = element_inputs_.back().from_unit_design(u);
    row += n;
  }
  edges_.push_back(m.to_germ(cuts.back()));
  edges_.front() = -1.0;  // exact ends: MultiElementExpansion wants -1 and 1
  edges_.back() = 1.0;
}

SplitRegression::Result SplitRegression::fit(const Eigen::Ref<const Eigen::VectorXd>& values) const {
  if (values.size() != points_.rows()) {
    throw std::invalid_argument("values: " + std::to_string(values.size()) +
                                " entries, expected one per run (" +
                                std::to_string(points_.rows()) + ")");
  }
  std::vector<ChaosExpansion> elements;
  std::vector<double> loo, local_variance;
  std::vector<unsigned> degrees;
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < element_inputs_.size(); ++k) {
    const auto n = static_cast<Eigen::Index>(options_.runs[k]);
    const Eigen::MatrixXd germ = element_inputs_[k].to_germ_rows(points_.middleRows(row, n));
    const AdaptiveFit a =
        fit_adaptive(families_of(element_inputs_[k]), germ, values.segment(row, n), options_.fit);
    if (!a.outputs.front().ok()) {
      throw std::invalid_argument("values: element " + std::to_string(k) +
                                  " could not be fitted (" + std::to_string(n) + " runs)");
    }
    elements.push_back(*a.outputs.front().expansion);
    loo.push_back(a.outputs.front().loo_error);
    local_variance.push_back(elements.back().variance());
    degrees.push_back(a.degree.front());
    row += n;
  }
  MultiElementExpansion me(options_.split_input, edges_, std::move(elements));
  const double V = me.variance();
  double e = 0.0;
  for (std::size_t k = 0; k < loo.size(); ++k) e += me.probability(k) * loo[k] * local_variance[k];
  return {std::move(me), V > 0.0 ? e / V : 0.0, std::move(degrees)};
}

}  // namespace gsashape::surrogate
