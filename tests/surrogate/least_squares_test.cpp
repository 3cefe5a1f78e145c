#include "surrogate/least_squares.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <limits>
#include <random>

#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

namespace {
Eigen::MatrixXd random_matrix(Eigen::Index n, Eigen::Index p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd a(n, p);
  for (Eigen::Index j = 0; j < p; ++j)
    for (Eigen::Index i = 0; i < n; ++i) a(i, j) = g(rng);
  return a;
}
const QrBackend kAll[] = {QrBackend::kHouseholder, QrBackend::kColPivHouseholder,
                          QrBackend::kSuiteSparse};
}  // namespace

TEST_CASE("every QR backend solves a consistent full-rank problem exactly") {
  const Eigen::MatrixXd a = random_matrix(40, 8, 1);
  const Eigen::MatrixXd x = random_matrix(8, 3, 2);
  const Eigen::MatrixXd b = a * x;
  for (QrBackend be : kAll) {
    LeastSquaresOptions o;
    o.backend = be;
    const LeastSquaresFactorization ls(a, o);
    INFO(to_string(be));
    REQUIRE(ls.ok());
    CHECK(ls.report().backend == be);
    CHECK(ls.report().rank == 8);
    // Backward-stable QR: error ~ cond * n eps; cond of a 40 x 8 Gaussian matrix is ~2-3.
    CHECK((ls.solve(b) - x).cwiseAbs().maxCoeff() <= 1e3 * kEps);
    // Leverages sum to the number of columns (trace of the hat matrix).
    CHECK_NEAR(ls.leverage().sum(), 8.0, 1e3 * kEps);
    const double tr = (a.transpose() * a).inverse().trace();
    CHECK_NEAR(ls.trace_inverse_gram(), tr, 1e-10 * tr);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a);
    const double cond = svd.singularValues()(0) / svd.singularValues()(7);
    CHECK_NEAR(ls.report().condition, cond, 1e-2 * cond);  // power-iteration estimate
  }
}

TEST_CASE("a rank-deficient design is reported, not solved") {
  Eigen::MatrixXd a = random_matrix(30, 6, 3);
  a.col(4) = 2.0 * a.col(1) - a.col(2);  // exact linear dependence
  for (QrBackend be : kAll) {
    LeastSquaresOptions o;
    o.backend = be;
    const LeastSquaresFactorization ls(a, o);
    INFO(to_string(be) << ": " << ls.report().message);
    CHECK_FALSE(ls.ok());
    CHECK(ls.report().status != LeastSquaresStatus::kOk);
    CHECK(ls.report().message.find("rank") != std::string::npos);
    CHECK_THROWS_AS(ls.solve(Eigen::VectorXd::Ones(30)), std::logic_error);
  }
  // Nearly dependent columns: full rank in floating point but hopeless conditioning.
  Eigen::MatrixXd c = random_matrix(30, 4, 4);
  c.col(3) = c.col(0) + 1e-13 * c.col(2);
  const LeastSquaresFactorization ill(c);
  CHECK_FALSE(ill.ok());
}

TEST_CASE("too few rows and non-finite designs are bad input") {
  CHECK_THROWS_WITH(LeastSquaresFactorization(random_matrix(5, 8, 5)), Catch::Contains("runs = 5"));
  Eigen::MatrixXd a = random_matrix(10, 2, 6);
  a(3, 1) = std::nan("");
  CHECK_THROWS_AS(LeastSquaresFactorization(a), std::invalid_argument);
  CHECK_THROWS_AS(qr_backend_from_string("lu"), std::invalid_argument);
}

TEST_CASE("auto picks SPQR only for huge sparse matrices (the measured crossover)") {
  LeastSquaresOptions o;
  CHECK(choose_backend(o, 1000000, 1000, 0.001) == QrBackend::kSuiteSparse);
  CHECK(choose_backend(o, 1000, 100, 0.01) == QrBackend::kHouseholder);
  CHECK(choose_backend(o, 100, 10, 1.0) == QrBackend::kHouseholder);
  o.backend = QrBackend::kColPivHouseholder;
  CHECK(choose_backend(o, 1000, 100, 0.01) == QrBackend::kColPivHouseholder);
}

TEST_CASE("LeastSquaresOptions::validate names the field at fault") {
  LeastSquaresOptions o;
  CHECK_NOTHROW(o.validate());
  o.max_condition = 0.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("max_condition"));
  o = {};
  o.sparse_density = 1.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("sparse_density"));
  o = {};
  o.sparse_min_entries = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("sparse_min_entries"));
  // The factorisation validates its options.
  o = {};
  o.max_condition = -1.0;
  CHECK_THROWS_WITH(LeastSquaresFactorization(Eigen::MatrixXd::Identity(4, 2), o),
                    Catch::Contains("max_condition"));
}
