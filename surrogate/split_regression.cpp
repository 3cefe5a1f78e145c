#include "surrogate/split_regression.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "surrogate/polynomials.hpp"
#include "uq/format.hpp"

namespace gsashape::surrogate {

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
      throw std::invalid_argument("breaks = " + uq::format_number(breaks[k]) + ": expected increasing breaks of " +
                                  inputs.names()[split_input] + " inside (" + uq::format_number(m.lower()) +
                                  ", " + uq::format_number(m.upper()) + ")");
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
  std::vector<double> contributions;
  double e = 0.0;
  for (std::size_t k = 0; k < loo.size(); ++k) {
    const double c = V > 0.0 ? me.probability(k) * loo[k] * local_variance[k] / V : 0.0;
    contributions.push_back(c);
    e += c;
  }
  return {std::move(me), e, std::move(degrees), std::move(contributions)};
}

std::vector<std::size_t> allocate_by_error(const std::vector<SplitRegression::Result>& fits,
                                           std::size_t extra) {
  if (fits.empty()) throw std::invalid_argument("fits: empty, expected one per output");
  const std::size_t m = fits.front().contributions.size();
  std::vector<double> share(m, 0.0);
  for (const auto& f : fits) {
    if (f.contributions.size() != m) {
      throw std::invalid_argument("fits: " + std::to_string(f.contributions.size()) +
                                  " elements, expected " + std::to_string(m));
    }
    double sum = 0.0;
    for (double c : f.contributions) sum += std::isfinite(c) ? c : 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      // An output without estimated error shares equally.
      const double c = std::isfinite(f.contributions[k]) ? f.contributions[k] : 0.0;
      share[k] += sum > 0.0 ? c / sum : 1.0 / static_cast<double>(m);
    }
  }
  std::vector<std::size_t> out(m, 0);
  std::vector<std::pair<double, std::size_t>> remainders;
  std::size_t given = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const double exact = static_cast<double>(extra) * share[k] / static_cast<double>(fits.size());
    out[k] = static_cast<std::size_t>(std::floor(exact));
    given += out[k];
    remainders.emplace_back(exact - std::floor(exact), k);
  }
  std::sort(remainders.begin(), remainders.end(),
            [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  for (std::size_t i = 0; given < extra; ++i, ++given) ++out[remainders[i % m].second];
  return out;
}

Eigen::MatrixXd extend_values(
    const SplitRegression& smaller, const SplitRegression& larger,
    const Eigen::Ref<const Eigen::MatrixXd>& values,
    const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& evaluate) {
  const auto& a = smaller.options().runs;
  const auto& b = larger.options().runs;
  if (values.rows() != smaller.points().rows()) {
    throw std::invalid_argument("values: " + std::to_string(values.rows()) +
                                " rows, expected one per run (" +
                                std::to_string(smaller.points().rows()) + ")");
  }
  if (a.size() != b.size()) {
    throw std::invalid_argument("larger: " + std::to_string(b.size()) +
                                " elements, expected " + std::to_string(a.size()));
  }
  // Each element's kept runs are copied; its new ones are flown together.
  Eigen::MatrixXd out(larger.points().rows(), values.cols());
  std::vector<Eigen::Index> fresh;
  Eigen::Index ra = 0, rb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (b[k] < a[k]) {
      throw std::invalid_argument("larger: element " + std::to_string(k) + " has " +
                                  std::to_string(b[k]) + " runs, expected at least " +
                                  std::to_string(a[k]));
    }
    const auto na = static_cast<Eigen::Index>(a[k]), nb = static_cast<Eigen::Index>(b[k]);
    if (smaller.points().middleRows(ra, na) != larger.points().middleRows(rb, na)) {
      throw std::invalid_argument("larger: element " + std::to_string(k) +
                                  " does not start with the smaller design's points (another "
                                  "seed, split or design kind?)");
    }
    out.middleRows(rb, na) = values.middleRows(ra, na);
    for (Eigen::Index i = na; i < nb; ++i) fresh.push_back(rb + i);
    ra += na;
    rb += nb;
  }
  if (!fresh.empty()) {
    Eigen::MatrixXd x(static_cast<Eigen::Index>(fresh.size()), larger.points().cols());
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      x.row(static_cast<Eigen::Index>(i)) = larger.points().row(fresh[i]);
    }
    const Eigen::MatrixXd y = evaluate(x);  // every new run in one call: one batch of flights
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      out.row(fresh[i]) = y.row(static_cast<Eigen::Index>(i));
    }
  }
  return out;
}

Refinement refine_by_error(const uq::JointDistribution& inputs, const SplitRegression& first,
                           const Eigen::Ref<const Eigen::MatrixXd>& values, std::size_t extra,
                           const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& evaluate) {
  std::vector<SplitRegression::Result> fits;
  for (Eigen::Index k = 0; k < values.cols(); ++k) fits.push_back(first.fit(values.col(k)));
  const std::vector<std::size_t> more = allocate_by_error(fits, extra);
  Refinement out{first.options(), {}};
  for (std::size_t k = 0; k < more.size(); ++k) out.options.runs[k] += more[k];
  out.values = extend_values(first, SplitRegression(inputs, out.options), values, evaluate);
  return out;
}

}  // namespace gsashape::surrogate
