#include "surrogate/combination.hpp"

#include <set>

#include "surrogate/basis.hpp"
#include "surrogate/index_set.hpp"
#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

namespace {

// The sum of the tensor spaces P_{e(l_1)} x P_{e(l_2)} over l_1 + l_2 = level, for the
// Clenshaw-Curtis sequence (e(0) = 0, e(l) = 2^l): the space the nested combination
// technique reproduces exactly.
MultiIndexSet cc_sum_space(unsigned level) {
  auto degree = [](unsigned l) { return l == 0 ? 0u : 1u << l; };
  std::set<MultiIndex> all;
  for (unsigned l1 = 0; l1 <= level; ++l1) {
    const unsigned e1 = degree(l1), e2 = degree(level - l1);
    for (unsigned a = 0; a <= e1; ++a)
      for (unsigned b = 0; b <= e2; ++b) all.insert(MultiIndex{a, b});
  }
  return MultiIndexSet::from_list(2, std::vector<MultiIndex>(all.begin(), all.end()));
}

// A polynomial with O(1) coefficients c_k = 1 / (1 + k) on `set`.
ChaosExpansion polynomial_on(const std::vector<OrthonormalFamily>& f, const MultiIndexSet& set) {
  Eigen::VectorXd c(static_cast<Eigen::Index>(set.size()));
  for (Eigen::Index k = 0; k < c.size(); ++k) c(k) = 1.0 / (1.0 + static_cast<double>(k));
  return ChaosExpansion(PolynomialBasis(f, set), c);
}

// Each component solve is a Vandermonde system at Clenshaw-Curtis nodes of degree <= 16
// (condition well below 1e2); O(1) coefficients, a few dozen terms of size <= sqrt(2 * 16 + 1)
// at each test point, summed over at most 2 d components: 1e4 eps bounds the rounding.
constexpr double kReproductionTolerance = 1e4 * kEps;

}  // namespace

TEST_CASE("combination technique: the Clenshaw-Curtis grids have 1, 5, 13, 29, 65 nodes in 2-D") {
  const std::vector<OrthonormalFamily> f(2, OrthonormalFamily::legendre());
  const std::vector<Eigen::Index> expected = {1, 5, 13, 29, 65};
  for (unsigned level = 0; level < expected.size(); ++level) {
    const CombinationInterpolator c(f, level, SparseRule::kClenshawCurtis);
    CHECK(c.nodes().rows() == expected[level]);
    CHECK(c.nodes().cols() == 2);
  }
  CHECK(CombinationInterpolator::default_rule(f) == SparseRule::kClenshawCurtis);
  CHECK(CombinationInterpolator::default_rule({OrthonormalFamily::legendre(),
                                               OrthonormalFamily::hermite()}) ==
        SparseRule::kGauss);
}

TEST_CASE("combination technique reproduces every polynomial of its space exactly") {
  const std::vector<OrthonormalFamily> f(2, OrthonormalFamily::legendre());
  for (unsigned level = 1; level <= 4; ++level) {
    INFO("level " << level);
    const CombinationInterpolator c(f, level, SparseRule::kClenshawCurtis);
    const ChaosExpansion p = polynomial_on(f, cc_sum_space(level));
    const ChaosExpansion q = c.expansion(p.evaluate_rows(c.nodes()));
    // Same function at points that are not nodes, and the same statistics.
    Eigen::MatrixXd test(7, 2);
    test << 0.13, -0.71, -0.95, 0.4, 0.0, 0.33, 0.77, 0.77, -0.2, -0.9, 0.61, 0.05, 0.99, -0.5;
    const Eigen::VectorXd diff = p.evaluate_rows(test) - q.evaluate_rows(test);
    CHECK(diff.cwiseAbs().maxCoeff() <= kReproductionTolerance);
    CHECK_NEAR(q.mean(), p.mean(), kReproductionTolerance);
    CHECK_NEAR(q.variance(), p.variance(), kReproductionTolerance);
    CHECK_NEAR(q.shapley(0), p.shapley(0), kReproductionTolerance);
  }
}

TEST_CASE("combination technique does not reproduce a polynomial beyond its space") {
  const std::vector<OrthonormalFamily> f(2, OrthonormalFamily::legendre());
  const CombinationInterpolator c(f, 2, SparseRule::kClenshawCurtis);
  // psi_(4,4) is outside the level-2 space (degrees (4,0), (2,2), (0,4)).
  const ChaosExpansion p = polynomial_on(f, MultiIndexSet::from_list(2, {{0, 0}, {4, 4}}));
  const ChaosExpansion q = c.expansion(p.evaluate_rows(c.nodes()));
  CHECK(std::abs(q.variance() - p.variance()) > 1e-3);
}

TEST_CASE("combination technique with Gauss rules reproduces constants on any family") {
  const std::vector<OrthonormalFamily> f = {OrthonormalFamily::hermite(),
                                            OrthonormalFamily::legendre()};
  const CombinationInterpolator c(f, 3, SparseRule::kGauss);
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(c.nodes().rows(), 3.5);
  const ChaosExpansion q = c.expansion(y);
  // Combination coefficients sum to one: the constant comes back up to rounding.
  CHECK_NEAR(q.mean(), 3.5, 64 * kEps * 3.5);
  CHECK(q.variance() <= 64 * kEps);
}

TEST_CASE("combination technique rejects bad input naming the field") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(CombinationInterpolator({}, 2, SparseRule::kGauss), Contains("families"));
  CHECK_THROWS_AS(CombinationInterpolator({OrthonormalFamily::hermite()}, 2,
                                          SparseRule::kClenshawCurtis),
                  std::invalid_argument);
  const CombinationInterpolator c({OrthonormalFamily::legendre()}, 2,
                                  SparseRule::kClenshawCurtis);
  CHECK_THROWS_WITH(c.expansion(Eigen::VectorXd::Ones(2)), Contains("values"));
  Eigen::VectorXd y = Eigen::VectorXd::Ones(c.nodes().rows());
  y(0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(c.expansion(y), Contains("values"));
}
