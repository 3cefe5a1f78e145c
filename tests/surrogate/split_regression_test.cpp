// The given-split multi-element PCE with regression per element, on a model that
// is a polynomial on each side of its kink: exact statistics come back.
#include "surrogate/split_regression.hpp"

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "surrogate/kinked_fixture.hpp"
#include "test_support.hpp"

using namespace gsashape;
using Catch::Matchers::Contains;
using gsashape::test::kEps;

namespace {

using test::kinked::kKink;
using test::kinked::kMean;
using test::kinked::kVarX;
using test::kinked::kVarY;
using test::kinked::square;

Eigen::VectorXd kinked(const Eigen::MatrixXd& x) {
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) y(i) = test::kinked::value(x(i, 0), x(i, 1));
  return y;
}

// The split at the kink, with `runs` per element.
surrogate::SplitRegressionOptions at_kink(std::vector<std::size_t> runs) {
  surrogate::SplitRegressionOptions o;
  o.split_input = 0;
  o.breaks = {kKink};
  o.runs = std::move(runs);
  return o;
}

}  // namespace

TEST_CASE("split regression is exact for a function polynomial on each element") {
  auto o = at_kink({24, 40});
  const surrogate::SplitRegression sr(square(), o);
  REQUIRE(sr.points().rows() == 64);
  REQUIRE(sr.elements() == 2);
  // Each element's points lie in its own box.
  for (Eigen::Index i = 0; i < 24; ++i) CHECK(sr.points()(i, 0) <= kKink);
  for (Eigen::Index i = 24; i < 64; ++i) CHECK(sr.points()(i, 0) >= kKink);
  const auto r = sr.fit(kinked(sr.points()));
  const auto s = r.expansion.sensitivity();
  // A degree-2 polynomial in each element: least squares recovers it to the
  // rounding of the solve (~1e3 eps on O(1) coefficients from 24-40 rows).
  const double kSolve = 1e4 * kEps;
  CHECK(std::abs(s.mean - kMean) <= kSolve);
  CHECK(std::abs(s.variance - (kVarX + kVarY)) <= kSolve);
  CHECK(std::abs(s.first(0) - kVarX / (kVarX + kVarY)) <= kSolve);
  CHECK(std::abs(s.total(1) - kVarY / (kVarX + kVarY)) <= kSolve);
  CHECK(std::abs(s.shapley.sum() - 1.0) <= kSolve);
  CHECK(r.loo_error <= kSolve);
  REQUIRE(r.degrees.size() == 2);
  for (unsigned d : r.degrees) CHECK(d >= 2);
}

TEST_CASE("split regression options are validated, naming the field") {
  auto o = at_kink({24, 40});
  auto bad = o;
  bad.breaks = {1.5};
  CHECK_THROWS_WITH(surrogate::SplitRegression(square(), bad),
                    Contains("breaks = 1.5: expected increasing breaks of x inside (-1, 1)"));
  bad = o;
  bad.runs = {24};
  CHECK_THROWS_WITH(surrogate::SplitRegression(square(), bad),
                    Contains("runs: 1 entries, expected one per element (2)"));
  bad = o;
  bad.split_input = 2;
  CHECK_THROWS_WITH(surrogate::SplitRegression(square(), bad), Contains("split_input = 2"));
  const uq::JointDistribution normal({"x", "y"}, {uq::Distribution::normal(0, 1),
                                                  uq::Distribution::uniform(-1, 1)});
  CHECK_THROWS_WITH(surrogate::SplitRegression(normal, o),
                    Contains("split_input = x: expected a uniform input"));
  const surrogate::SplitRegression sr(square(), o);
  CHECK_THROWS_WITH(sr.fit(Eigen::VectorXd::Zero(3)),
                    Contains("values: 3 entries, expected one per run (64)"));
}

TEST_CASE("allocate_by_error shares runs by the outputs' normalised error contributions") {
  auto o = at_kink({24, 40});
  const surrogate::SplitRegression sr(square(), o);
  auto a = sr.fit(kinked(sr.points()));
  auto b = a;
  // Output a: 3/4 of its error in element 0; output b: all of it in element 1.
  a.contributions = {0.3, 0.1};
  b.contributions = {0.0, 0.2};
  // Mean share (3/8, 5/8) of 8 runs: exactly 3 and 5.
  CHECK(surrogate::allocate_by_error({a, b}, 8) == std::vector<std::size_t>{3, 5});
  // 7 runs: 2.625 and 4.375, the larger remainder gets the odd run; the total is kept.
  CHECK(surrogate::allocate_by_error({a, b}, 7) == std::vector<std::size_t>{3, 4});
  // An output without estimated error shares equally.
  b.contributions = {0.0, 0.0};
  CHECK(surrogate::allocate_by_error({b}, 10) == std::vector<std::size_t>{5, 5});
  CHECK_THROWS_WITH(surrogate::allocate_by_error({}, 4), Contains("fits: empty"));
}

TEST_CASE("a larger split regression keeps the smaller one's points as each element's prefix") {
  auto small = at_kink({10, 10});
  auto large = small;
  large.runs = {15, 12};
  const surrogate::SplitRegression s(square(), small), l(square(), large);
  CHECK(s.points().topRows(10) == l.points().topRows(10));
  CHECK(s.points().middleRows(10, 10) == l.points().middleRows(15, 10));
}

// The kinked function as an evaluator that counts its calls and rows.
struct Counted {
  std::size_t calls = 0, rows = 0;
  Eigen::MatrixXd operator()(const Eigen::MatrixXd& x) {
    ++calls;
    rows += static_cast<std::size_t>(x.rows());
    return kinked(x);
  }
};

TEST_CASE("extend_values keeps the smaller design's values and evaluates only the new runs") {
  auto small = at_kink({10, 10});
  auto large = small;
  large.runs = {15, 12};
  const surrogate::SplitRegression s(square(), small), l(square(), large);
  const Eigen::MatrixXd ys = kinked(s.points());
  Counted f;
  const Eigen::MatrixXd yl = surrogate::extend_values(s, l, ys, std::ref(f));
  CHECK(f.calls == 1);  // every new run in one batch
  CHECK(f.rows == 7);   // 5 + 2 new runs
  CHECK(yl == Eigen::MatrixXd(kinked(l.points())));
  // Not an extension: another seed, or fewer runs in an element.
  auto other = large;
  other.seed = 2;
  CHECK_THROWS_WITH(surrogate::extend_values(s, surrogate::SplitRegression(square(), other), ys, std::ref(f)),
                    Contains("does not start with the smaller design's points"));
  auto fewer = small;
  fewer.runs = {8, 12};
  CHECK_THROWS_WITH(surrogate::extend_values(s, surrogate::SplitRegression(square(), fewer), ys, std::ref(f)),
                    Contains("element 0 has 8 runs, expected at least 10"));
}

TEST_CASE("refine_by_error adds exactly the extra runs where the error is, in one evaluation") {
  const auto first = at_kink({10, 10});
  const surrogate::SplitRegression s(square(), first);
  const Eigen::MatrixXd ys = kinked(s.points());
  Counted f;
  const auto r = surrogate::refine_by_error(square(), s, ys, 9, std::ref(f));
  CHECK(f.calls == 1);
  CHECK(f.rows == 9);
  // The runs are the first stage's plus allocate_by_error's shares of the 9.
  std::vector<surrogate::SplitRegression::Result> fits;
  for (Eigen::Index k = 0; k < ys.cols(); ++k) fits.push_back(s.fit(ys.col(k)));
  const auto extra = surrogate::allocate_by_error(fits, 9);
  REQUIRE(r.options.runs.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) CHECK(r.options.runs[k] == first.runs[k] + extra[k]);
  // Every value is the function's at the larger design's points, kept or new.
  const surrogate::SplitRegression l(square(), r.options);
  CHECK(r.values == Eigen::MatrixXd(kinked(l.points())));
}
