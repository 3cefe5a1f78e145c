#include "shaping/cascade.hpp"

#include <numeric>
#include <vector>

#include "test_support.hpp"

using gsashape::dynamics::Shaper;
using gsashape::shaping::cascade;
using gsashape::test::kEps;

TEST_CASE("cascade is the convolution", "[shaper]") {
  const Shaper a({0.0, 0.8}, {0.6, 0.4});
  const Shaper b({0.0, 0.5, 1.0}, {0.25, 0.5, 0.25});
  const Shaper ab = cascade(a, b);
  const Shaper ba = cascade(b, a);
  REQUIRE(ab.size() == 6);
  // Times add, amplitudes multiply; sorted.
  const std::vector<double> t = {0.0, 0.5, 0.8, 1.0, 1.3, 1.8};
  const std::vector<double> amp = {0.15, 0.3, 0.1, 0.15, 0.2, 0.1};
  for (std::size_t i = 0; i < t.size(); ++i) {
    CHECK_NEAR(ab.times()[i], t[i], 4 * kEps);
    CHECK_NEAR(ab.amplitudes()[i], amp[i], 4 * kEps);
    CHECK_NEAR(ba.times()[i], ab.times()[i], 4 * kEps);
    CHECK_NEAR(ba.amplitudes()[i], ab.amplitudes()[i], 4 * kEps);
  }
  CHECK_NEAR(ab.duration(), a.duration() + b.duration(), 4 * kEps);
  CHECK_NEAR(std::accumulate(ab.amplitudes().begin(), ab.amplitudes().end(), 0.0), 1.0, 8 * kEps);
  // Coincident impulses merge: ZV at T convolved with itself has 3, not 4, impulses.
  const Shaper zz = cascade(a, a);
  REQUIRE(zz.size() == 3);
  CHECK_NEAR(zz.amplitudes()[1], 2 * 0.6 * 0.4, 4 * kEps);
  // The identity is neutral, and the list form folds in order.
  CHECK(cascade(a, Shaper()) == a);
  const Shaper abb = cascade(std::vector<Shaper>{a, b, b});
  const Shaper abb2 = cascade(cascade(a, b), b);
  REQUIRE(abb.size() == abb2.size());
  for (std::size_t i = 0; i < abb.size(); ++i) {
    CHECK_NEAR(abb.times()[i], abb2.times()[i], 8 * kEps);
    CHECK_NEAR(abb.amplitudes()[i], abb2.amplitudes()[i], 8 * kEps);
  }
  CHECK(cascade(std::vector<Shaper>{}) == Shaper());
}
