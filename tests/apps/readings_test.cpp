// The model variants through the program (issue 18): the three config keys are printed by
// `config`, a bad value exits 2 naming the key, the value and the choices, the presets in
// docs/readings/ are the readings of `paper --reading`, and `simulate` flies them.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "cli_support.hpp"

using gsashape::test::run_cli;

namespace {
const std::string kReadings = std::string(GSASHAPE_SOURCE_DIR) + "/docs/readings/";
}  // namespace

TEST_CASE("config prints the model variant keys with the spec's defaults", "[apps][readings]") {
  const auto r = run_cli("config --json");
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["plant"]["swing_angles"] == "rx_ry");
  CHECK(j["plant"]["actuation"] == "thrust");
  CHECK(j["controller"]["attitude_setpoint"] == "tracking");
}

TEST_CASE("a bad model variant exits 2 with one line naming the key, value and choices",
          "[apps][readings]") {
  const std::string dir = gsashape::test::temp_dir("readings");
  struct Case {
    std::string toml, key, value, choices;
  };
  const Case cases[] = {
      {"[plant]\nswing_angles = \"xy\"\n", "plant.swing_angles", "\"xy\"", "\"ry_rx\""},
      {"[plant]\nactuation = \"force\"\n", "plant.actuation", "\"force\"", "\"inertial_force\""},
      {"[controller]\nattitude_setpoint = \"flat\"\n", "controller.attitude_setpoint", "\"flat\"",
       "\"level\""},
  };
  for (const auto& c : cases) {
    INFO(c.toml);
    gsashape::test::write_text(dir + "/bad.toml", c.toml);
    const auto r = run_cli("simulate --horizon 0.1 --config " + dir + "/bad.toml");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("config: key '" + c.key + "' = " + c.value + ": expected") !=
          std::string::npos);
    CHECK(r.err.find(c.choices) != std::string::npos);
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
  const auto r = run_cli("paper --reading paper --out " + dir + "/p");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--reading = \"paper\": expected spec, literal or level") != std::string::npos);
}

TEST_CASE("the presets in docs/readings set the readings of paper --reading", "[apps][readings]") {
  struct Preset {
    const char* name;
    const char* swing_angles;
    const char* actuation;
    const char* attitude_setpoint;
  };
  for (const Preset p : {Preset{"spec", "rx_ry", "thrust", "tracking"},
                         Preset{"literal", "ry_rx", "inertial_force", "tracking"},
                         Preset{"level", "ry_rx", "inertial_force", "level"}}) {
    INFO(p.name);
    const auto r = run_cli("config --json --config " + kReadings + p.name + ".toml");
    REQUIRE(r.exit_code == 0);
    const auto j = r.json();
    CHECK(j["plant"]["swing_angles"] == p.swing_angles);
    CHECK(j["plant"]["actuation"] == p.actuation);
    CHECK(j["controller"]["attitude_setpoint"] == p.attitude_setpoint);
  }
}

TEST_CASE("simulate flies the literal reading from its preset", "[apps][readings]") {
  // Issue 18's nominal ranges of the literal reading, to its 0.2 % target
  // (tests/dynamics/flight_test.cpp checks the library; this, that the config reaches it).
  constexpr double kIssueTarget = 2e-3;
  const auto r = run_cli("simulate --json --config " + kReadings + "literal.toml");
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  const double ra = j["range_alpha_deg"].get<double>(), rb = j["range_beta_deg"].get<double>();
  INFO("R_alpha " << ra << ", R_beta " << rb);
  CHECK(std::abs(ra / 14.899 - 1.0) <= kIssueTarget);
  CHECK(std::abs(rb / 28.833 - 1.0) <= kIssueTarget);
}

TEST_CASE("paper --reading literal runs the pipeline on the literal model", "[apps][readings]") {
  const std::string dir = gsashape::test::temp_dir("paper_reading");
  const auto r = run_cli("paper --quick --json --reading literal --out " + dir + "/p");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["reading"]["name"] == "literal");
  CHECK(j["reading"]["plant.swing_angles"] == "ry_rx");
  CHECK(j["reading"]["plant.actuation"] == "inertial_force");
  CHECK(j["reading"]["controller.attitude_setpoint"] == "tracking");
  // The identified α mode is the literal model's, 0.5497 Hz (docs/results.md), not the spec's
  // 0.5615 Hz: 5e-4 Hz is 20x below their difference and far above the identification's
  // 3e-5 relative dependence on interpolation and padding.
  const double f = j["modes"][0]["frequency_hz"].get<double>();
  CHECK(std::abs(f - 0.5497) <= 5e-4);
}
