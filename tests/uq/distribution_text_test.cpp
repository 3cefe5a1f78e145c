#include "uq/distribution_text.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

using namespace gsashape::uq;
using Catch::Matchers::Contains;

}  // namespace

TEST_CASE("parse_distribution is the inverse of describe for every family") {
  const std::vector<Distribution> all = {
      Distribution::uniform(0.2, 1.0),          Distribution::normal(1.5, 0.25),
      Distribution::truncated_normal(0.6, 0.2, 0.2, 1.0), Distribution::lognormal(0.1, 0.3),
      Distribution::beta(2.0, 3.0, 0.2, 1.8),   Distribution::gamma(2.0, 0.5)};
  for (const auto& d : all) {
    INFO(d.describe());
    const Distribution p = parse_distribution(d.describe());
    CHECK(p.kind() == d.kind());
    CHECK(p.describe() == d.describe());
    // Same law: the same quantile, to the last bit (same parameters, same code).
    CHECK(p.quantile(0.3) == d.quantile(0.3));
  }
}

TEST_CASE("parse_distribution says what is wrong with the text") {
  CHECK_THROWS_WITH(parse_distribution("weibull:1:2"), Contains("expected uniform:LO:HI"));
  CHECK_THROWS_WITH(parse_distribution("uniform:1"), Contains("expected uniform:LO:HI (2 numbers)"));
  CHECK_THROWS_WITH(parse_distribution("normal:a:1"), Contains("parameter 1 \"a\" is not a number"));
  CHECK_THROWS_WITH(parse_distribution("normal:0:"), Contains("parameter 2"));
  CHECK_THROWS_WITH(parse_distribution("normal:0:nan"), Contains("parameter 2"));
  CHECK_THROWS_WITH(parse_distribution(""), Contains("expected uniform:LO:HI"));
  // The constructor's own check comes through.
  CHECK_THROWS_AS(parse_distribution("uniform:1:0.2"), std::invalid_argument);
}
