#include "surrogate/index_set.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gsashape::surrogate {
namespace {

void check_dimension(std::size_t d) {
  if (d == 0) throw std::invalid_argument("dimension = 0: expected at least 1 input");
}

void check_q(double q) {
  if (!(q > 0.0 && q <= 1.0)) {
    throw std::invalid_argument("qnorm = " + std::to_string(q) + ": expected 0 < q <= 1");
  }
}

// Depth-first enumeration of every alpha with norm(alpha) <= bound. `norm_part`
// is the contribution of one coordinate, monotone in alpha_i, so a branch is
// cut as soon as its partial sum exceeds the bound.
std::vector<MultiIndex> enumerate(std::size_t d, double bound,
                                  const std::function<double(std::size_t, unsigned)>& part) {
  // Relative slack so that boundary terms such as (p, 0) with q < 1 survive rounding.
  const double limit = bound * (1.0 + 1e-12) + 1e-12;
  std::vector<MultiIndex> out;
  MultiIndex alpha(d, 0);
  std::function<void(std::size_t, double)> rec = [&](std::size_t i, double sum) {
    if (i == d) {
      out.push_back(alpha);
      return;
    }
    for (unsigned k = 0;; ++k) {
      const double s = sum + part(i, k);
      if (s > limit) break;
      alpha[i] = k;
      rec(i + 1, s);
    }
    alpha[i] = 0;
  };
  rec(0, 0.0);
  return out;
}

}  // namespace

bool graded_less(const MultiIndex& x, const MultiIndex& y) {
  const unsigned sx = std::accumulate(x.begin(), x.end(), 0u);
  const unsigned sy = std::accumulate(y.begin(), y.end(), 0u);
  if (sx != sy) return sx < sy;
  return std::lexicographical_compare(y.begin(), y.end(), x.begin(), x.end());
}

MultiIndexSet::MultiIndexSet(std::size_t dimension, std::vector<MultiIndex> indices)
    : dimension_(dimension), indices_(std::move(indices)), max_degrees_(dimension, 0) {
  std::sort(indices_.begin(), indices_.end(), graded_less);
  for (std::size_t k = 0; k < indices_.size(); ++k) {
    positions_.emplace(indices_[k], k);
    for (std::size_t i = 0; i < dimension_; ++i) {
      max_degrees_[i] = std::max(max_degrees_[i], indices_[k][i]);
    }
  }
}

MultiIndexSet MultiIndexSet::total_degree(std::size_t dimension, unsigned degree) {
  return hyperbolic(dimension, degree, 1.0);
}

MultiIndexSet MultiIndexSet::hyperbolic(std::size_t dimension, unsigned degree, double q) {
  check_dimension(dimension);
  return anisotropic(std::vector<double>(dimension, 1.0), degree, q);
}

MultiIndexSet MultiIndexSet::anisotropic(const std::vector<double>& weights, unsigned degree,
                                         double q) {
  check_dimension(weights.size());
  check_q(q);
  for (double w : weights) {
    if (!(std::isfinite(w) && w > 0.0)) {
      throw std::invalid_argument("weights: " + std::to_string(w) +
                                  ": expected finite weights > 0");
    }
  }
  // Compare sum (w_i alpha_i)^q with degree^q, avoiding the 1/q root.
  const double bound = std::pow(static_cast<double>(degree), q);
  auto part = [&](std::size_t i, unsigned k) { return k == 0 ? 0.0 : std::pow(weights[i] * k, q); };
  return MultiIndexSet(weights.size(), enumerate(weights.size(), bound, part));
}

MultiIndexSet MultiIndexSet::tensor(const std::vector<unsigned>& max_degrees) {
  check_dimension(max_degrees.size());
  // part = 0 while within the box and "infinite" beyond it.
  auto part = [&](std::size_t i, unsigned k) { return k <= max_degrees[i] ? 0.0 : 2.0; };
  return MultiIndexSet(max_degrees.size(), enumerate(max_degrees.size(), 1.0, part));
}

MultiIndexSet MultiIndexSet::from_list(std::size_t dimension, std::vector<MultiIndex> indices) {
  check_dimension(dimension);
  if (indices.empty()) throw std::invalid_argument("indices: empty: expected at least one term");
  for (const auto& a : indices) {
    if (a.size() != dimension) {
      throw std::invalid_argument("indices: a multi-index of length " + std::to_string(a.size()) +
                                  ": expected " + std::to_string(dimension));
    }
  }
  MultiIndexSet set(dimension, std::move(indices));
  if (set.positions_.size() != set.indices_.size()) {
    throw std::invalid_argument("indices: duplicate multi-index: expected distinct terms");
  }
  return set;
}

std::optional<std::size_t> MultiIndexSet::find(const MultiIndex& alpha) const {
  const auto it = positions_.find(alpha);
  if (it == positions_.end()) return std::nullopt;
  return it->second;
}

unsigned MultiIndexSet::total_degree() const {
  unsigned m = 0;
  for (const auto& a : indices_) m = std::max(m, std::accumulate(a.begin(), a.end(), 0u));
  return m;
}

MultiIndexSet MultiIndexSet::subset(const std::vector<std::size_t>& positions) const {
  std::vector<MultiIndex> out;
  out.reserve(positions.size());
  for (std::size_t p : positions) out.push_back(indices_.at(p));
  return from_list(dimension_, std::move(out));
}

}  // namespace gsashape::surrogate
