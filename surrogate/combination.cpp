#include "surrogate/combination.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "surrogate/basis.hpp"
#include "surrogate/index_set.hpp"
#include "surrogate/multi_element.hpp"  // TensorRule

namespace gsashape::surrogate {
namespace {

// Nodes of different component grids closer than this (germ units) are one run.
constexpr double kNodeMergeTolerance = 1e-12;

double binomial(unsigned n, unsigned k) {
  double b = 1.0;
  for (unsigned j = 1; j <= k; ++j) b = b * (n - k + j) / j;
  return b;
}

// All multi-levels l (l_i >= 0) with lo <= |l| <= hi.
void levels_between(std::size_t d, unsigned lo, unsigned hi, std::vector<unsigned>& cur,
                    std::vector<std::vector<unsigned>>& out) {
  unsigned used = 0;
  for (unsigned c : cur) used += c;
  if (cur.size() == d) {
    if (used >= lo && used <= hi) out.push_back(cur);
    return;
  }
  for (unsigned l = 0; used + l <= hi; ++l) {
    cur.push_back(l);
    levels_between(d, lo, hi, cur, out);
    cur.pop_back();
  }
}

std::vector<long long> key_of(const Eigen::VectorXd& z) {
  std::vector<long long> k;
  for (Eigen::Index i = 0; i < z.size(); ++i) k.push_back(std::llround(z(i) / kNodeMergeTolerance));
  return k;
}

}  // namespace

SparseRule CombinationInterpolator::default_rule(const std::vector<OrthonormalFamily>& families) {
  const bool all_legendre = std::all_of(families.begin(), families.end(), [](const auto& f) {
    return f.kind() == OrthonormalFamily::Kind::kLegendre;
  });
  return all_legendre ? SparseRule::kClenshawCurtis : SparseRule::kGauss;
}

CombinationInterpolator::CombinationInterpolator(std::vector<OrthonormalFamily> families,
                                                 unsigned level, SparseRule rule)
    : families_(std::move(families)), level_(level), rule_(rule) {
  const std::size_t d = families_.size();
  if (d == 0) throw std::invalid_argument("families: none: expected at least one input");
  const unsigned lo = level + 1 >= d ? level + 1 - static_cast<unsigned>(d) : 0;
  std::vector<std::vector<unsigned>> levels;
  std::vector<unsigned> cur;
  levels_between(d, lo, level, cur, levels);
  std::map<std::vector<long long>, Eigen::Index> node_index;
  std::vector<Eigen::VectorXd> unique;
  for (const auto& l : levels) {
    unsigned norm = 0;
    for (unsigned li : l) norm += li;
    const unsigned gap = level - norm;
    const double c = (gap % 2 ? -1.0 : 1.0) * binomial(static_cast<unsigned>(d) - 1, gap);
    std::vector<Rule1D> axes;
    std::vector<unsigned> deg;
    for (std::size_t i = 0; i < d; ++i) {
      axes.push_back(sparse_rule(rule, families_[i], l[i]));
      deg.push_back(static_cast<unsigned>(axes.back().nodes.size()) - 1);
    }
    Component comp{c, deg, TensorRule(axes).nodes(), {}};
    for (Eigen::Index r = 0; r < comp.nodes.rows(); ++r) {
      const Eigen::VectorXd z = comp.nodes.row(r).transpose();
      const auto [it, inserted] =
          node_index.emplace(key_of(z), static_cast<Eigen::Index>(unique.size()));
      if (inserted) unique.push_back(z);
      comp.rows.push_back(it->second);
    }
    components_.push_back(std::move(comp));
  }
  nodes_.resize(static_cast<Eigen::Index>(unique.size()), static_cast<Eigen::Index>(d));
  for (std::size_t r = 0; r < unique.size(); ++r) {
    nodes_.row(static_cast<Eigen::Index>(r)) = unique[r].transpose();
  }
}

ChaosExpansion CombinationInterpolator::expansion(
    const Eigen::Ref<const Eigen::VectorXd>& values) const {
  if (values.size() != nodes_.rows()) {
    throw std::invalid_argument("values: " + std::to_string(values.size()) +
                                " entries: expected one per node (" +
                                std::to_string(nodes_.rows()) + ")");
  }
  if (!values.allFinite()) {
    throw std::invalid_argument("values: a non-finite entry: expected finite values");
  }
  const std::size_t d = families_.size();
  std::map<MultiIndex, double> coef;
  for (const auto& comp : components_) {
    const PolynomialBasis basis(families_, MultiIndexSet::tensor(comp.degrees));
    Eigen::VectorXd y(comp.nodes.rows());
    for (Eigen::Index r = 0; r < comp.nodes.rows(); ++r) y(r) = values(comp.rows[r]);
    // The tensor interpolant: a square, well-conditioned Legendre-Vandermonde system.
    const Eigen::VectorXd c = basis.design_matrix(comp.nodes).partialPivLu().solve(y);
    for (std::size_t t = 0; t < basis.size(); ++t) {
      coef[basis.indices()[t]] += comp.coefficient * c(static_cast<Eigen::Index>(t));
    }
  }
  std::vector<MultiIndex> idx;
  for (const auto& [alpha, v] : coef) idx.push_back(alpha);
  const MultiIndexSet set = MultiIndexSet::from_list(d, idx);
  Eigen::VectorXd c(static_cast<Eigen::Index>(set.size()));
  for (std::size_t t = 0; t < set.size(); ++t) c(static_cast<Eigen::Index>(t)) = coef.at(set[t]);
  return ChaosExpansion(PolynomialBasis(families_, set), c);
}

}  // namespace gsashape::surrogate
