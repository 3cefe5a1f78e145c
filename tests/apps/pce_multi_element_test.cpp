// gsashape pce --method multi-element: the adaptive multi-element PCE finds
// its own elements, honours its flight budget and lists the elements.
#include <cmath>
#include <string>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {
using Catch::Matchers::Contains;
using gsashape::test::run_cli;
}  // namespace

TEST_CASE("pce --method multi-element adapts within its budget and lists its elements",
          "[apps][pce]") {
  const auto r = run_cli("pce --method multi-element --max-flights 60 --horizon 4 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["method"].get<std::string>() == "multi-element");
  CHECK(j["flights"].get<int>() <= 60);
  REQUIRE(j["elements"].size() >= 1);
  double probability = 0.0;
  int flights = 0;
  for (const auto& e : j["elements"]) {
    for (const char* k : {"bounds", "flights", "degree", "error_indicator", "probability"}) {
      INFO(k);
      CHECK(e.contains(k));
    }
    probability += e["probability"].get<double>();
    flights += e["flights"].get<int>();
    const auto& L = e["bounds"]["length"];
    CHECK(L[0].get<double>() >= 0.2 - 1e-12);
    CHECK(L[1].get<double>() <= 1.8 + 1e-12);
  }
  // The elements partition the box; shared face nodes count in every element.
  CHECK_NEAR(probability, 1.0, 1e-12);
  CHECK(flights >= j["flights"].get<int>());
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    const auto& o = j["outputs"][out];
    const double sum = o["shapley"]["mass"].get<double>() + o["shapley"]["length"].get<double>();
    CHECK_NEAR(sum, 1.0, 1e-9);
  }
}

TEST_CASE("pce multi-element flags are checked", "[apps][pce]") {
  auto r = run_cli("pce --method multi-element --max-flights 3");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--max-flights"));
  r = run_cli("pce --max-flights 50");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("multi-element"));
}

TEST_CASE("pce --method multi-element --split fits each element by regression on its own design",
          "[apps][pce]") {
  const auto r =
      run_cli("pce --method multi-element --split 0.5 --samples 41 --horizon 4 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["flights"].get<int>() == 41);
  const auto& split = j["split"];
  CHECK(split["input"] == "length");
  CHECK(split["breaks"] == nlohmann::json::array({0.5}));
  // By default half the flights (20) are shared equally, the rest by the error estimate.
  CHECK(split["allocation"] == "error");
  CHECK(split["first_stage_runs"] == nlohmann::json::array({10, 10}));
  int total = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    const int runs = split["runs_per_element"][k].get<int>();
    CHECK(runs >= 10);  // every first-stage flight is kept
    total += runs;
  }
  CHECK(total == 41);
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    const auto& o = j["outputs"][out];
    const double sum = o["shapley"]["mass"].get<double>() + o["shapley"]["length"].get<double>();
    // Exact for the piecewise surrogate: the effects sum to one to rounding.
    CHECK(std::abs(sum - 1.0) <= 1e-12);
    CHECK(o["std"].get<double>() > 0.0);
  }
}

TEST_CASE("pce --split --allocate equal shares every flight equally", "[apps][pce]") {
  const auto r = run_cli(
      "pce --method multi-element --split 0.5 --samples 41 --allocate equal --horizon 4 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  const auto& split = j["split"];
  CHECK(split["allocation"] == "equal");
  // 41 flights over two elements: the first gets the odd one.
  CHECK(split["runs_per_element"] == nlohmann::json::array({21, 20}));
}

TEST_CASE("pce --split-input cuts another uniform input, named by its key", "[apps][pce]") {
  const auto r = run_cli(
      "pce --method multi-element --uncertain reference.scale=uniform:0.75:1.25 "
      "--split-input reference.scale --split 1.0 --samples 40 --horizon 4 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["split"]["input"] == "reference.scale");
  CHECK(j["split"]["breaks"] == nlohmann::json::array({1.0}));
  CHECK(j["flights"] == 40);
  // Three inputs: each has a Shapley effect, and they sum to one.
  double sum = 0.0;
  for (const auto& [name, v] : j["outputs"]["range_alpha_deg"]["shapley"].items()) {
    REQUIRE(v.is_number());
    sum += v.get<double>();
  }
  CHECK(j["outputs"]["range_alpha_deg"]["shapley"].size() == 3);
  CHECK(sum == Approx(1.0).margin(1e-12));
  // The cable length's key names the same input as its short name.
  const auto by_key = run_cli(
      "pce --method multi-element --split-input plant.cable_length --split 0.5 --samples 41 "
      "--horizon 4 --json");
  const auto by_name =
      run_cli("pce --method multi-element --split 0.5 --samples 41 --horizon 4 --json");
  REQUIRE(by_key.exit_code == 0);
  REQUIRE(by_name.exit_code == 0);
  CHECK(by_key.json()["outputs"] == by_name.json()["outputs"]);
  CHECK(by_key.json()["split"]["input"] == "length");
}
