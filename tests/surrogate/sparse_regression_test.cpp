#include "surrogate/sparse_regression.hpp"

#include <algorithm>
#include <random>

#include "surrogate/basis.hpp"
#include "test_support.hpp"

using namespace gsashape::surrogate;

TEST_CASE("LARS and OMP select exactly the support of a sparse polynomial") {
  // 4 inputs, total degree 5: 126 terms; 7 true terms; 50 runs (< 126 terms).
  const std::vector<OrthonormalFamily> f(4, OrthonormalFamily::legendre());
  const PolynomialBasis basis(f, MultiIndexSet::total_degree(4, 5));
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd pts(50, 4);
  for (Eigen::Index i = 0; i < pts.size(); ++i) pts.data()[i] = u(rng);
  const Eigen::MatrixXd psi = basis.design_matrix(pts);
  const std::vector<Eigen::Index> truth = {0, 1, 3, 7, 20, 55, 110};
  Eigen::VectorXd c = Eigen::VectorXd::Zero(126);
  for (std::size_t k = 0; k < truth.size(); ++k) c[truth[k]] = 1.0 + 0.5 * static_cast<double>(k);
  const Eigen::VectorXd y = psi * c;
  const SparseDesign design(psi, 0);
  for (SparseMethod m : {SparseMethod::kLars, SparseMethod::kOmp}) {
    auto sel = design.select(y, m);
    std::sort(sel.columns.begin(), sel.columns.end());
    INFO((m == SparseMethod::kLars ? "lars" : "omp"));
    // OMP adds exactly the true terms; LARS may let a few others in on its way (its
    // equiangular steps do not remove variables), whose OLS coefficients are then 0.
    if (m == SparseMethod::kOmp) {
      CHECK(sel.columns == truth);
    } else {
      CHECK(std::includes(sel.columns.begin(), sel.columns.end(), truth.begin(), truth.end()));
      CHECK(sel.columns.size() < 50u);
    }
    CHECK(sel.loo_error <= 1e-20);  // exact fit: the residuals are rounding only
  }
  CHECK_THROWS_AS(design.select(Eigen::VectorXd::Ones(10), SparseMethod::kLars),
                  std::invalid_argument);
}

TEST_CASE("SparseOptions::validate rejects a path that could never continue") {
  SparseOptions o;
  CHECK_NOTHROW(o.validate());
  o.stall_steps = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("stall_steps = 0"));
}
