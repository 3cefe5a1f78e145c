#include "surrogate/basis.hpp"

#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

TEST_CASE("basis values are products of univariate orthonormal polynomials") {
  const PolynomialBasis b({OrthonormalFamily::legendre(), OrthonormalFamily::hermite()},
                          MultiIndexSet::total_degree(2, 3));
  const Eigen::Vector2d z(0.3, -1.2);
  const Eigen::VectorXd v = b.evaluate(z);
  const auto pl = OrthonormalFamily::legendre().evaluate(z[0], 3);
  const auto ph = OrthonormalFamily::hermite().evaluate(z[1], 3);
  for (std::size_t k = 0; k < b.size(); ++k) {
    const auto& a = b.indices()[k];
    CHECK_NEAR(v[k], pl[a[0]] * ph[a[1]], 4 * kEps);
  }
  Eigen::MatrixXd pts(2, 2);
  pts << 0.3, -1.2, -0.5, 0.7;
  const Eigen::MatrixXd psi = b.design_matrix(pts);
  CHECK((psi.row(0).transpose() - v).cwiseAbs().maxCoeff() == 0.0);
  CHECK_THROWS_AS(b.design_matrix(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
  CHECK_THROWS_AS(
      PolynomialBasis({OrthonormalFamily::legendre()}, MultiIndexSet::total_degree(2, 1)),
      std::invalid_argument);
  CHECK(b.subset({0, 4}).size() == 2);
}
