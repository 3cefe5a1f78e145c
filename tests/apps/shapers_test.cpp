// gsashape shapers: exit codes, the JSON shape, paper Table II, files for simulate.
#include <catch2/catch.hpp>
#include <cmath>

#include "cli_support.hpp"

using gsashape::test::run_cli;

namespace {
const std::string kPaperModes = "--modes 0.56294:0.033,0.49667:0.0711";
}

TEST_CASE("shapers --json: every shaper with times, amplitudes, duration, insensitivity",
          "[apps][shapers]") {
  const auto r = run_cli("shapers --json " + kPaperModes);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  for (const char* name : {"nonrobust", "robust", "minimax", "zvdd", "ei"}) {
    INFO(name);
    REQUIRE(j.contains(name));
    const auto& e = j[name];
    REQUIRE(e["times"].size() == e["amplitudes"].size());
    double sum = 0.0;
    for (const auto& a : e["amplitudes"]) sum += a.get<double>();
    CHECK(std::abs(sum - 1.0) <= 1e-12);
    CHECK(e["duration_s"].get<double>() == e["times"].back().get<double>());
    REQUIRE(e["modes"].size() == 2);
    CHECK(e["modes"][0]["insensitivity"]["width"].get<double>() > 0.0);
  }
  CHECK(j["nonrobust"]["times"].size() == 4);
  CHECK(j["robust"]["times"].size() == 9);
  CHECK(j["minimax"]["times"].size() == 9);
  // Paper Table II to 4 decimals (the full table is checked in tests/shaping).
  CHECK(std::abs(j["nonrobust"]["amplitudes"][0].get<double>() - 0.2923) <= 0.5e-4);
  CHECK(std::abs(j["robust"]["amplitudes"][4].get<double>() - 0.2462) <= 0.5e-4);
  CHECK(std::abs(j["minimax"]["amplitudes"][4].get<double>() - 0.1959) <= 0.5e-4);
  CHECK(std::abs(j["robust"]["duration_s"].get<double>() - 3.7898) <= 0.5e-4);
}

TEST_CASE("shapers --out files feed simulate --shaper-file", "[apps][shapers]") {
  const std::string dir = gsashape::test::temp_dir("shapers");
  REQUIRE(run_cli("shapers " + kPaperModes + " --out " + dir).exit_code == 0);
  const auto unshaped = run_cli("simulate --json").json();
  const auto shaped = run_cli("simulate --json --shaper-file " + dir + "/robust.json");
  REQUIRE(shaped.exit_code == 0);
  CHECK(shaped.json()["shaper"]["times"].size() == 9);
  CHECK(shaped.json()["range_alpha_deg"].get<double>() < unshaped["range_alpha_deg"].get<double>());
}

TEST_CASE("shapers without --modes identifies them from the flight", "[apps][shapers]") {
  const auto j = run_cli("shapers --json").json();
  REQUIRE(j["modes"].size() == 2);
  CHECK(j["modes"][0]["frequency_hz"].get<double>() > 0.54);
  CHECK(j["modes"][0]["frequency_hz"].get<double>() < 0.59);
}

TEST_CASE("shapers: bad input exits 2 and names the field", "[apps][shapers][bad-input]") {
  const auto f = run_cli("shapers --modes 0:0.03");
  CHECK(f.exit_code == 2);
  CHECK(f.err.find("frequency_hz") != std::string::npos);
  const auto fn = run_cli("shapers --modes -0.5:0.03");
  CHECK(fn.exit_code == 2);
  CHECK(fn.err.find("frequency_hz") != std::string::npos);
  const auto z = run_cli("shapers --modes 0.5:1.0");
  CHECK(z.exit_code == 2);
  CHECK(z.err.find("damping_ratio") != std::string::npos);
  const auto zn = run_cli("shapers --modes 0.5:-0.1");
  CHECK(zn.exit_code == 2);
  CHECK(zn.err.find("damping_ratio") != std::string::npos);
  const auto syntax = run_cli("shapers --modes 0.5");
  CHECK(syntax.exit_code == 2);
  CHECK(syntax.err.find("--modes[0]") != std::string::npos);

  const std::string dir = gsashape::test::temp_dir("shapers-bad");
  gsashape::test::write_text(dir + "/sum.json", R"({"times": [0, 1], "amplitudes": [0.5, 0.6]})");
  const auto sum = run_cli("shapers " + kPaperModes + " --analyze " + dir + "/sum.json");
  CHECK(sum.exit_code == 2);
  CHECK(sum.err.find("sum of amplitudes") != std::string::npos);
  gsashape::test::write_text(dir + "/neg.json", R"({"times": [-1, 1], "amplitudes": [0.5, 0.5]})");
  const auto neg = run_cli("shapers " + kPaperModes + " --analyze " + dir + "/neg.json");
  CHECK(neg.exit_code == 2);
  CHECK(neg.err.find("times[0]") != std::string::npos);
  gsashape::test::write_text(dir + "/ok.json",
                             R"({"times": [0, 0.8882], "amplitudes": [0.5, 0.5]})");
  const auto ok = run_cli("shapers --json " + kPaperModes + " --analyze " + dir + "/ok.json");
  CHECK(ok.exit_code == 0);
  CHECK(ok.json().contains("analyzed"));
}
