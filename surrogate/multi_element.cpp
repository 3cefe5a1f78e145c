#include "surrogate/multi_element.hpp"

#include "uq/format.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace gsashape::surrogate {
namespace {

void check_edges(const std::vector<double>& edges) {
  if (edges.size() < 2 || edges.front() != -1.0 || edges.back() != 1.0) {
    throw std::invalid_argument("edges = [" + std::to_string(edges.size()) +
                                " values]: expected at least 2 edges from -1 to 1");
  }
  for (std::size_t k = 1; k < edges.size(); ++k) {
    if (!(edges[k] > edges[k - 1])) {
      throw std::invalid_argument("edges[" + std::to_string(k) + "] = " + uq::format_number(edges[k]) +
                                  ": expected strictly increasing edges");
    }
  }
}

double factorial(std::size_t n) {
  double f = 1.0;
  for (std::size_t k = 2; k <= n; ++k) f *= static_cast<double>(k);
  return f;
}

// supp alpha within the mask u?
bool support_within(const MultiIndex& alpha, std::uint32_t mask) {
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    if (alpha[i] != 0 && !(mask & (1u << i))) return false;
  }
  return true;
}

}  // namespace

SensitivitySummary sensitivity_from_closed_variances(double mean,
                                                     const std::vector<double>& closed) {
  std::size_t d = 0;
  while (d <= 20 && (std::size_t{1} << d) < closed.size()) ++d;
  if (d == 0 || d > 20 || (std::size_t{1} << d) != closed.size()) {
    throw std::invalid_argument("closed = [" + std::to_string(closed.size()) +
                                " values]: expected 2^d values, 1 <= d <= 20");
  }
  const std::uint32_t full = (1u << d) - 1;
  SensitivitySummary s;
  s.mean = mean;
  s.variance = closed[full];
  s.first = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d));
  s.total = s.first;
  s.shapley = s.first;
  if (!(s.variance > 0.0)) return s;
  auto v = [&](std::uint32_t u) { return u == 0 ? 0.0 : closed[u]; };
  const double dfact = factorial(d);
  for (std::size_t i = 0; i < d; ++i) {
    const std::uint32_t bit = 1u << i;
    const auto ii = static_cast<Eigen::Index>(i);
    s.first(ii) = v(bit) / s.variance;
    s.total(ii) = 1.0 - v(full & ~bit) / s.variance;
    double sh = 0.0;
    for (std::uint32_t u = 0; u <= full; ++u) {
      if (u & bit) continue;
      const auto size = static_cast<std::size_t>(__builtin_popcount(u));
      sh += factorial(size) * factorial(d - size - 1) / dfact * (v(u | bit) - v(u));
    }
    s.shapley(ii) = sh / s.variance;
  }
  return s;
}

Rule1D composite_gauss_legendre(const std::vector<double>& edges, unsigned points) {
  check_edges(edges);
  if (points == 0) throw std::invalid_argument("points = 0: expected at least 1");
  const Rule1D g = OrthonormalFamily::legendre().gauss(points);  // probability rule on [-1, 1]
  const std::size_t panels = edges.size() - 1;
  Rule1D r;
  r.nodes.resize(static_cast<Eigen::Index>(panels * points));
  r.weights.resize(r.nodes.size());
  Eigen::Index k = 0;
  for (std::size_t p = 0; p < panels; ++p) {
    const double lo = edges[p], hi = edges[p + 1], prob = (hi - lo) / 2.0;
    for (Eigen::Index j = 0; j < g.nodes.size(); ++j, ++k) {
      r.nodes(k) = from_local_germ(g.nodes(j), lo, hi);
      r.weights(k) = prob * g.weights(j);
    }
  }
  return r;
}

TensorRule::TensorRule(std::vector<Rule1D> axes) : axes_(std::move(axes)) {
  if (axes_.empty()) throw std::invalid_argument("axes = []: expected at least one rule");
  size_ = 1;
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].nodes.size() == 0 || axes_[i].nodes.size() != axes_[i].weights.size()) {
      throw std::invalid_argument("axes[" + std::to_string(i) +
                                  "] = " + std::to_string(axes_[i].nodes.size()) + " nodes, " +
                                  std::to_string(axes_[i].weights.size()) +
                                  " weights: expected equal, non-zero sizes");
    }
    size_ *= static_cast<std::size_t>(axes_[i].nodes.size());
  }
}

Eigen::MatrixXd TensorRule::nodes() const {
  const auto d = static_cast<Eigen::Index>(axes_.size());
  Eigen::MatrixXd x(static_cast<Eigen::Index>(size_), d);
  for (std::size_t k = 0; k < size_; ++k) {
    std::size_t rest = k;
    for (Eigen::Index i = d - 1; i >= 0; --i) {
      const auto n = static_cast<std::size_t>(axes_[static_cast<std::size_t>(i)].nodes.size());
      x(static_cast<Eigen::Index>(k), i) =
          axes_[static_cast<std::size_t>(i)].nodes(static_cast<Eigen::Index>(rest % n));
      rest /= n;
    }
  }
  return x;
}

Eigen::VectorXd TensorRule::weights() const {
  Eigen::VectorXd w(static_cast<Eigen::Index>(size_));
  const std::size_t d = axes_.size();
  for (std::size_t k = 0; k < size_; ++k) {
    std::size_t rest = k;
    double p = 1.0;
    for (std::size_t ii = d; ii-- > 0;) {
      const auto n = static_cast<std::size_t>(axes_[ii].nodes.size());
      p *= axes_[ii].weights(static_cast<Eigen::Index>(rest % n));
      rest /= n;
    }
    w(static_cast<Eigen::Index>(k)) = p;
  }
  return w;
}

std::vector<double> TensorRule::closed_variances(
    const Eigen::Ref<const Eigen::VectorXd>& values) const {
  if (static_cast<std::size_t>(values.size()) != size_) {
    throw std::invalid_argument("values = [" + std::to_string(values.size()) +
                                " values]: expected " + std::to_string(size_));
  }
  if (!values.allFinite()) throw std::invalid_argument("values: expected finite values");
  const std::size_t d = axes_.size();
  if (d > 20) throw std::invalid_argument("axes = " + std::to_string(d) + ": expected <= 20");
  const std::uint32_t full = (1u << d) - 1;
  std::vector<std::size_t> n(d);
  for (std::size_t i = 0; i < d; ++i) n[i] = static_cast<std::size_t>(axes_[i].nodes.size());
  const Eigen::VectorXd w = weights();
  const double mu = w.dot(values);
  std::vector<double> closed(std::size_t{1} << d, 0.0);
  std::vector<std::size_t> idx(d);
  for (std::uint32_t u = 1; u <= full; ++u) {
    // Conditional expectations on the grid of the axes in u, indexed by their
    // mixed-radix number; the u-marginal weight of each is kept beside it.
    std::size_t cells = 1;
    for (std::size_t i = 0; i < d; ++i) {
      if (u & (1u << i)) cells *= n[i];
    }
    std::vector<double> cond(cells, 0.0), wu(cells, 0.0);
    for (std::size_t k = 0; k < size_; ++k) {
      std::size_t rest = k;
      for (std::size_t ii = d; ii-- > 0;) {
        idx[ii] = rest % n[ii];
        rest /= n[ii];
      }
      std::size_t cell = 0;
      double w_in = 1.0, w_out = 1.0;
      for (std::size_t i = 0; i < d; ++i) {
        const double wi = axes_[i].weights(static_cast<Eigen::Index>(idx[i]));
        if (u & (1u << i)) {
          cell = cell * n[i] + idx[i];
          w_in *= wi;
        } else {
          w_out *= wi;
        }
      }
      cond[cell] += w_out * values(static_cast<Eigen::Index>(k));
      wu[cell] = w_in;
    }
    double second = 0.0;
    for (std::size_t c = 0; c < cells; ++c) second += wu[c] * cond[c] * cond[c];
    closed[u] = second - mu * mu;
  }
  return closed;
}

SensitivitySummary TensorRule::statistics(const Eigen::Ref<const Eigen::VectorXd>& values) const {
  const std::vector<double> closed = closed_variances(values);
  return sensitivity_from_closed_variances(weights().dot(values), closed);
}

double to_local_germ(double z, double lo, double hi) { return 2.0 * (z - lo) / (hi - lo) - 1.0; }
double from_local_germ(double zeta, double lo, double hi) {
  return lo + (zeta + 1.0) * (hi - lo) / 2.0;
}

MultiElementExpansion::MultiElementExpansion(std::size_t split_input, std::vector<double> edges,
                                             std::vector<ChaosExpansion> elements)
    : split_(split_input), edges_(std::move(edges)), elements_(std::move(elements)) {
  check_edges(edges_);
  if (elements_.empty()) throw std::invalid_argument("elements = []: expected at least one");
  if (edges_.size() != elements_.size() + 1) {
    throw std::invalid_argument(
        "edges = [" + std::to_string(edges_.size()) +
        " values]: expected elements + 1 = " + std::to_string(elements_.size() + 1));
  }
  const std::size_t d = elements_.front().dimension();
  if (split_ >= d) {
    throw std::invalid_argument("split_input = " + std::to_string(split_) + ": expected < " +
                                std::to_string(d));
  }
  const auto& f0 = elements_.front().basis().families();
  for (std::size_t k = 0; k < elements_.size(); ++k) {
    const auto& fk = elements_[k].basis().families();
    if (fk.size() != d) {
      throw std::invalid_argument("elements[" + std::to_string(k) + "]: expected dimension " +
                                  std::to_string(d));
    }
    if (fk[split_].kind() != OrthonormalFamily::Kind::kLegendre) {
      throw std::invalid_argument("split_input = " + std::to_string(split_) +
                                  ": expected a Legendre input in every element, element " +
                                  std::to_string(k) + " has " + fk[split_].describe());
    }
    for (std::size_t i = 0; i < d; ++i) {
      if (fk[i].describe() != f0[i].describe()) {
        throw std::invalid_argument("elements[" + std::to_string(k) + "] family " +
                                    std::to_string(i) + " = " + fk[i].describe() + ": expected " +
                                    f0[i].describe() + " as in element 0");
      }
    }
  }
}

double MultiElementExpansion::probability(std::size_t element) const {
  return (edges_.at(element + 1) - edges_.at(element)) / 2.0;
}

std::size_t MultiElementExpansion::element_of(double z) const {
  const auto it = std::upper_bound(edges_.begin() + 1, edges_.end() - 1, z);
  return static_cast<std::size_t>(it - (edges_.begin() + 1));
}

double MultiElementExpansion::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  const auto s = static_cast<Eigen::Index>(split_);
  const std::size_t k = element_of(z(s));
  Eigen::VectorXd local = z;
  local(s) = to_local_germ(z(s), edges_[k], edges_[k + 1]);
  return elements_[k].evaluate(local);
}

Eigen::VectorXd MultiElementExpansion::evaluate_rows(
    const Eigen::Ref<const Eigen::MatrixXd>& points) const {
  Eigen::VectorXd y(points.rows());
  for (Eigen::Index r = 0; r < points.rows(); ++r) y(r) = evaluate(points.row(r).transpose());
  return y;
}

double MultiElementExpansion::mean() const {
  double mu = 0.0;
  for (std::size_t k = 0; k < elements_.size(); ++k) mu += probability(k) * elements_[k].mean();
  return mu;
}

double MultiElementExpansion::closed_variance(std::uint32_t mask) const {
  const std::size_t d = dimension();
  if (d > 20 || mask >= (1u << d)) {
    throw std::invalid_argument("mask = " + std::to_string(mask) + ": expected < 2^" +
                                std::to_string(d));
  }
  if (mask == 0) return 0.0;
  const double mu = mean();
  if (mask & (1u << split_)) {
    double second = 0.0;
    for (std::size_t k = 0; k < elements_.size(); ++k) {
      const auto& c = elements_[k].coefficients();
      const auto& idx = elements_[k].basis().indices();
      double sk = 0.0;
      for (std::size_t j = 0; j < idx.size(); ++j) {
        if (support_within(idx[j], mask))
          sk += c(static_cast<Eigen::Index>(j)) * c(static_cast<Eigen::Index>(j));
      }
      second += probability(k) * sk;
    }
    return std::max(0.0, second - mu * mu);
  }
  // Not containing the split input: the elements' u-parts share one basis and add.
  std::map<MultiIndex, double> combined;
  for (std::size_t k = 0; k < elements_.size(); ++k) {
    const auto& c = elements_[k].coefficients();
    const auto& idx = elements_[k].basis().indices();
    for (std::size_t j = 0; j < idx.size(); ++j) {
      bool constant = true;
      for (unsigned a : idx[j]) constant = constant && a == 0;
      if (!constant && support_within(idx[j], mask)) {
        combined[idx[j]] += probability(k) * c(static_cast<Eigen::Index>(j));
      }
    }
  }
  double v = 0.0;
  for (const auto& [alpha, ca] : combined) v += ca * ca;
  return v;
}

double MultiElementExpansion::variance() const { return closed_variance((1u << dimension()) - 1); }

SensitivitySummary MultiElementExpansion::sensitivity() const {
  const std::size_t d = dimension();
  std::vector<double> closed(std::size_t{1} << d, 0.0);
  for (std::uint32_t u = 1; u < (1u << d); ++u) closed[u] = closed_variance(u);
  return sensitivity_from_closed_variances(mean(), closed);
}

MultiElementProjection::MultiElementProjection(std::vector<OrthonormalFamily> families,
                                               std::size_t split_input, std::vector<double> edges,
                                               std::vector<unsigned> points, unsigned degree)
    : split_(split_input), edges_(std::move(edges)) {
  check_edges(edges_);
  if (split_ >= families.size()) {
    throw std::invalid_argument("split_input = " + std::to_string(split_) + ": expected < " +
                                std::to_string(families.size()));
  }
  if (families[split_].kind() != OrthonormalFamily::Kind::kLegendre) {
    throw std::invalid_argument("split_input = " + std::to_string(split_) +
                                ": expected a Legendre (uniform) input, got " +
                                families[split_].describe());
  }
  if (points.size() != families.size() ||
      std::any_of(points.begin(), points.end(), [](unsigned p) { return p == 0; })) {
    throw std::invalid_argument("points = [" + std::to_string(points.size()) +
                                " values]: expected one count >= 1 per input");
  }
  const unsigned pmin = *std::min_element(points.begin(), points.end());
  if (degree == 0) degree = pmin - 1;
  if (degree + 1 > pmin) {
    throw std::invalid_argument("degree = " + std::to_string(degree) +
                                ": expected at most min(points) - 1 = " + std::to_string(pmin - 1));
  }
  const QuadratureRule local = tensor_gauss_grid(families, points);
  const std::size_t elements = edges_.size() - 1;
  const auto n = local.nodes.rows();
  nodes_.resize(n * static_cast<Eigen::Index>(elements), local.nodes.cols());
  const auto s = static_cast<Eigen::Index>(split_);
  for (std::size_t k = 0; k < elements; ++k) {
    fitters_.emplace_back(
        PolynomialBasis(families, MultiIndexSet::total_degree(families.size(), degree)), local);
    auto block = nodes_.middleRows(static_cast<Eigen::Index>(k) * n, n);
    block = local.nodes;
    for (Eigen::Index r = 0; r < n; ++r) {
      block(r, s) = from_local_germ(local.nodes(r, s), edges_[k], edges_[k + 1]);
    }
  }
}

MultiElementProjection::Result MultiElementProjection::fit(
    const Eigen::Ref<const Eigen::VectorXd>& values) const {
  if (values.size() != nodes_.rows()) {
    throw std::invalid_argument("values = [" + std::to_string(values.size()) +
                                " values]: expected " + std::to_string(nodes_.rows()));
  }
  if (!values.allFinite()) throw std::invalid_argument("values: expected finite values");
  const Eigen::Index n = nodes_.rows() / static_cast<Eigen::Index>(fitters_.size());
  std::vector<ChaosExpansion> local;
  std::vector<double> loo, var;
  for (std::size_t k = 0; k < fitters_.size(); ++k) {
    OutputFit f = fitters_[k].fit_one(values.segment(static_cast<Eigen::Index>(k) * n, n));
    if (!f.ok()) {
      throw std::invalid_argument("values: element " + std::to_string(k) +
                                  " could not be projected");
    }
    loo.push_back(f.loo_error);
    var.push_back(f.expansion->variance());
    local.push_back(std::move(*f.expansion));
  }
  MultiElementExpansion e(split_, edges_, std::move(local));
  const double v = e.variance();
  double l = 0.0;
  for (std::size_t k = 0; k < loo.size(); ++k) l += e.probability(k) * loo[k] * var[k];
  return Result{std::move(e), v > 0.0 ? l / v : std::nan("")};
}

}  // namespace gsashape::surrogate
