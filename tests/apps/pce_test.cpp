// gsashape pce: the mc-compatible JSON shape, invariants of the reported
// indices, and bad input. Tiny studies (3x3 grid, 2-s flights) keep this fast.
#include <string>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::run_cli;

void check_output_shape(const nlohmann::json& o) {
  for (const char* k : {"mean", "std", "loo_error", "degree"}) {
    INFO(k);
    CHECK(o.contains(k));
  }
  CHECK(o.at("mean_ci").size() == 2);
  CHECK(o.at("std_ci").size() == 2);
  double sum = 0.0;
  for (const char* in : {"mass", "length"}) {
    const double s = o.at("sobol_first").at(in), t = o.at("sobol_total").at(in),
                 sh = o.at("shapley").at(in);
    // Exact identities of the expansion's coefficients: rounding only.
    CHECK(s <= sh + 1e-12);
    CHECK(sh <= t + 1e-12);
    sum += sh;
  }
  CHECK_NEAR(sum, 1.0, 1e-12);
}

TEST_CASE("pce --json has the mc shape plus loo_error and degree", "[pce]") {
  const auto r = run_cli("pce --nodes 3 --horizon 2 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("flights") == 9);
  CHECK(j.at("estimator") == "pce");
  CHECK(j.contains("seed"));
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    INFO(out);
    check_output_shape(j.at("outputs").at(out));
    CHECK(j.at("outputs").at(out).at("degree") == 2);
  }
}

TEST_CASE("pce on a Sobol design by regression", "[pce]") {
  const auto r =
      run_cli("pce --design sobol --samples 16 --degree 2 --method ols --horizon 2 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("flights") == 16);
  check_output_shape(j.at("outputs").at("range_alpha_deg"));
}

TEST_CASE("pce bad input exits 2 naming the flag", "[pce]") {
  auto r = run_cli("pce --nodes 1");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--nodes"));
  r = run_cli("pce --design halton --samples 10");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--design"));
  r = run_cli("pce --samples 10");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--samples"));
  r = run_cli("pce --nodes 3 --degree 5");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--degree"));
  r = run_cli("pce --mass 1:0.2");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--mass"));
  r = run_cli("pce --design sobol --samples 8 --degree 4 --method ols");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("runs = 8"));
}

}  // namespace
