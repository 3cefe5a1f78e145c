// gsashape design: the result's shape, and bad input.
#include <catch2/catch.hpp>

#include "cli_support.hpp"

using gsashape::test::run_cli;

namespace {
// A design small enough for a test: 3x3 grid, 3 evaluations, 16 check
// flights, 4-s flights. It exercises every stage, not the optimum.
const std::string kTiny =
    "design --estimator pce --nodes 3 --max-evaluations 3 --check mc --check-flights 16 "
    "--horizon 4 "
    "--modes 0.5615:0.0318,0.5619:0.0278 ";
}  // namespace

TEST_CASE("design prints the result with every required key", "[apps][design]") {
  const std::string dir = gsashape::test::temp_dir("design");
  const auto r = run_cli(kTiny + "--shapley-limit L:alpha:0.99 --json --out " + dir + "/r.json");
  INFO(r.err);
  // 3 evaluations cannot converge: the status says so and the code is 1
  // unless the best point is feasible.
  REQUIRE((r.exit_code == 0 || r.exit_code == 1));
  const auto j = r.json();
  for (const char* key : {"shaper", "status", "iterations", "flights", "wall_time_s", "surrogate",
                          "check", "constraints", "comparison", "converged", "feasible"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  CHECK(j["shaper"]["times"].size() == 9);
  CHECK(j["shaper"]["amplitudes"].size() == 9);
  CHECK(j["status"].get<std::string>().find("max_evaluations") != std::string::npos);
  // The budget is honoured exactly: one start (two estimates) and no room for a gradient.
  CHECK(j["evaluations"].get<int>() <= 3);
  CHECK(j["algorithm"].get<std::string>() == "trust-region");
  for (const char* shaper : {"none", "nonrobust", "robust", "minimax"}) {
    INFO(shaper);
    CHECK(j["comparison"][shaper]["range_alpha_deg"].contains("mean"));
    CHECK(j["comparison"][shaper]["range_beta_deg"]["shapley"].contains("length"));
  }
  const auto& c = j["constraints"].at(0);
  for (const char* key : {"name", "limit", "surrogate", "check", "satisfied"}) {
    INFO(key);
    CHECK(c.contains(key));
  }
  CHECK(j["surrogate"]["outputs"]["range_alpha_deg"].contains("loo_error"));
  CHECK(j["check"]["flights"].get<int>() == 16);
  CHECK(j["check"]["estimator"].get<std::string>() == "mc");
  // The written file holds the same result and feeds simulate directly.
  const auto s = run_cli("simulate --horizon 4 --json --shaper-file " + dir + "/r.json");
  CHECK(s.exit_code == 0);
}

TEST_CASE("design rejects bad input with exit 2 naming the field", "[apps][design]") {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--impulses 1", "--impulses"},
      {"--shaper-duration -2", "--shaper-duration"},
      {"--shaper-duration soon", "--shaper-duration"},
      {"--mass 1:0.2", "--mass"},
      {"--length 0.2", "--length"},
      {"--estimator fmincon", "--estimator"},
      {"--algorithm simplex", "algorithm"},
      {"--shapley-limit X:alpha:0.8", "input"},
      {"--shapley-limit L:gamma:0.8", "output"},
      {"--shapley-limit L:alpha", "--shapley-limit"},
      {"--constraint 'std:alpha<1'", "--constraint"},
      {"--objective 'median:alpha'", "--objective"},
      {"--nodes 1", "--nodes"},
      {"--start missing.json", "missing.json"},
  };
  for (const auto& [args, field] : cases) {
    INFO(args);
    const auto r = run_cli("design " + args);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(field) != std::string::npos);
    CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
  }
}

TEST_CASE("design checks by quadrature by default and reports its optimality", "[apps][design]") {
  const auto r = run_cli(
      "design --nodes 3 --max-evaluations 30 --horizon 4 --impulses 3 --no-comparison "
      "--modes 0.5615:0.0318 --json");
  INFO(r.err);
  REQUIRE((r.exit_code == 0 || r.exit_code == 1));
  const auto j = r.json();
  CHECK(j["check"]["estimator"].get<std::string>() == "quadrature");
  // 4 panels x 4 points per input, and 2 x 4 for the error estimate.
  CHECK(j["check"]["flights"].get<int>() == 256 + 64);
  // The rule's error estimate is a band around its mean, not a point.
  for (const auto& [name, o] : j["check"]["outputs"].items()) {
    INFO(name);
    const double lo = o["mean_ci"][0].get<double>(), hi = o["mean_ci"][1].get<double>();
    const double mean = o["mean"].get<double>();
    CHECK(lo < mean);
    CHECK(mean < hi);
  }
  CHECK(j["evaluations"].get<int>() <= 30);
  CHECK(j.contains("optimality"));
  CHECK(j["optimality"].contains("kkt_residual"));
  REQUIRE(j["starts"].size() >= 1);
  CHECK(j["starts"][0]["name"].get<std::string>() == "robust");
  // The design cannot be worse than its best start: the start is evaluated first.
  double best_start = 1e300;
  for (const auto& s : j["starts"]) best_start = std::min(best_start, s["start_objective"].get<double>());
  CHECK(j["objective"]["value"].get<double>() <= best_start);
}

TEST_CASE("design --stall-tolerance sets the stall rule and the JSON says it", "[apps][design]") {
  const std::string base =
      "design --nodes 3 --max-evaluations 80 --random-starts 0 --horizon 4 --impulses 5 "
      "--no-comparison --check none --modes 0.5615:0.0318 --json --stall-tolerance ";
  // A cycle never gains 90 % of the merit: the second and third Jacobians stall
  // (this small problem does not pass the KKT test within the budget).
  const auto loose = run_cli(base + "0.9");
  INFO(loose.err);
  REQUIRE((loose.exit_code == 0 || loose.exit_code == 1));
  const auto jl = loose.json();
  CHECK(jl["stall_tolerance"].get<double>() == 0.9);
  CHECK(jl["status"].get<std::string>().find("stall_tolerance") != std::string::npos);
  // 0 never stops on a stall: the KKT test, the radius or the budget does.
  const auto never = run_cli(base + "0");
  INFO(never.err);
  REQUIRE((never.exit_code == 0 || never.exit_code == 1));
  const auto jn = never.json();
  CHECK(jn["stall_tolerance"].get<double>() == 0.0);
  CHECK(jn["status"].get<std::string>().find("stall_tolerance") == std::string::npos);
  CHECK(jn["evaluations"].get<int>() >= jl["evaluations"].get<int>());
}

TEST_CASE("design --gradients: sensitivities by default, differences on request, the same "
          "budget", "[apps][design]") {
  const std::string base =
      "design --nodes 3 --max-evaluations 60 --random-starts 0 --horizon 4 --impulses 5 "
      "--no-comparison --check none --modes 0.5615:0.0318 --json";
  const auto exact = run_cli(base);
  INFO(exact.err);
  REQUIRE((exact.exit_code == 0 || exact.exit_code == 1));
  const auto je = exact.json();
  CHECK(je["gradients"].get<std::string>() == "sensitivity");
  const auto fd = run_cli(base + " --gradients differences");
  INFO(fd.err);
  REQUIRE((fd.exit_code == 0 || fd.exit_code == 1));
  const auto jd = fd.json();
  CHECK(jd["gradients"].get<std::string>() == "differences");
  // A sensitivity Jacobian counts as the n + 1 flights it replaces: neither run
  // passes its budget, and both took Jacobians.
  for (const auto* j : {&je, &jd}) {
    CHECK((*j)["evaluations"].get<int>() <= 60);
    CHECK((*j)["trust_region_iterations"].get<int>() >= 1);
  }
  // The start is the same shaper, so the first Jacobian's objective is the same.
  CHECK(je["starts"][0]["start_objective"].get<double>() ==
        jd["starts"][0]["start_objective"].get<double>());
}
