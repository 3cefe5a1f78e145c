#include "surrogate/fit.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;
using std::numbers::pi;

namespace {

constexpr double kA = 7.0, kB = 0.1;

// Ishigami in germ coordinates z in [-1, 1]^3, x = pi z.
double ishigami(const Eigen::Ref<const Eigen::VectorXd>& z) {
  const double x1 = pi * z[0], x2 = pi * z[1], x3 = pi * z[2];
  return std::sin(x1) + kA * std::sin(x2) * std::sin(x2) + kB * std::pow(x3, 4) * std::sin(x1);
}

struct IshigamiExact {
  double v1 = 0.5 * std::pow(1.0 + kB * std::pow(pi, 4) / 5.0, 2);
  double v2 = kA * kA / 8.0;
  double v13 = kB * kB * std::pow(pi, 8) * (1.0 / 18.0 - 1.0 / 50.0);
  double v = v1 + v2 + v13;
};

// Sobol g-function on [0, 1]^4, x = (z + 1) / 2.
const double kG[4] = {0.0, 1.0, 4.5, 9.0};
double gfun(const Eigen::Ref<const Eigen::VectorXd>& z) {
  double f = 1.0;
  for (int i = 0; i < 4; ++i) f *= (std::abs(2.0 * (z[i] + 1.0) - 2.0) + kG[i]) / (1.0 + kG[i]);
  return f;
}

Eigen::VectorXd apply(double (*f)(const Eigen::Ref<const Eigen::VectorXd>&),
                      const Eigen::Ref<const Eigen::MatrixXd>& pts) {
  Eigen::VectorXd y(pts.rows());
  for (Eigen::Index k = 0; k < pts.rows(); ++k) y[k] = f(pts.row(k).transpose());
  return y;
}

Eigen::MatrixXd uniform_points(Eigen::Index n, Eigen::Index d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd p(n, d);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = u(rng);
  return p;
}

void check_invariants(const ChaosExpansion& e) {
  const Eigen::VectorXd s = e.sobol_first(), t = e.sobol_total(), sh = e.shapley();
  // Sums of squares of the same coefficients: rounding only.
  const double tol = 64 * kEps;
  CHECK_NEAR(sh.sum(), 1.0, tol);
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    CHECK(s[i] <= sh[i] + tol);
    CHECK(sh[i] <= t[i] + tol);
  }
}

}  // namespace

TEST_CASE("Ishigami by projection matches the analytic moments, Sobol and Shapley to 1e-6") {
  const std::vector<OrthonormalFamily> f(3, OrthonormalFamily::legendre());
  // The product of the two Gauss rules integrates psi_a psi_b exactly for a tensor basis of degree
  // n_i - 1, so projection is exact up to aliasing of the tail: sin(pi z) needs degree ~15 and
  // sin^2(pi z) ~19 before the Legendre coefficients drop below 1e-8; z^4 needs degree 4.
  const std::vector<unsigned> n = {18, 22, 5};
  const auto rule = tensor_gauss_grid(f, n);
  const PolynomialBasis basis(f, MultiIndexSet::tensor({17, 21, 4}));
  const Eigen::VectorXd y = apply(ishigami, rule.nodes);
  const Fitter fitter(basis, rule);
  const auto fit = fitter.fit_one(y);
  REQUIRE(fit.ok());
  const auto& e = *fit.expansion;
  const IshigamiExact x;
  constexpr double kTol = 1e-6;  // the accuracy target
  CHECK_NEAR(e.mean(), kA / 2.0, kTol);
  CHECK_NEAR(e.variance(), x.v, kTol * x.v);
  CHECK_NEAR(e.sobol_first(0), x.v1 / x.v, kTol);
  CHECK_NEAR(e.sobol_first(1), x.v2 / x.v, kTol);
  CHECK_NEAR(e.sobol_first(2), 0.0, kTol);
  CHECK_NEAR(e.sobol_total(0), (x.v1 + x.v13) / x.v, kTol);
  CHECK_NEAR(e.sobol_total(1), x.v2 / x.v, kTol);
  CHECK_NEAR(e.sobol_total(2), x.v13 / x.v, kTol);
  CHECK_NEAR(e.shapley(0), (x.v1 + x.v13 / 2) / x.v, kTol);
  CHECK_NEAR(e.shapley(1), x.v2 / x.v, kTol);
  CHECK_NEAR(e.shapley(2), x.v13 / 2 / x.v, kTol);
  CHECK_NEAR(e.sobol_interaction({true, false, true}), x.v13 / x.v, kTol);
  CHECK_NEAR(x.v, 13.8446, 1e-4);  // the rounded figure
  check_invariants(e);
  // The streaming projection gives the same coefficients.
  const Eigen::MatrixXd c = project(basis, rule, y);
  CHECK((c.col(0) - e.coefficients()).cwiseAbs().maxCoeff() <= 1e3 * kEps);
  // A full tensor basis on its own grid interpolates (h_i = 1): no LOO information.
  CHECK(std::isinf(fit.loo_error));
  CHECK(fit.empirical_error < 1e-20);
}

TEST_CASE("g-function: projection errors fall as the degree rises") {
  const std::vector<OrthonormalFamily> f(4, OrthonormalFamily::legendre());
  double v_exact = 1.0;
  for (double a : kG) v_exact *= 1.0 + 1.0 / (3.0 * (1.0 + a) * (1.0 + a));
  v_exact -= 1.0;
  // Degree p on a tensor Gauss grid of p + 2 points per input (products of degree
  // <= 2p integrated exactly); |4x - 2| has a kink, so the error is algebraic, not spectral.
  std::vector<double> err_mean, err_var;
  for (unsigned p : {2u, 4u, 8u, 16u}) {
    const auto rule = tensor_gauss_grid(f, std::vector<unsigned>(4, p + 2));
    const PolynomialBasis basis(f, MultiIndexSet::hyperbolic(4, p, 0.75));
    const ChaosExpansion e(basis, project(basis, rule, apply(gfun, rule.nodes)).col(0));
    err_mean.push_back(std::abs(e.mean() - 1.0));
    err_var.push_back(std::abs(e.variance() - v_exact) / v_exact);
    INFO("p = " << p << " mean error " << err_mean.back() << " variance error " << err_var.back());
    check_invariants(e);
    if (err_mean.size() > 1) {
      CHECK(err_mean.back() < err_mean[err_mean.size() - 2]);
      CHECK(err_var.back() < err_var[err_var.size() - 2]);
    }
  }
  // Rates (docs/surrogate.md): measured orders from p = 2 to 16 are 1.50 (variance) and
  // 1.39 (mean). Require order >= 1 overall (a factor 8 over p = 2 .. 16) and a clear
  // fall (factor 1.5) at every doubling.
  for (std::size_t k = 1; k < err_var.size(); ++k) {
    CHECK(err_var[k - 1] / err_var[k] > 1.5);
    CHECK(err_mean[k - 1] / err_mean[k] > 1.5);
  }
  CHECK(err_var.front() / err_var.back() > 8.0);
  CHECK(err_mean.front() / err_mean.back() > 8.0);
}

TEST_CASE("OLS recovers a polynomial exactly and reports a tiny corrected LOO") {
  const std::vector<OrthonormalFamily> f = {OrthonormalFamily::legendre(),
                                            OrthonormalFamily::hermite()};
  const PolynomialBasis basis(f, MultiIndexSet::total_degree(2, 3));
  Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(10, 1.0, 2.0);
  Eigen::MatrixXd pts = uniform_points(40, 2, 7);
  const Eigen::VectorXd y = basis.design_matrix(pts) * c;
  for (QrBackend be :
       {QrBackend::kHouseholder, QrBackend::kColPivHouseholder, QrBackend::kSuiteSparse}) {
    FitOptions o;
    o.least_squares.backend = be;
    const Fitter fitter(basis, pts, o);
    const auto fit = fitter.fit_one(y);
    REQUIRE(fit.ok());
    CHECK((fit.expansion->coefficients() - c).cwiseAbs().maxCoeff() <= 1e4 * kEps);
    CHECK(fit.loo_error < 1e-20);
    check_invariants(*fit.expansion);
  }
}

TEST_CASE("OLS LOO on a noisy fit is above the training error, and validation agrees") {
  const std::vector<OrthonormalFamily> f(3, OrthonormalFamily::legendre());
  const Eigen::MatrixXd train = uniform_points(300, 3, 11), test = uniform_points(2000, 3, 12);
  const Fitter fitter(PolynomialBasis(f, MultiIndexSet::total_degree(3, 6)), train);
  const auto fit = fitter.fit_one(apply(ishigami, train));
  REQUIRE(fit.ok());
  CHECK(fit.loo_error > fit.empirical_error);
  const auto val = validate(*fit.expansion, test, apply(ishigami, test));
  // The LOO estimates the generalisation error: within a factor 3 of the held-out error.
  const double held_out = val.relative_rmse * val.relative_rmse;
  CHECK(fit.loo_error < 3.0 * held_out);
  CHECK(fit.loo_error > held_out / 3.0);
  CHECK_NEAR(val.q2, 1.0 - held_out, 1e-2);
  check_invariants(*fit.expansion);
}

TEST_CASE("LARS and OMP Fitters recover a sparse polynomial from fewer runs than terms") {
  const std::vector<OrthonormalFamily> f(5, OrthonormalFamily::legendre());
  const PolynomialBasis basis(f, MultiIndexSet::total_degree(5, 4));  // 126 terms
  const Eigen::MatrixXd pts = uniform_points(60, 5, 3);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(126);
  c[0] = 3.0;
  c[2] = -1.0;
  c[9] = 0.5;
  c[40] = 2.0;
  c[100] = -0.7;
  const Eigen::VectorXd y = basis.design_matrix(pts) * c;
  CHECK_THROWS_WITH(Fitter(basis, pts), Catch::Contains("runs = 60"));  // OLS cannot
  for (FitMethod m : {FitMethod::kLars, FitMethod::kOmp}) {
    FitOptions o;
    o.method = m;
    const Fitter fitter(basis, pts, o);
    const auto fit = fitter.fit_one(y);
    INFO(to_string(m));
    REQUIRE(fit.ok());
    if (m == FitMethod::kOmp) CHECK(fit.expansion->basis().size() == 5);
    // Every selected coefficient equals the true one (0 for terms outside the support),
    // and every true term was selected.
    std::size_t found = 0;
    for (std::size_t k = 0; k < fit.expansion->basis().size(); ++k) {
      const auto pos = *basis.indices().find(fit.expansion->basis().indices()[k]);
      CHECK_NEAR(fit.expansion->coefficients()[k], c[pos], 1e4 * kEps);
      found += c[pos] != 0.0;
    }
    CHECK(found == 5);
    check_invariants(*fit.expansion);
  }
}

TEST_CASE("one Fitter serves many outputs, from many threads, with the same numbers") {
  const std::vector<OrthonormalFamily> f(3, OrthonormalFamily::legendre());
  const Eigen::MatrixXd pts = uniform_points(200, 3, 5);
  const Fitter fitter(PolynomialBasis(f, MultiIndexSet::total_degree(3, 5)), pts);
  Eigen::MatrixXd y(200, 2);
  y.col(0) = apply(ishigami, pts);
  y.col(1) = pts.rowwise().squaredNorm();
  const auto both = fitter.fit(y);
  REQUIRE(both.size() == 2);
  // sum z_i^2 is in the basis: exact.
  CHECK_NEAR(both[1].expansion->mean(), 1.0, 1e3 * kEps);
  std::vector<Eigen::VectorXd> results(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back(
        [&, t] { results[t] = fitter.fit_one(y.col(t % 2)).expansion->coefficients(); });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) CHECK(results[t] == both[t % 2].expansion->coefficients());
}

TEST_CASE("degree adaptivity picks the degree with the smallest corrected LOO") {
  const std::vector<OrthonormalFamily> f(2, OrthonormalFamily::legendre());
  const Eigen::MatrixXd pts = uniform_points(80, 2, 9);
  // A degree-3 polynomial: degree 3 is exact; higher degrees only add variance to the LOO.
  const PolynomialBasis truth(f, MultiIndexSet::total_degree(2, 3));
  Eigen::MatrixXd y(80, 1);
  y.col(0) = truth.design_matrix(pts) * Eigen::VectorXd::LinSpaced(10, -1.0, 1.0);
  AdaptiveOptions o;
  o.max_degree = 8;
  o.qnorms = {0.5, 1.0};
  const auto a = fit_adaptive(f, pts, y, o);
  REQUIRE(a.outputs[0].ok());
  CHECK(a.degree[0] >= 3);
  CHECK(a.outputs[0].loo_error < 1e-20);
  o.min_degree = 9;
  CHECK_THROWS_AS(fit_adaptive(f, pts, y, o), std::invalid_argument);
}

TEST_CASE("bad input: NaN values, wrong sizes, unknown method") {
  const std::vector<OrthonormalFamily> f(2, OrthonormalFamily::legendre());
  const Eigen::MatrixXd pts = uniform_points(20, 2, 1);
  const Fitter fitter(PolynomialBasis(f, MultiIndexSet::total_degree(2, 2)), pts);
  Eigen::VectorXd y = Eigen::VectorXd::Ones(20);
  y[4] = std::nan("");
  CHECK_THROWS_WITH(fitter.fit_one(y), Catch::Contains("values: run 4"));
  CHECK_THROWS_AS(fitter.fit_one(Eigen::VectorXd::Ones(19)), std::invalid_argument);
  CHECK_THROWS_AS(fit_method_from_string("kriging"), std::invalid_argument);
  FitOptions o;
  o.method = FitMethod::kProjection;
  CHECK_THROWS_AS(Fitter(PolynomialBasis(f, MultiIndexSet::total_degree(2, 2)), pts, o),
                  std::invalid_argument);
  // Duplicated runs: fewer distinct points than terms gives a rank-deficient status, no garbage.
  Eigen::MatrixXd dup(12, 2);
  for (int k = 0; k < 12; ++k) dup.row(k) = pts.row(k % 4);
  const Fitter bad(PolynomialBasis(f, MultiIndexSet::total_degree(2, 2)), dup);
  const auto fit = bad.fit_one(Eigen::VectorXd::Ones(12));
  CHECK_FALSE(fit.ok());
  CHECK(fit.report.status == LeastSquaresStatus::kRankDeficient);
}

TEST_CASE("FitOptions and AdaptiveOptions validate, naming the field") {
  FitOptions f;
  CHECK_NOTHROW(f.validate());
  f.sparse.stall_steps = 0;
  CHECK_THROWS_WITH(f.validate(), Catch::Contains("stall_steps"));
  f = {};
  f.least_squares.sparse_density = -1.0;
  CHECK_THROWS_WITH(f.validate(), Catch::Contains("sparse_density"));
  AdaptiveOptions a;
  CHECK_NOTHROW(a.validate());
  a.min_degree = 3;
  a.max_degree = 2;
  CHECK_THROWS_WITH(a.validate(), Catch::Contains("degree"));
  a = {};
  a.qnorms = {};
  CHECK_THROWS_WITH(a.validate(), Catch::Contains("qnorms"));
  a.qnorms = {0.0};
  CHECK_THROWS_WITH(a.validate(), Catch::Contains("qnorms = 0"));
  a = {};
  a.patience = 0;
  CHECK_THROWS_WITH(a.validate(), Catch::Contains("patience"));
}
