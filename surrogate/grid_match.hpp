#pragma once
// Recognising a tensor Gauss grid in given runs (e.g. a CSV of flights made
// elsewhere): whether germ points are exactly the nodes of the n_1 x ... x n_d
// Gauss rules of the families, each node once, so that pseudo-spectral
// projection applies with the product weights.
#include <Eigen/Core>
#include <vector>

#include "surrogate/polynomials.hpp"
#include "surrogate/quadrature.hpp"

namespace gsashape::surrogate {

struct GridMatch {
  enum class Problem {
    kNone,        ///< the runs are the full tensor grid
    kNotANode,    ///< run `run`, input `input`: not a node of the `points[input]`-point rule
    kRepeated,    ///< run `run` repeats a node
    kIncomplete,  ///< fewer (or more) runs than nodes
  };
  Problem problem = Problem::kNone;
  QuadratureRule rule;          ///< the runs (in their order) and the product weights
  std::vector<unsigned> points;  ///< distinct values per input = the rule's points
  Eigen::Index run = 0, input = 0;  ///< where the problem is
  bool ok() const { return problem == Problem::kNone; }
};

/// Matches germ points (rows = runs) to the tensor Gauss grid of `families`,
/// each input's rule having as many points as the input has distinct values.
/// Values within `tolerance` (relative, at least absolute) of a node are that node.
/// @throws std::invalid_argument naming "families" if their number is not points.cols().
GridMatch match_tensor_gauss_grid(const Eigen::Ref<const Eigen::MatrixXd>& points,
                                  const std::vector<OrthonormalFamily>& families,
                                  double tolerance);

}  // namespace gsashape::surrogate
