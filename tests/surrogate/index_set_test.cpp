#include "surrogate/index_set.hpp"

#include "test_support.hpp"

using gsashape::surrogate::MultiIndex;
using gsashape::surrogate::MultiIndexSet;

namespace {
double binomial(unsigned n, unsigned k) {
  double c = 1;
  for (unsigned j = 1; j <= k; ++j) c = c * (n - k + j) / j;
  return c;
}
void check_bijection(const MultiIndexSet& s) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto pos = s.find(s[k]);
    REQUIRE(pos.has_value());
    CHECK(*pos == k);
  }
  CHECK(s[0] == MultiIndex(s.dimension(), 0));
}
}  // namespace

TEST_CASE("total degree sets have C(d+p, p) terms in graded order") {
  for (unsigned d = 1; d <= 5; ++d) {
    for (unsigned p = 0; p <= 6; ++p) {
      const auto s = MultiIndexSet::total_degree(d, p);
      CHECK(static_cast<double>(s.size()) == binomial(d + p, p));
      check_bijection(s);
    }
  }
  const auto s = MultiIndexSet::total_degree(2, 2);
  const std::vector<MultiIndex> expected = {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}};
  CHECK(s.indices() == expected);
  CHECK_FALSE(s.find({3, 0}).has_value());
  CHECK(s.total_degree() == 2);
}

TEST_CASE("hyperbolic, tensor and anisotropic sets") {
  // q = 0.5, p = 4, d = 2: sqrt(a) + sqrt(b) <= 2 keeps the axes and (1, 1) only.
  const auto h = MultiIndexSet::hyperbolic(2, 4, 0.5);
  CHECK(h.size() == 10);
  CHECK(h.find({1, 1}).has_value());
  CHECK_FALSE(h.find({2, 1}).has_value());
  check_bijection(h);
  // q = 1 is the total-degree set.
  CHECK(MultiIndexSet::hyperbolic(3, 5, 1.0).indices() ==
        MultiIndexSet::total_degree(3, 5).indices());
  const auto t = MultiIndexSet::tensor({2, 3, 1});
  CHECK(t.size() == 3 * 4 * 2);
  CHECK(t.max_degrees() == std::vector<unsigned>{2, 3, 1});
  check_bijection(t);
  // Weights (1, 2): a + 2 b <= 4.
  const auto a = MultiIndexSet::anisotropic({1.0, 2.0}, 4);
  CHECK(a.size() == 5 + 3 + 1);
  CHECK(a.find({2, 1}).has_value());
  CHECK_FALSE(a.find({0, 3}).has_value());
}

TEST_CASE("explicit lists, subsets and bad sets") {
  const auto s = MultiIndexSet::from_list(2, {{0, 2}, {0, 0}, {3, 1}});
  CHECK(s[0] == MultiIndex{0, 0});
  CHECK(s[1] == MultiIndex{0, 2});
  CHECK(s.subset({0, 2}).size() == 2);
  CHECK_THROWS_AS(MultiIndexSet::from_list(2, {{0, 0}, {0, 0}}), std::invalid_argument);
  CHECK_THROWS_AS(MultiIndexSet::from_list(2, {{0, 0, 1}}), std::invalid_argument);
  CHECK_THROWS_AS(MultiIndexSet::hyperbolic(2, 3, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(MultiIndexSet::total_degree(0, 3), std::invalid_argument);
  CHECK_THROWS_AS(MultiIndexSet::anisotropic({1.0, -1.0}, 3), std::invalid_argument);
}
