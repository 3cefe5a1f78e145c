#include "surrogate/grid_match.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace gsashape::surrogate {

GridMatch match_tensor_gauss_grid(const Eigen::Ref<const Eigen::MatrixXd>& z,
                                  const std::vector<OrthonormalFamily>& families,
                                  double tolerance) {
  const Eigen::Index n = z.rows(), d = z.cols();
  if (families.size() != static_cast<std::size_t>(d)) {
    throw std::invalid_argument("families: " + std::to_string(families.size()) +
                                ": expected one per input (" + std::to_string(d) + ")");
  }
  GridMatch m;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  m.points.assign(static_cast<std::size_t>(d), 0);
  std::vector<std::vector<int>> node_of(static_cast<std::size_t>(d), std::vector<int>(n));
  for (Eigen::Index i = 0; i < d; ++i) {
    std::vector<double> v(n);
    for (Eigen::Index k = 0; k < n; ++k) v[static_cast<std::size_t>(k)] = z(k, i);
    std::sort(v.begin(), v.end());
    unsigned distinct = 0;
    for (std::size_t k = 0; k < v.size(); ++k) distinct += (k == 0 || v[k] - v[k - 1] > tolerance);
    m.points[static_cast<std::size_t>(i)] = distinct;
    const auto rule = families[static_cast<std::size_t>(i)].gauss(distinct);
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index best = 0;
      (rule.nodes.array() - z(k, i)).abs().minCoeff(&best);
      if (std::abs(rule.nodes[best] - z(k, i)) > tolerance * std::max(1.0, std::abs(z(k, i)))) {
        m.problem = GridMatch::Problem::kNotANode;
        m.run = k;
        m.input = i;
        return m;
      }
      node_of[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = static_cast<int>(best);
      w[k] *= rule.weights[best];
    }
  }
  std::set<std::vector<int>> seen;
  for (Eigen::Index k = 0; k < n; ++k) {
    std::vector<int> key(static_cast<std::size_t>(d));
    for (Eigen::Index i = 0; i < d; ++i) {
      key[static_cast<std::size_t>(i)] =
          node_of[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
    }
    if (!seen.insert(key).second) {
      m.problem = GridMatch::Problem::kRepeated;
      m.run = k;
      return m;
    }
  }
  double total = 1.0;
  for (unsigned p : m.points) total *= p;
  if (static_cast<double>(n) != total) {
    m.problem = GridMatch::Problem::kIncomplete;
    return m;
  }
  m.rule = {z, w};
  return m;
}

}  // namespace gsashape::surrogate
