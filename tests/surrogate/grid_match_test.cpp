#include "surrogate/grid_match.hpp"

#include "test_support.hpp"

using namespace gsashape::surrogate;
using gsashape::test::kEps;

namespace {

const std::vector<OrthonormalFamily> kFamilies = {OrthonormalFamily::legendre(),
                                                  OrthonormalFamily::hermite()};
// Nodes printed and parsed back carry ~1e-12 rounding; Gauss nodes of <= 100 points are
// >= 1e-4 apart: 1e-7 tells them apart.
constexpr double kMatch = 1e-7;

}  // namespace

TEST_CASE("a tensor Gauss grid is recognised in any run order, with its weights") {
  const QuadratureRule grid = tensor_gauss_grid(kFamilies, {3, 4});
  Eigen::MatrixXd z = grid.nodes.colwise().reverse();  // the runs in another order
  z(0, 0) += 1e-12;                                    // and printed with rounding
  const GridMatch m = match_tensor_gauss_grid(z, kFamilies, kMatch);
  REQUIRE(m.ok());
  CHECK(m.points == std::vector<unsigned>{3, 4});
  REQUIRE(m.rule.weights.size() == 12);
  // Product weights of the reversed runs; each is a product of two O(1) weights.
  const Eigen::VectorXd w = grid.weights.reverse();
  CHECK((m.rule.weights - w).cwiseAbs().maxCoeff() <= 4 * kEps);
  CHECK_NEAR(m.rule.weights.sum(), 1.0, 64 * kEps);
}

TEST_CASE("runs off the grid, repeated or missing are reported with where") {
  const QuadratureRule grid = tensor_gauss_grid(kFamilies, {3, 4});
  Eigen::MatrixXd off = grid.nodes;
  off(5, 1) += 0.01;
  GridMatch m = match_tensor_gauss_grid(off, kFamilies, kMatch);
  CHECK(m.problem == GridMatch::Problem::kNotANode);
  CHECK(m.input == 1);
  Eigen::MatrixXd repeated = grid.nodes;
  repeated.row(7) = repeated.row(2);
  m = match_tensor_gauss_grid(repeated, kFamilies, kMatch);
  CHECK(m.problem == GridMatch::Problem::kRepeated);
  CHECK(m.run == 7);
  const Eigen::MatrixXd missing = grid.nodes.topRows(11);
  m = match_tensor_gauss_grid(missing, kFamilies, kMatch);
  CHECK(m.problem == GridMatch::Problem::kIncomplete);
  CHECK_THROWS_WITH(match_tensor_gauss_grid(grid.nodes, {OrthonormalFamily::legendre()}, kMatch),
                    Catch::Contains("families"));
}
