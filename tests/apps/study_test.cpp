// gsashape study: the --quick study prints one JSON object with the expected
// keys and consistent numbers; bad input exits 2 naming the field.
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::run_cli;

// --modes skips the identification flight; the quick study flies 2-s flights.
const std::string kQuick = "study --quick --json --modes 0.56:0.03";

}  // namespace

TEST_CASE("study --quick --json has every shaper, reference, error table and target", "[study]") {
  const auto r = run_cli(kQuick);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("reference") == "quadrature");
  CHECK(j.at("quick") == true);
  CHECK(j.at("flights").get<long>() > 0);
  const auto& shapers = j.at("shapers");
  REQUIRE(shapers.size() == 2);  // unshaped and robust by default
  CHECK(shapers[0].at("name") == "unshaped");
  CHECK(shapers[1].at("name") == "robust");
  for (const auto& s : shapers) {
    const auto& ref = s.at("reference");
    CHECK(ref.at("method") == "quadrature");
    CHECK(ref.at("history").size() >= 1);
    for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
      INFO(out);
      const auto& o = ref.at("outputs").at(out);
      CHECK(o.at("std").get<double>() > 0.0);
      const double sum =
          o.at("shapley").at("mass").get<double>() + o.at("shapley").at("length").get<double>();
      CHECK_NEAR(sum, 1.0, 1e-12);  // closed variances of one rule: exact to rounding
    }
    std::set<std::string> methods;
    for (const auto& e : s.at("errors")) {
      methods.insert(e.at("method").get<std::string>());
      CHECK(e.at("flights").get<long>() > 0);
      CHECK_FALSE(e.contains("message"));
      if (e.at("method") != "mc") {
        CHECK_NEAR(e.at("shapley_sum").get<double>(), 1.0, 1e-12);
        CHECK(e.at("true_error").is_number());
      } else {
        CHECK(e.at("true_error").is_null());  // NaN is written as null, never faked
      }
    }
    for (const char* m : {"tensor", "smolyak", "ols", "lars", "omp", "mc", "multi_element"}) {
      CHECK(methods.count(m) == 1);
    }
    CHECK(s.at("target").size() >= 7);
    CHECK(s.at("target_met").is_boolean());
    CHECK(s.at("kinks").size() == 2);
  }
}

TEST_CASE("study bad input exits 2 naming the field", "[study]") {
  for (const auto& [args, field] : std::vector<std::pair<std::string, std::string>>{
           {"--reference exact", "--reference"},
           {"--max-points 1", "--max-points"},
           {"--split 3", "--split"},
           {"--sizes 2", "--sizes"},
           {"--figures /tmp/x", "--figures"},
           {"--replications 0", "--replications"},
       }) {
    INFO(args);
    const auto r = run_cli(kQuick + " " + args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(field));
  }
}
