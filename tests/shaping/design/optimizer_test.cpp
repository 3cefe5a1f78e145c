// The shaper parameterisation and the NLopt optimiser on problems with known optima.
#include "shaping/design/optimizer.hpp"

#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <tuple>

#include <catch2/catch.hpp>

#include "shaping/design/flight_model.hpp"
#include "test_support.hpp"

namespace gs = gsashape::design;
namespace uq = gsashape::uq;
using gsashape::dynamics::Shaper;
using K = gs::StatisticRef::Kind;

namespace {

gs::DesignProblem problem(std::size_t n, double tf) {
  gs::DesignProblem p;
  p.impulses = n;
  p.duration = tf;
  p.objective = {{{K::kMean, 0}, 1.0}};
  return p;
}

uq::JointDistribution unit_inputs() {
  return uq::JointDistribution({"mass", "length"},
                               {uq::Distribution::uniform(-1.0, 1.0), uq::Distribution::uniform(-1.0, 1.0)});
}

// Rounding of a stick-breaking product of n factors.
double simplex_tol(std::size_t n) { return 8.0 * static_cast<double>(n) * gsashape::test::kEps; }

}  // namespace

TEST_CASE("every point of the box maps to a valid shaper", "[shaping][design_optimizer]") {
  const gs::ShaperParameterization param(problem(9, 3.7898));
  REQUIRE(param.size() == 15);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> x(param.size());
    for (auto& v : x) v = trial == 0 ? 0.0 : trial == 1 ? 1.0 : u(rng);
    const Shaper s = param.to_shaper(x);
    double sum = 0.0;
    for (double a : s.amplitudes()) {
      CHECK(a >= 0.0);
      sum += a;
    }
    CHECK_NEAR(sum, 1.0, simplex_tol(9));
    CHECK(s.times().front() == 0.0);
    CHECK(s.times().back() == 3.7898);
    for (std::size_t i = 1; i < s.times().size(); ++i) CHECK(s.times()[i] >= s.times()[i - 1]);
  }
}

TEST_CASE("the parameterisation round-trips interior points", "[shaping][design_optimizer]") {
  const gs::ShaperParameterization param(problem(5, 2.0));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> x(param.size());
    for (auto& v : x) v = u(rng);
    const auto back = param.from_shaper(param.to_shaper(x));
    REQUIRE(back.size() == x.size());
    // Each fraction is a ratio of partial sums: a few ulps per level.
    for (std::size_t i = 0; i < x.size(); ++i) CHECK_NEAR(back[i], x[i], 1e-13);
  }
}

TEST_CASE("a shorter start is padded with zero impulses", "[shaping][design_optimizer]") {
  const gs::ShaperParameterization param(problem(9, 1.7));
  const Shaper zv{{0.0, 0.85, 1.7}, {0.3, 0.45, 0.25}};
  const Shaper s = param.to_shaper(param.from_shaper(zv));
  REQUIRE(s.times().size() == 9);
  // The original impulses are still there with their amplitudes; the rest are zero.
  for (std::size_t k = 0; k < zv.times().size(); ++k) {
    double a = 0.0;
    for (std::size_t i = 0; i < s.times().size(); ++i) {
      if (std::abs(s.times()[i] - zv.times()[k]) < 1e-12) a += s.amplitudes()[i];
    }
    CHECK_NEAR(a, zv.amplitudes()[k], 1e-12);
  }
  CHECK_THROWS_WITH(gs::ShaperParameterization(problem(2, 1.0)).from_shaper(zv),
                    Catch::Contains("at most impulses"));
}

TEST_CASE("a free duration is a parameter within its bounds", "[shaping][design_optimizer]") {
  gs::DesignProblem p = problem(3, 0.0);
  p.free_duration = true;
  p.min_duration = 1.0;
  p.max_duration = 3.0;
  const gs::ShaperParameterization param(p);
  REQUIRE(param.size() == 4);
  CHECK(param.to_shaper({0.5, 0.5, 0.5, 0.0}).times().back() == 1.0);
  CHECK(param.to_shaper({0.5, 0.5, 0.5, 1.0}).times().back() == 3.0);
}

TEST_CASE("each algorithm finds a known optimum", "[shaping][design_optimizer]") {
  // Output 0 = |A - w|^2 + |T - tau|^2, whatever the uncertain inputs: the
  // unique optimum is the target shaper.
  const std::vector<double> w{0.2, 0.5, 0.3}, tau{0.0, 0.4, 1.0};
  const gs::ShapedModel model = [&](const Shaper& s, const Eigen::Ref<const Eigen::VectorXd>&) {
    double d = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      d += std::pow(s.amplitudes()[i] - w[i], 2) + std::pow(s.times()[i] - tau[i], 2);
    }
    return Eigen::VectorXd::Constant(1, d);
  };
  gs::PceEstimatorOptions po;
  po.nodes = 2;
  const gs::PceEstimator estimator(model, unit_inputs(), po);
  for (auto alg : {gs::DesignAlgorithm::kCobyla, gs::DesignAlgorithm::kAuglagBobyqa,
                   gs::DesignAlgorithm::kSlsqp}) {
    INFO(gs::to_string(alg));
    gs::OptimizerOptions oo;
    oo.algorithm = alg;
    oo.max_evaluations = 2000;
    oo.xtol_rel = 1e-8;
    oo.starts = {Shaper{{0.0, 0.5, 1.0}, {1.0 / 3, 1.0 / 3, 1.0 / 3}}};
    const auto r = gs::optimize_shaper(problem(3, 1.0), estimator, oo);
    CHECK(r.estimate.ok());
    CHECK(r.feasible);
    // The objective is quadratic with unit curvature, so |x - x*| ~ sqrt(f):
    // 1e-3 in the shaper is reached well before the solvers' xtol.
    for (std::size_t i = 0; i < 3; ++i) {
      CHECK_NEAR(r.shaper.amplitudes()[i], w[i], 1e-3);
      CHECK_NEAR(r.shaper.times()[i], tau[i], 1e-3);
    }
    // 4 flights (2 x 2 nodes) per estimate; SLSQP also pays 4 per gradient component.
    CHECK(r.flights >= static_cast<std::size_t>(r.evaluations) * 4);
  }
}

TEST_CASE("a Shapley constraint is met and active at the optimum", "[shaping][design_optimizer]") {
  // Output 0 = A0 m + A1 L with m, L ~ U(-1, 1): Sh_L = A1^2 / (A0^2 + A1^2).
  // Output 1 = -A1. Maximising A1 subject to Sh_L(out 0) <= 0.5 gives A1 <= A0,
  // and with A0 + A1 <= 1 the optimum is A0 = A1 = 0.5, A2 = 0.
  const gs::ShapedModel model = [](const Shaper& s, const Eigen::Ref<const Eigen::VectorXd>& x) {
    Eigen::VectorXd y(2);
    y(0) = s.amplitudes()[0] * x(0) + s.amplitudes()[1] * x(1);
    y(1) = -s.amplitudes()[1];
    return y;
  };
  gs::PceEstimatorOptions po;
  po.nodes = 2;
  const gs::PceEstimator estimator(model, unit_inputs(), po);
  gs::DesignProblem p = problem(3, 1.0);
  p.objective = {{{K::kMean, 1}, 1.0}};
  p.constraints = {{{K::kShapley, 0, 1}, true, 0.5, "shapley(length, out0) <= 0.5"}};
  gs::OptimizerOptions oo;
  oo.max_evaluations = 3000;
  oo.xtol_rel = 1e-9;
  oo.starts = {Shaper{{0.0, 0.5, 1.0}, {0.6, 0.2, 0.2}}};
  const auto r = gs::optimize_shaper(p, estimator, oo);
  REQUIRE(r.estimate.ok());
  CHECK(r.feasible);
  REQUIRE(r.constraint_values.size() == 1);
  CHECK(r.constraint_values[0] <= 0.5 + oo.constraint_tolerance);
  CHECK_NEAR(r.constraint_values[0], 0.5, 1e-3);  // active
  CHECK_NEAR(r.shaper.amplitudes()[1], 0.5, 2e-3);
  CHECK_NEAR(r.shaper.amplitudes()[0], 0.5, 2e-3);
}

TEST_CASE("an optimisation whose flights fail says so", "[shaping][design_optimizer]") {
  const gs::ShapedModel model = [](const Shaper&,
                                   const Eigen::Ref<const Eigen::VectorXd>&) -> Eigen::VectorXd {
    throw std::runtime_error("non-finite state at t = 0.3 s");
  };
  gs::PceEstimatorOptions po;
  po.nodes = 2;
  const gs::PceEstimator estimator(model, unit_inputs(), po);
  const auto r = gs::optimize_shaper(problem(3, 1.0), estimator, {});
  CHECK_FALSE(r.converged);
  CHECK_FALSE(r.estimate.ok());
  CHECK(r.status.find("non-finite") != std::string::npos);
}

TEST_CASE("bad problems and options are rejected naming the field", "[shaping][design_optimizer]") {
  CHECK_THROWS_WITH(problem(1, 1.0).validate(), Catch::Contains("impulses"));
  CHECK_THROWS_WITH(problem(3, -1.0).validate(), Catch::Contains("duration"));
  CHECK_THROWS_WITH(problem(3, std::nan("")).validate(), Catch::Contains("duration"));
  gs::DesignProblem p = problem(3, 1.0);
  p.objective.clear();
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("objective"));
  // A limit an index or a spread cannot cross: the constraint always or never holds.
  for (const auto& [kind, limit, upper] :
       {std::tuple{gs::StatisticRef::Kind::kShapley, 1.5, true},
        std::tuple{gs::StatisticRef::Kind::kShapley, 0.0, true},
        std::tuple{gs::StatisticRef::Kind::kSobolTotal, -0.1, false},
        std::tuple{gs::StatisticRef::Kind::kSobolFirst, 1.0, false},
        std::tuple{gs::StatisticRef::Kind::kStd, 0.0, true},
        std::tuple{gs::StatisticRef::Kind::kVariance, -1.0, true}}) {
    gs::DesignProblem c = problem(3, 1.0);
    gs::DesignConstraint dc;
    dc.statistic.kind = kind;
    dc.limit = limit;
    dc.upper = upper;
    dc.name = "the constraint";
    c.constraints.push_back(dc);
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("the constraint limit = ") &&
                                        Catch::Contains("expected a limit"));
  }
  gs::DesignProblem ok = problem(3, 1.0);
  ok.constraints.push_back({{gs::StatisticRef::Kind::kShapley, 0, 1, 0.5}, true, 0.85, "sh"});
  CHECK_NOTHROW(ok.validate());
  gs::OptimizerOptions o;
  o.max_evaluations = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("max_evaluations"));
  o = {};
  o.stall_tolerance = std::nan("");
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("stall_tolerance = nan"));
  CHECK_THROWS_WITH(gs::design_algorithm_from_string("fmincon"), Catch::Contains("algorithm"));
}

TEST_CASE("auto picks BOBYQA without constraints and COBYLA with them", "[shaping][design_optimizer]") {
  gs::DesignProblem p = problem(3, 1.0);
  CHECK(gs::resolve_algorithm(gs::DesignAlgorithm::kAuto, p) == gs::DesignAlgorithm::kAuglagBobyqa);
  p.constraints = {{{K::kShapley, 0, 1}, true, 0.5, "c"}};
  CHECK(gs::resolve_algorithm(gs::DesignAlgorithm::kAuto, p) == gs::DesignAlgorithm::kCobyla);
  CHECK(gs::resolve_algorithm(gs::DesignAlgorithm::kSlsqp, p) == gs::DesignAlgorithm::kSlsqp);
  CHECK(gs::design_algorithm_from_string("auto") == gs::DesignAlgorithm::kAuto);
  CHECK(gs::to_string(gs::DesignAlgorithm::kAuto) == "auto");
}

TEST_CASE("the parameterisation's jacobian matches central differences", "[shaping][design_optimizer]") {
  // Central differences of the closed-form map have error h^2 |d3 map| ~ 1e-10
  // for h = 1e-5 on a map of products of O(1) factors; allow 1e-7.
  constexpr double kH = 1e-5, kTol = 1e-7;
  for (bool free : {false, true}) {
    gs::DesignProblem p = problem(6, 2.5);
    if (free) {
      p.free_duration = true;
      p.min_duration = 1.0;
      p.max_duration = 4.0;
    }
    const gs::ShaperParameterization param(p);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    std::vector<double> x(param.size());
    for (auto& v : x) v = u(rng);
    const Eigen::MatrixXd J = param.jacobian(x);
    REQUIRE(J.rows() == 12);
    REQUIRE(J.cols() == static_cast<Eigen::Index>(param.size()));
    for (std::size_t i = 0; i < x.size(); ++i) {
      auto xp = x, xm = x;
      xp[i] += kH;
      xm[i] -= kH;
      const auto sp = param.to_shaper(xp), sm = param.to_shaper(xm);
      for (std::size_t k = 0; k < 6; ++k) {
        INFO("free " << free << " parameter " << i << " impulse " << k);
        CHECK_NEAR(J(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)),
                   (sp.times()[k] - sm.times()[k]) / (2 * kH), kTol);
        CHECK_NEAR(J(static_cast<Eigen::Index>(6 + k), static_cast<Eigen::Index>(i)),
                   (sp.amplitudes()[k] - sm.amplitudes()[k]) / (2 * kH), kTol);
      }
    }
  }
}

TEST_CASE("the first estimate is the start and the budget is never exceeded", "[shaping][design_optimizer]") {
  // A start with two impulses 0.6 ms apart sits within BOBYQA's initial step of a
  // bound; the first shaper estimated must still be that start, exactly.
  const Shaper start{{0.0, 0.0006, 1.0}, {0.3, 0.3, 0.4}};
  for (auto alg : {gs::DesignAlgorithm::kCobyla, gs::DesignAlgorithm::kAuglagBobyqa,
                   gs::DesignAlgorithm::kSlsqp}) {
    INFO(gs::to_string(alg));
    std::vector<Shaper> seen;
    std::mutex m;
    const gs::ShapedModel model = [&](const Shaper& s, const Eigen::Ref<const Eigen::VectorXd>&) {
      {
        std::lock_guard<std::mutex> lock(m);
        seen.push_back(s);
      }
      return Eigen::VectorXd::Constant(1, std::pow(s.amplitudes()[0] - 0.2, 2) + s.times()[1]);
    };
    gs::PceEstimatorOptions po;
    po.nodes = 2;
    po.batch.threads = 1;
    const gs::PceEstimator estimator(model, unit_inputs(), po);
    gs::OptimizerOptions oo;
    oo.algorithm = alg;
    oo.max_evaluations = 23;
    oo.starts = {start};
    int last_progress = 0;
    oo.progress = [&](int k, double, double) { last_progress = std::max(last_progress, k); };
    const auto r = gs::optimize_shaper(problem(3, 1.0), estimator, oo);
    REQUIRE_FALSE(seen.empty());
    for (std::size_t k = 0; k < 3; ++k) {
      CHECK_NEAR(seen.front().times()[k], start.times()[k], 1e-15);
      CHECK_NEAR(seen.front().amplitudes()[k], start.amplitudes()[k], simplex_tol(3));
    }
    CHECK(r.evaluations <= oo.max_evaluations);
    CHECK(last_progress <= oo.max_evaluations);
    CHECK(seen.size() <= static_cast<std::size_t>(oo.max_evaluations) * 4);  // 4 nodes each
    REQUIRE(r.starts.size() == 1);
    CHECK(r.objective <= r.starts[0].start_objective);
  }
}

TEST_CASE("auto picks the trust region when a cheap model is given", "[shaping][design_optimizer]") {
  const gs::DesignProblem p = problem(3, 1.0);
  CHECK(gs::resolve_algorithm(gs::DesignAlgorithm::kAuto, p, true) ==
        gs::DesignAlgorithm::kTrustRegion);
  CHECK(gs::design_algorithm_from_string("trust-region") == gs::DesignAlgorithm::kTrustRegion);
  CHECK(gs::to_string(gs::DesignAlgorithm::kTrustRegion) == "trust-region");
}

TEST_CASE("a zero last gap never orders the times backwards", "[shaping][design_optimizer]") {
  // Regression: with the last gap 0 the rounded partial sum of the gaps passed
  // t_f by one ulp and every flight of that shaper was rejected.
  const gs::ShaperParameterization param(problem(9, 3.560610062838561));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> x(param.size());
    for (auto& v : x) v = u(rng);
    x.back() = 1.0;  // the last gap fraction takes the rest: the final gap is 0
    const Shaper s = param.to_shaper(x);
  }
}

TEST_CASE("SLSQP on exact gradients: the sensitivity model's, through the chain rule",
          "[shaping][design_optimizer]") {
  // The known optimum above, now with the range's derivatives given in the layout of
  // shaped_peaks_sensitivity_model: output 0 = |A - w|^2 + |T - tau|^2, output 1 = 0.
  const std::vector<double> w{0.2, 0.5, 0.3}, tau{0.0, 0.4, 1.0};
  auto value = [&](const Shaper& s) {
    double d = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      d += std::pow(s.amplitudes()[i] - w[i], 2) + std::pow(s.times()[i] - tau[i], 2);
    }
    return d;
  };
  const gs::ShapedModel model = [&](const Shaper& s, const Eigen::Ref<const Eigen::VectorXd>&) {
    return Eigen::Vector2d(value(s), 0.0);
  };
  std::size_t sensitivity_flights = 0;
  std::mutex mutex;
  auto sensitivities = [&](const Eigen::MatrixXd& d) -> gs::ShapedModel {
    return [&, d](const Shaper& s, const Eigen::Ref<const Eigen::VectorXd>&) {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        ++sensitivity_flights;
      }
      constexpr auto C = static_cast<Eigen::Index>(gs::kPeakColumns);
      constexpr auto K = static_cast<Eigen::Index>(gs::kPeakCandidates);
      const Eigen::Index k = d.cols();
      Eigen::VectorXd y = Eigen::VectorXd::Zero(C + (2 + 4 * K) * k);
      for (Eigen::Index i = 2; i < C; i += 2) y(i) = gs::kNoPeak;
      y(0) = value(s);
      Eigen::VectorXd g(6);  // d/d(T_0..T_2, A_0..A_2)
      for (Eigen::Index i = 0; i < 3; ++i) {
        g(i) = 2.0 * (s.times()[static_cast<std::size_t>(i)] - tau[static_cast<std::size_t>(i)]);
        g(3 + i) = 2.0 * (s.amplitudes()[static_cast<std::size_t>(i)] - w[static_cast<std::size_t>(i)]);
      }
      y.segment(C, k) = d.transpose() * g;
      return y;
    };
  };
  gs::PceEstimatorOptions po;
  po.nodes = 2;
  const gs::PceEstimator estimator(model, unit_inputs(), po);
  gs::OptimizerOptions oo;
  oo.algorithm = gs::DesignAlgorithm::kSlsqp;
  oo.max_evaluations = 2000;
  oo.xtol_rel = 1e-8;
  oo.starts = {Shaper{{0.0, 0.5, 1.0}, {1.0 / 3, 1.0 / 3, 1.0 / 3}}};
  oo.peaks_sensitivity_model = sensitivities;
  const auto r = gs::optimize_shaper(problem(3, 1.0), estimator, oo);
  REQUIRE(r.estimate.ok());
  CHECK(sensitivity_flights > 0);  // the gradients came from the sensitivity model
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK_NEAR(r.shaper.amplitudes()[i], w[i], 1e-3);
    CHECK_NEAR(r.shaper.times()[i], tau[i], 1e-3);
  }
  // Counted as the forward differences they replace: n + 1 estimates per gradient.
  CHECK(r.flights >= static_cast<std::size_t>(r.evaluations) * 4);
  CHECK(r.evaluations <= 2000);
}
