// The curved step on the peaks' linearisation: exact answers where the
// minimum is known in closed form, weak duality where it is not.
#include "shaping/design/peak_model.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "test_support.hpp"

namespace gs = gsashape::design;
using gsashape::test::kEps;
using gsashape::test::near;

namespace {

// A linearisation of `blocks` blocks over n parameters, all weights w.
gs::PeakLinearisation with_weights(std::vector<gs::PeakBlock> blocks, double w) {
  gs::PeakLinearisation lin;
  lin.grads.ok = true;
  lin.grads.f = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(blocks.size()), 1, w);
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    blocks[b].r = static_cast<Eigen::Index>(b);
    blocks[b].o = 0;
  }
  lin.blocks = std::move(blocks);
  return lin;
}

gs::PeakSide side(std::vector<Eigen::VectorXd> grads, std::vector<double> values) {
  return gs::PeakSide{std::move(grads), std::move(values)};
}

}  // namespace

TEST_CASE("curved step: one peak per side gives the Newton step -M^-1 g", "[shaping][peak_model]") {
  const Eigen::Vector2d p(1.0, -2.0), q(0.5, 0.25);
  gs::PeakBlock b;
  b.max = side({p}, {3.0});
  b.min = side({q}, {-1.0});
  const double w = 0.7;
  const auto lin = with_weights({b}, w);
  Eigen::Matrix2d M;
  M << 2.0, 0.5, 0.5, 1.0;  // cond ~ 3
  const Eigen::Vector2d g = w * (p - q);
  const Eigen::Vector2d d = -M.inverse() * g;
  const auto st = gs::solve_curved(lin, M);
  REQUIRE(st.d.size() == 2);
  // A 2 x 2 Cholesky solve of condition ~3: a few ulps of the step.
  const double kSolve = 16 * kEps * d.norm();
  CHECK(near(st.d(0), d(0), kSolve));
  CHECK(near(st.d(1), d(1), kSolve));
  CHECK(near(st.predicted, 0.5 * g.dot(M.inverse() * g), kSolve));
  CHECK(near(st.gap, 0.0, kSolve));
  CHECK(near(gs::curved_model(lin, M, st.d), -st.predicted, kSolve));
}

TEST_CASE("curved step: a kink within reach holds the step on it", "[shaping][peak_model]") {
  // F(d) = max(d_1, -0.1 - d_1) + |d|^2 / 2: the two peaks tie at d_1 = -0.05,
  // where the subgradient 0.05 of the quadratic lies inside [-1, 1], so the
  // minimum is d = (-0.05, 0), F = -0.05 + 0.00125. Frank-Wolfe's exact line
  // search reaches it in one step (lambda = 0.475).
  gs::PeakBlock b;
  b.max = side({Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(-1.0, 0.0)}, {0.0, -0.1});
  b.min = side({Eigen::Vector2d::Zero()}, {0.0});
  const auto lin = with_weights({b}, 1.0);
  const auto st = gs::solve_curved(lin, Eigen::Matrix2d::Identity());
  REQUIRE(st.d.size() == 2);
  const double kSolve = 16 * kEps;
  CHECK(near(st.d(0), -0.05, kSolve));
  CHECK(near(st.d(1), 0.0, kSolve));
  CHECK(near(st.predicted, 0.05 - 0.00125, kSolve));
  CHECK(near(st.gap, 0.0, kSolve));
}

TEST_CASE("curved step: within its gap of every other step (weak duality)",
          "[shaping][peak_model]") {
  // Random blocks like the paper's problem's, smaller: the dual value is a
  // lower bound of F everywhere, so F(d) >= F(d*) - gap for any d.
  std::mt19937 rng(20261224);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> below(-0.5, 0.0);
  constexpr int kParams = 5, kBlocks = 40, kCandidates = 4;
  auto vec = [&] {
    Eigen::VectorXd v(kParams);
    for (int i = 0; i < kParams; ++i) v(i) = normal(rng);
    return v;
  };
  std::vector<gs::PeakBlock> blocks;
  for (int k = 0; k < kBlocks; ++k) {
    gs::PeakBlock b;
    for (int j = 0; j < kCandidates; ++j) {
      b.max.grads.push_back(vec());
      b.max.values.push_back(j == 0 ? 0.0 : below(rng));
      b.min.grads.push_back(vec());
      b.min.values.push_back(j == 0 ? 0.0 : -below(rng));
    }
    blocks.push_back(std::move(b));
  }
  const auto lin = with_weights(std::move(blocks), 1.0 / kBlocks);
  Eigen::MatrixXd A(kParams, kParams);
  for (int i = 0; i < kParams; ++i) A.col(i) = vec();
  const Eigen::MatrixXd M = A.transpose() * A + Eigen::MatrixXd::Identity(kParams, kParams);
  const auto st = gs::solve_curved(lin, M);
  REQUIRE(st.d.size() == kParams);
  const double f_star = gs::curved_model(lin, M, st.d);
  CHECK(near(f_star, -st.predicted, 0.0));
  // F(0) = 0 is a feasible value: the step never predicts an increase.
  CHECK(st.predicted >= 0.0);
  // The gap is non-negative (up to rounding of the sums) and small against the decrease.
  const double kRounding = 1e3 * kEps * (1.0 + st.predicted);
  CHECK(st.gap >= -kRounding);
  CHECK(st.gap <= 1e-3 * st.predicted);
  bool bounded = true;
  for (int t = 0; t < 2000; ++t) {
    const Eigen::VectorXd d = st.d + 0.1 * vec();
    bounded = bounded && gs::curved_model(lin, M, d) >= f_star - st.gap - kRounding;
  }
  CHECK(bounded);
}

TEST_CASE("curved step: not solved without finite data or a positive definite metric",
          "[shaping][peak_model]") {
  gs::PeakBlock b;
  b.max = side({Eigen::Vector2d(1.0, 0.0)}, {0.0});
  b.min = side({Eigen::Vector2d(0.0, 1.0)}, {0.0});
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  CHECK(gs::solve_curved(with_weights({b}, std::nan("")), I).d.size() == 0);
  CHECK(gs::solve_curved(with_weights({}, 1.0), I).d.size() == 0);
  CHECK(gs::solve_curved(with_weights({b}, 1.0), -I).d.size() == 0);
  Eigen::Matrix2d bad = I;
  bad(0, 1) = bad(1, 0) = std::nan("");
  CHECK(gs::solve_curved(with_weights({b}, 1.0), bad).d.size() == 0);
  CHECK(gs::solve_curved(with_weights({b}, 1.0), I, {}, 0.0).d.size() == 0);       // no radius
  CHECK(gs::solve_curved(with_weights({b}, 1.0), I, {{0.1}, 1.0}).d.size() == 0);  // g0 without g
  CHECK(gs::solve_curved(with_weights({b}, 1.0), I, {{}, -1.0}).d.size() == 0);
  // A gradient with a NaN is solved but predicts NaN, which every caller rejects.
  b.max.grads[0](1) = std::nan("");
  CHECK_FALSE(std::isfinite(gs::solve_curved(with_weights({b}, 1.0), I).predicted));
}

TEST_CASE("curved step: a block with a negative weight keeps its extremes, linear",
          "[shaping][peak_model]") {
  // As in the linear programme, a block whose range enters with a negative
  // weight would make the model concave, so it is linearised at its extremes
  // however many candidates it has: F(d) = -(p_0 - q_0) d + |d|^2 / 2, minimised
  // at d = p_0 - q_0 = (1, -1) with decrease |d|^2 / 2 = 1.
  gs::PeakBlock b;
  b.max = side({Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(5.0, 5.0)}, {0.0, -0.01});
  b.min = side({Eigen::Vector2d(0.0, 1.0)}, {0.0});
  const auto st = gs::solve_curved(with_weights({b}, -1.0), Eigen::Matrix2d::Identity());
  REQUIRE(st.d.size() == 2);
  const double kSolve = 16 * kEps;
  CHECK(near(st.d(0), 1.0, kSolve));
  CHECK(near(st.d(1), -1.0, kSolve));
  CHECK(near(st.predicted, 1.0, kSolve));
}

TEST_CASE("curved step: the penalty holds a violated linearised constraint to zero",
          "[shaping][peak_model]") {
  // An objective block with dR = d_1 (weight 1) and a constraint block with
  // dR = -d_1 (its min side moves with d_1; constraint weight 1, objective
  // weight 0), g(d) = -0.2 - d_1, mu = 10, M = I. Unconstrained the step is d_1 = -1,
  // where g = 0.8 > 0 costs 8; on g = 0 (d_1 = -0.2) the penalty's
  // subgradient [0, 10] absorbs the objective's pull, so the minimum is
  // d = (-0.2, 0): F = -0.2 + 0.02, F(0) = 0 (g0 < 0), decrease 0.18.
  gs::PeakBlock obj, con;
  obj.max = side({Eigen::Vector2d(1.0, 0.0)}, {0.0});
  obj.min = side({Eigen::Vector2d::Zero()}, {0.0});
  con.max = side({Eigen::Vector2d::Zero()}, {0.0});
  con.min = side({Eigen::Vector2d(1.0, 0.0)}, {0.0});
  gs::PeakLinearisation lin;
  lin.grads.ok = true;
  lin.grads.f = Eigen::Vector2d(1.0, 0.0);
  lin.grads.g = {Eigen::MatrixXd(Eigen::Vector2d(0.0, 1.0))};
  obj.r = 0;
  con.r = 1;
  lin.blocks = {obj, con};
  const gs::CurvedPenalty penalty{{-0.2}, 10.0};
  const auto st = gs::solve_curved(lin, Eigen::Matrix2d::Identity(), penalty);
  REQUIRE(st.d.size() == 2);
  // Pairwise Frank-Wolfe stops at a thousandth of the decrease left: the
  // step is that close in the quadratic's norm.
  const double kGap = 1e-3 * 0.18;
  CHECK(near(st.d(0), -0.2, std::sqrt(2.0 * kGap)));
  CHECK(near(st.d(1), 0.0, 16 * kEps));
  CHECK(near(st.predicted, 0.18, kGap));
  CHECK(st.gap <= kGap);
}

TEST_CASE("curved step: a radius is imposed by the least doubling shift that fits",
          "[shaping][peak_model]") {
  // One peak per side: the step for a shift nu is -(M + nu I)^-1 g exactly,
  // so the result must be that step for the nu it reports, fit the radius,
  // and the half shift (the previous doubling) must not fit.
  const Eigen::Vector2d p(1.0, -2.0), q(0.5, 0.25);
  gs::PeakBlock b;
  b.max = side({p}, {3.0});
  b.min = side({q}, {-1.0});
  const auto lin = with_weights({b}, 0.7);
  Eigen::Matrix2d M;
  M << 2.0, 0.5, 0.5, 1.0;
  const Eigen::Vector2d g = 0.7 * (p - q);
  const double radius = 0.1 * (M.inverse() * g).lpNorm<Eigen::Infinity>();
  const auto st = gs::solve_curved(lin, M, {}, radius);
  REQUIRE(st.d.size() == 2);
  CHECK(st.nu > 0.0);
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  const Eigen::Vector2d d = -(M + st.nu * I).inverse() * g;
  const double kSolve = 64 * kEps * d.norm();
  CHECK(near(st.d(0), d(0), kSolve));
  CHECK(near(st.d(1), d(1), kSolve));
  CHECK(st.d.lpNorm<Eigen::Infinity>() <= radius);
  const Eigen::Vector2d half = -(M + 0.5 * st.nu * I).inverse() * g;
  CHECK(half.lpNorm<Eigen::Infinity>() > radius);
  // The decrease is that of the shifted model.
  CHECK(near(st.predicted, -gs::curved_model(lin, M + st.nu * I, st.d), kSolve));
}
