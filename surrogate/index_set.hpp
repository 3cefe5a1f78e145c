#pragma once
// Multi-index sets as values with a bijection position <-> multi-index
// (OpenTURNS EnumerateFunction style). Positions are graded: by total degree,
// then in decreasing lexicographic order, so position 0 is always the constant
// term and (for d = 2) the order is (0,0) (1,0) (0,1) (2,0) (1,1) (0,2) ...
#include <cstddef>
#include <map>
#include <optional>
#include <vector>

namespace gsashape::surrogate {

using MultiIndex = std::vector<unsigned>;

class MultiIndexSet {
 public:
  /// All alpha with |alpha|_1 <= degree.
  /// @throws std::invalid_argument naming "dimension" if 0.
  static MultiIndexSet total_degree(std::size_t dimension, unsigned degree);
  /// Hyperbolic set (sum alpha_i^q)^(1/q) <= degree, 0 < q <= 1 (q = 1: total degree).
  /// @throws std::invalid_argument naming "qnorm" outside (0, 1] or "dimension" if 0.
  static MultiIndexSet hyperbolic(std::size_t dimension, unsigned degree, double q);
  /// Full tensor set alpha_i <= max_degrees[i] (dimension = max_degrees.size()).
  static MultiIndexSet tensor(const std::vector<unsigned>& max_degrees);
  /// Anisotropic q-norm set (sum (w_i alpha_i)^q)^(1/q) <= degree with weights
  /// w_i > 0 (larger weight: fewer terms in that input).
  /// @throws std::invalid_argument naming "weights" or "qnorm".
  static MultiIndexSet anisotropic(const std::vector<double>& weights, unsigned degree,
                                   double q = 1.0);
  /// An explicit list (duplicates rejected; stored in the graded order).
  /// @throws std::invalid_argument naming "indices" for a wrong length, a duplicate or an empty
  /// list.
  static MultiIndexSet from_list(std::size_t dimension, std::vector<MultiIndex> indices);

  std::size_t dimension() const { return dimension_; }
  std::size_t size() const { return indices_.size(); }
  /// The multi-index at `position` (< size()).
  const MultiIndex& operator[](std::size_t position) const { return indices_[position]; }
  const std::vector<MultiIndex>& indices() const { return indices_; }
  /// Position of `alpha`, if it belongs to the set.
  std::optional<std::size_t> find(const MultiIndex& alpha) const;
  /// Largest alpha_i over the set, per input.
  const std::vector<unsigned>& max_degrees() const { return max_degrees_; }
  /// Largest total degree |alpha|_1 over the set.
  unsigned total_degree() const;
  /// The subset at `positions` (in the graded order of this set).
  MultiIndexSet subset(const std::vector<std::size_t>& positions) const;

 private:
  MultiIndexSet(std::size_t dimension, std::vector<MultiIndex> indices);
  std::size_t dimension_ = 0;
  std::vector<MultiIndex> indices_;
  std::map<MultiIndex, std::size_t> positions_;
  std::vector<unsigned> max_degrees_;
};

/// Degree-graded, decreasing-lexicographic order used for positions.
bool graded_less(const MultiIndex& x, const MultiIndex& y);

}  // namespace gsashape::surrogate
