#include "surrogate/quadrature.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

namespace gsashape::surrogate {

QuadratureRule tensor_gauss_grid(const std::vector<OrthonormalFamily>& families,
                                 const std::vector<unsigned>& points) {
  if (families.empty() || points.size() != families.size()) {
    throw std::invalid_argument("points: " + std::to_string(points.size()) +
                                " counts: expected one per input (" +
                                std::to_string(families.size()) + ")");
  }
  std::vector<Rule1D> rules;
  Eigen::Index total = 1;
  for (std::size_t i = 0; i < families.size(); ++i) {
    rules.push_back(families[i].gauss(points[i]));
    total *= points[i];
  }
  const auto d = static_cast<Eigen::Index>(families.size());
  QuadratureRule q{Eigen::MatrixXd(total, d), Eigen::VectorXd(total)};
  std::vector<unsigned> k(families.size(), 0);
  for (Eigen::Index row = 0; row < total; ++row) {
    double w = 1.0;
    for (Eigen::Index i = 0; i < d; ++i) {
      q.nodes(row, i) = rules[i].nodes[k[i]];
      w *= rules[i].weights[k[i]];
    }
    q.weights[row] = w;
    for (Eigen::Index i = d - 1; i >= 0; --i) {
      if (++k[i] < points[i]) break;
      k[i] = 0;
    }
  }
  return q;
}

Rule1D clenshaw_curtis(unsigned n) {
  if (n == 0) throw std::invalid_argument("points = 0: expected at least 1");
  Rule1D r{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  if (n == 1) {
    r.nodes[0] = 0.0;
    r.weights[0] = 1.0;
    return r;
  }
  const unsigned m = n - 1;
  for (unsigned j = 0; j <= m; ++j) {
    // Nodes from the small side so that x_j = -x_{m-j} exactly and 0 is exact.
    const double x = std::sin(std::numbers::pi * (0.5 * m - j) / m);
    r.nodes[j] = -x;
    double s = 0.0;
    for (unsigned k = 1; k <= m / 2; ++k) {
      const double bk = (2 * k == m) ? 1.0 : 2.0;
      s += bk / (4.0 * k * k - 1.0) * std::cos(2.0 * k * j * std::numbers::pi / m);
    }
    const double cj = (j == 0 || j == m) ? 1.0 : 2.0;
    r.weights[j] = 0.5 * cj / m * (1.0 - s);  // 0.5: probability measure on [-1, 1]
  }
  return r;
}

unsigned sparse_rule_exactness(SparseRule rule, unsigned level) {
  if (rule == SparseRule::kGauss) return 2 * level + 1;
  return level == 0 ? 1 : (1u << level) + 1;
}

Rule1D sparse_rule(SparseRule rule, const OrthonormalFamily& family, unsigned level) {
  if (rule == SparseRule::kGauss) return family.gauss(level + 1);
  if (family.kind() != OrthonormalFamily::Kind::kLegendre) {
    throw std::invalid_argument("rule = clenshaw-curtis for a " + family.describe() +
                                " input: expected Legendre (uniform) inputs only");
  }
  return clenshaw_curtis(level == 0 ? 1 : (1u << level) + 1);
}

QuadratureRule smolyak_grid(const std::vector<OrthonormalFamily>& families, unsigned level,
                            SparseRule rule) {
  const std::size_t d = families.size();
  if (d == 0) throw std::invalid_argument("families: empty: expected at least one input");
  std::vector<std::vector<Rule1D>> rules(d);
  for (std::size_t i = 0; i < d; ++i) {
    for (unsigned l = 0; l <= level; ++l) rules[i].push_back(sparse_rule(rule, families[i], l));
  }
  // Merged nodes keyed by coordinates rounded to 1e-13 (nested rules repeat
  // their nodes across levels up to rounding).
  std::map<std::vector<long long>, std::pair<std::vector<double>, double>> merged;
  auto binom = [](unsigned n, unsigned k) {
    double c = 1.0;
    for (unsigned j = 1; j <= k; ++j) c = c * (n - k + j) / j;
    return c;
  };
  std::vector<unsigned> l(d, 0);
  const unsigned lo = level + 1 > d ? level + 1 - static_cast<unsigned>(d) : 0;
  std::function<void(std::size_t, unsigned)> rec = [&](std::size_t i, unsigned sum) {
    if (i == d) {
      if (sum < lo) return;
      const unsigned gap = level - sum;
      const double coef = (gap % 2 ? -1.0 : 1.0) * binom(static_cast<unsigned>(d) - 1, gap);
      std::vector<Eigen::Index> k(d, 0);
      for (;;) {
        std::vector<double> x(d);
        std::vector<long long> key(d);
        double w = coef;
        for (std::size_t j = 0; j < d; ++j) {
          x[j] = rules[j][l[j]].nodes[k[j]];
          w *= rules[j][l[j]].weights[k[j]];
          key[j] = std::llround(x[j] * 1e13);
        }
        auto [it, fresh] = merged.try_emplace(key, x, 0.0);
        it->second.second += w;
        std::size_t j = d;
        while (j-- > 0) {
          if (++k[j] < rules[j][l[j]].nodes.size()) break;
          k[j] = 0;
        }
        if (j == static_cast<std::size_t>(-1)) break;
      }
      return;
    }
    for (unsigned v = 0; sum + v <= level; ++v) {
      l[i] = v;
      rec(i + 1, sum + v);
    }
    l[i] = 0;
  };
  rec(0, 0);
  QuadratureRule q{
      Eigen::MatrixXd(static_cast<Eigen::Index>(merged.size()), static_cast<Eigen::Index>(d)),
      Eigen::VectorXd(static_cast<Eigen::Index>(merged.size()))};
  Eigen::Index row = 0;
  for (const auto& [key, value] : merged) {
    for (std::size_t j = 0; j < d; ++j) q.nodes(row, static_cast<Eigen::Index>(j)) = value.first[j];
    q.weights[row++] = value.second;
  }
  return q;
}

}  // namespace gsashape::surrogate
