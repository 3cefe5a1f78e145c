#include "surrogate/quadrature.hpp"

#include <functional>

#include "surrogate/basis.hpp"
#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

namespace {
// sum_k w_k psi_alpha(x_k) for every alpha in `set`; exact integration gives delta_{alpha, 0}.
Eigen::VectorXd integrate_basis(const std::vector<OrthonormalFamily>& f, const MultiIndexSet& set,
                                const QuadratureRule& q) {
  const PolynomialBasis b(f, set);
  return b.design_matrix(q.nodes).transpose() * q.weights;
}
}  // namespace

TEST_CASE("tensor Gauss grids integrate every psi_alpha with alpha_i <= 2 n_i - 1") {
  const std::vector<OrthonormalFamily> f = {OrthonormalFamily::legendre(),
                                            OrthonormalFamily::hermite(),
                                            OrthonormalFamily::jacobi(1.0, 0.5)};
  const std::vector<unsigned> n = {3, 4, 2};
  const auto q = tensor_gauss_grid(f, n);
  CHECK(q.nodes.rows() == 3 * 4 * 2);
  const auto set = MultiIndexSet::tensor({5, 7, 3});
  const Eigen::VectorXd v = integrate_basis(f, set, q);
  CHECK_NEAR(v[0], 1.0, 64 * kEps);
  // Orthonormal polynomials of degree <= 7 at Gauss nodes are O(10): 64 eps per term.
  CHECK(v.tail(v.size() - 1).cwiseAbs().maxCoeff() <= 1e3 * kEps);
  // One degree more in input 0 is not integrated exactly.
  const auto beyond = MultiIndexSet::from_list(3, {{0, 0, 0}, {6, 0, 0}});
  CHECK(std::abs(integrate_basis(f, beyond, q)[1]) > 1e-3);
}

TEST_CASE("Clenshaw-Curtis rules are exact to degree n - 1") {
  for (unsigned n : {1u, 2u, 3u, 5u, 9u, 17u, 33u}) {
    const auto r = clenshaw_curtis(n);
    CHECK_NEAR(r.weights.sum(), 1.0, 16 * kEps * n);
    const auto leg = OrthonormalFamily::legendre();
    const unsigned degree = n == 1 ? 1 : n - 1;
    for (unsigned k = 1; k <= degree; ++k) {
      double s = 0.0;
      for (unsigned j = 0; j < n; ++j) s += r.weights[j] * leg.evaluate(r.nodes[j], k)[k];
      INFO("n = " << n << " k = " << k);
      CHECK_NEAR(s, 0.0, 256 * kEps * n);
    }
  }
}

TEST_CASE("Smolyak grids are exact on their polynomial space") {
  // Exact on the sum over |l| = L of the tensor spaces P_{e(l_1)} x ... x P_{e(l_d)}.
  auto check = [](const std::vector<OrthonormalFamily>& f, unsigned level, SparseRule rule) {
    const auto q = smolyak_grid(f, level, rule);
    CHECK_NEAR(q.weights.sum(), 1.0, 1e3 * kEps);
    const std::size_t d = f.size();
    std::vector<MultiIndex> exact;
    std::vector<unsigned> l(d);
    std::function<void(std::size_t, unsigned)> rec = [&](std::size_t i, unsigned left) {
      if (i + 1 == d) {
        l[i] = left;
        std::vector<unsigned> e(d);
        for (std::size_t j = 0; j < d; ++j) e[j] = sparse_rule_exactness(rule, l[j]);
        const auto box = MultiIndexSet::tensor(e);
        for (const auto& a : box.indices()) exact.push_back(a);
        return;
      }
      for (unsigned v = 0; v <= left; ++v) {
        l[i] = v;
        rec(i + 1, left - v);
      }
    };
    rec(0, level);
    std::sort(exact.begin(), exact.end());
    exact.erase(std::unique(exact.begin(), exact.end()), exact.end());
    const auto set = MultiIndexSet::from_list(d, exact);
    const Eigen::VectorXd v = integrate_basis(f, set, q);
    CHECK_NEAR(v[0], 1.0, 1e3 * kEps);
    // Combination weights reach ~C(d-1, k) in size and cancel: 1e4 eps.
    CHECK(v.tail(v.size() - 1).cwiseAbs().maxCoeff() <= 1e4 * kEps);
    return q;
  };
  const std::vector<OrthonormalFamily> leg3(3, OrthonormalFamily::legendre());
  const auto cc = check(leg3, 3, SparseRule::kClenshawCurtis);
  const auto cc2 = check({OrthonormalFamily::legendre(), OrthonormalFamily::legendre()}, 2,
                         SparseRule::kClenshawCurtis);
  CHECK(cc2.nodes.rows() == 13);  // the classic level-2 2-D Clenshaw-Curtis sparse grid
  check({OrthonormalFamily::legendre(), OrthonormalFamily::hermite(),
         OrthonormalFamily::laguerre(0.5)},
        3, SparseRule::kGauss);
  // Nested rules reuse nodes: far fewer than the tensor grid of the finest rule (9^3).
  CHECK(cc.nodes.rows() < 9 * 9 * 9 / 4);
  CHECK_THROWS_AS(smolyak_grid({OrthonormalFamily::hermite()}, 2, SparseRule::kClenshawCurtis),
                  std::invalid_argument);
}
