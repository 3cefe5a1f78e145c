#include "surrogate/chaos.hpp"

#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

TEST_CASE("moments, Sobol indices and Shapley effects follow from the coefficients") {
  // f = 2 + 1 psi_(1,0,0) + 2 psi_(0,1,0) + 3 psi_(1,1,0) + 1 psi_(0,2,1): V = 1 + 4 + 9 + 1 = 15.
  const auto set =
      MultiIndexSet::from_list(3, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 1}});
  Eigen::VectorXd c(5);
  for (std::size_t k = 0; k < set.size(); ++k) {
    const auto& a = set[k];
    c[k] = a == MultiIndex{0, 0, 0}   ? 2.0
           : a == MultiIndex{1, 0, 0} ? 1.0
           : a == MultiIndex{0, 1, 0} ? 2.0
           : a == MultiIndex{1, 1, 0} ? 3.0
                                      : 1.0;
  }
  const ChaosExpansion e(
      PolynomialBasis(std::vector<OrthonormalFamily>(3, OrthonormalFamily::legendre()), set), c);
  const double tol = 16 * kEps;
  CHECK_NEAR(e.mean(), 2.0, tol);
  CHECK_NEAR(e.variance(), 15.0, tol);
  CHECK_NEAR(e.sobol_first(0), 1.0 / 15, tol);
  CHECK_NEAR(e.sobol_first(1), 4.0 / 15, tol);
  CHECK_NEAR(e.sobol_first(2), 0.0, tol);
  CHECK_NEAR(e.sobol_total(0), 10.0 / 15, tol);
  CHECK_NEAR(e.sobol_total(1), 14.0 / 15, tol);
  CHECK_NEAR(e.sobol_total(2), 1.0 / 15, tol);
  CHECK_NEAR(e.shapley(0), (1.0 + 9.0 / 2) / 15, tol);
  CHECK_NEAR(e.shapley(1), (4.0 + 9.0 / 2 + 1.0 / 2) / 15, tol);
  CHECK_NEAR(e.shapley(2), 0.5 / 15, tol);
  CHECK_NEAR(e.shapley().sum(), 1.0, tol);
  CHECK_NEAR(e.sobol_closed({true, true, false}), 14.0 / 15, tol);
  CHECK_NEAR(e.sobol_interaction({true, true, false}), 9.0 / 15, tol);
  CHECK_NEAR(e.sobol_total({false, true, true}), 14.0 / 15, tol);
  CHECK_THROWS_AS(e.sobol_first(3), std::invalid_argument);
  CHECK_THROWS_AS(e.sobol_closed({true}), std::invalid_argument);
  // Evaluation is the dot product with the basis.
  const Eigen::Vector3d z(0.2, -0.4, 0.9);
  CHECK_NEAR(e.evaluate(z), e.basis().evaluate(z).dot(c), tol);
}

TEST_CASE("a constant expansion has zero variance and zero indices") {
  const ChaosExpansion e(
      PolynomialBasis({OrthonormalFamily::hermite()}, MultiIndexSet::total_degree(1, 2)),
      Eigen::Vector3d(5.0, 0.0, 0.0));
  CHECK(e.variance() == 0.0);
  CHECK(e.sobol_first(0) == 0.0);
  CHECK(e.shapley(0) == 0.0);
  CHECK_THROWS_AS(ChaosExpansion(PolynomialBasis({OrthonormalFamily::hermite()},
                                                 MultiIndexSet::from_list(1, {{1}})),
                                 Eigen::VectorXd::Ones(1)),
                  std::invalid_argument);
}
