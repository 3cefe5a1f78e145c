#include "shaping/design/problem_text.hpp"

#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace design = gsashape::design;
using K = design::StatisticRef::Kind;

const std::vector<std::string> kInputs{"mass", "length", "plant.uav_mass"};
using gsashape::test::invalid_argument_message;

TEST_CASE("parse_statistic reads every kind, with the paper's short names") {
  const auto mean = design::parse_statistic("f", "mean:alpha", kInputs);
  CHECK(mean.kind == K::kMean);
  CHECK(mean.output == 0);
  CHECK(design::parse_statistic("f", "std:range_beta_deg", kInputs).output == 1);
  CHECK(design::parse_statistic("f", "variance:b", kInputs).kind == K::kVariance);
  const auto q = design::parse_statistic("f", "q0.9:alpha", kInputs);
  CHECK(q.kind == K::kQuantile);
  CHECK(q.p == 0.9);
  const auto sh = design::parse_statistic("f", "shapley:L:alpha", kInputs);
  CHECK(sh.kind == K::kShapley);
  CHECK(sh.input == 1);
  CHECK(design::parse_statistic("f", "sobol_first:m:beta", kInputs).input == 0);
  CHECK(design::parse_statistic("f", "sobol_total:plant.uav_mass:beta", kInputs).input == 2);
}

TEST_CASE("parse_statistic names the field, the text and what was expected") {
  CHECK(invalid_argument_message([] { design::parse_statistic("--objective", "mean", kInputs); }) ==
        "--objective = \"mean\": expected KIND:OUTPUT (mean, std, variance, qP) or "
        "KIND:INPUT:OUTPUT (sobol_first, sobol_total, shapley)");
  CHECK(invalid_argument_message([] {
          design::parse_statistic("--objective", "mean:gamma", kInputs);
        }) == "--objective output = \"gamma\": expected alpha or beta");
  CHECK(invalid_argument_message([] {
          design::parse_statistic("--objective", "median:alpha", kInputs);
        }).rfind("--objective kind = \"median\"", 0) == 0);
  CHECK(invalid_argument_message([] { design::parse_statistic("c", "q1.5:alpha", kInputs); }) ==
        "c = \"q1.5:alpha\": expected a quantile level 0 < P < 1");
  CHECK(invalid_argument_message(
            [] { design::parse_statistic("c", "shapley:ixx:alpha", kInputs); }) ==
        "c input = \"ixx\": expected one of the uncertain inputs (mass, length, "
        "plant.uav_mass; m and L for mass and length)");
}

TEST_CASE("parse_objective reads weighted terms") {
  const auto terms = design::parse_objective("--objective", "mean:alpha,0.5*std:beta", kInputs);
  REQUIRE(terms.size() == 2);
  CHECK(terms[0].weight == 1.0);
  CHECK(terms[1].weight == 0.5);
  CHECK(terms[1].statistic.kind == K::kStd);
  CHECK(invalid_argument_message([] {
          design::parse_objective("--objective", "x*mean:alpha", kInputs);
        }) == "--objective weight = \"x\": expected a finite number");
}

TEST_CASE("parse_constraint and parse_shapley_limit give the same constraint") {
  const auto c = design::parse_constraint("--constraint", "shapley:length:alpha<=0.85", kInputs);
  const auto s = design::parse_shapley_limit("--shapley-limit", "L:alpha:0.85", kInputs);
  for (const auto* x : {&c, &s}) {
    CHECK(x->statistic.kind == K::kShapley);
    CHECK(x->statistic.input == 1);
    CHECK(x->statistic.output == 0);
    CHECK(x->upper);
    CHECK(x->limit == 0.85);
  }
  CHECK(c.name == s.name);
  const auto ge = design::parse_constraint("f", "sobol_total:m:beta>=0.05", kInputs);
  CHECK_FALSE(ge.upper);
  CHECK(ge.limit == 0.05);
  CHECK(invalid_argument_message([] { design::parse_constraint("f", "std:alpha", kInputs); }) ==
        "f = \"std:alpha\": expected STATISTIC<=LIMIT or STATISTIC>=LIMIT");
  CHECK(invalid_argument_message([] {
          design::parse_constraint("f", "std:alpha<=1>=2", kInputs);
        }) == "f = \"std:alpha<=1>=2\": expected STATISTIC<=LIMIT or STATISTIC>=LIMIT");
  CHECK(invalid_argument_message([] {
          design::parse_constraint("f", "std:alpha<=nan", kInputs);
        }) == "f limit = \"nan\": expected a finite number");
  CHECK(invalid_argument_message([] {
          design::parse_shapley_limit("--shapley-limit", "L:0.85", kInputs);
        }) == "--shapley-limit = \"L:0.85\": expected INPUT:OUTPUT:MAX, e.g. L:alpha:0.85");
}
