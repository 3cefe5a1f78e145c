// The conventions every subcommand shares: help, version, exit codes, strict
// config files.
#include <catch2/catch.hpp>

#include "cli_support.hpp"

using gsashape::test::run_cli;
using gsashape::test::without_wall_time;

namespace {
// An error message is one line: the text up to the first newline is all of it.
bool one_line(const std::string& s) {
  return !s.empty() && s.find('\n') == s.size() - 1;
}
}  // namespace

TEST_CASE("help lists the subcommands and exits 0", "[apps][framework]") {
  const auto r = run_cli("--help");
  CHECK(r.exit_code == 0);
  for (const char* cmd : {"simulate", "identify", "shapers", "mc", "fit", "eval", "pce", "design", "config"}) {
    INFO(cmd);
    CHECK(r.out.find(cmd) != std::string::npos);
  }
}

TEST_CASE("the version flag prints the version", "[apps][framework]") {
  const auto r = run_cli("--version");
  CHECK(r.exit_code == 0);
  CHECK(r.out.rfind("gsashape ", 0) == 0);
}

TEST_CASE("an unknown flag exits 2 with one line naming it", "[apps][framework]") {
  const auto r = run_cli("--no-such-flag");
  CHECK(r.exit_code == 2);
  CHECK(one_line(r.err));
  CHECK(r.err.find("--no-such-flag") != std::string::npos);
  const auto s = run_cli("simulate --no-such-flag");
  CHECK(s.exit_code == 2);
  CHECK(s.err.find("--no-such-flag") != std::string::npos);
}

TEST_CASE("a config file with a misspelt key exits 2 naming the key", "[apps][framework]") {
  const std::string dir = gsashape::test::temp_dir("config");
  gsashape::test::write_text(dir + "/c.toml", "[plant]\npayload_mas = 0.5\n");
  const auto r = run_cli("simulate --horizon 0.5 --config " + dir + "/c.toml");
  CHECK(r.exit_code == 2);
  CHECK(one_line(r.err));
  CHECK(r.err.find("plant.payload_mas") != std::string::npos);
}

TEST_CASE("a config file with a wrong type exits 2 naming the key", "[apps][framework]") {
  const std::string dir = gsashape::test::temp_dir("config");
  gsashape::test::write_text(dir + "/c.toml", "[plant]\npayload_mass = \"heavy\"\n");
  const auto r = run_cli("simulate --horizon 0.5 --config " + dir + "/c.toml");
  CHECK(r.exit_code == 2);
  CHECK(one_line(r.err));
  CHECK(r.err.find("plant.payload_mass") != std::string::npos);
  CHECK(r.err.find("expected a number") != std::string::npos);
}

TEST_CASE("an unknown config section exits 2 naming it", "[apps][framework]") {
  const std::string dir = gsashape::test::temp_dir("config");
  gsashape::test::write_text(dir + "/c.toml", "[plnat]\npayload_mass = 0.5\n");
  const auto r = run_cli("simulate --horizon 0.5 --config " + dir + "/c.toml");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("plnat.payload_mass") != std::string::npos);
}

TEST_CASE("a malformed config file exits 2 with its line", "[apps][framework]") {
  const std::string dir = gsashape::test::temp_dir("config");
  gsashape::test::write_text(dir + "/c.toml", "[plant\npayload_mass = 0.5\n");
  const auto r = run_cli("simulate --horizon 0.5 --config " + dir + "/c.toml");
  CHECK(r.exit_code == 2);
  CHECK(one_line(r.err));
  CHECK(r.err.find("c.toml:1") != std::string::npos);
}

TEST_CASE("a config value is used and a flag overrides it", "[apps][framework]") {
  const std::string dir = gsashape::test::temp_dir("config");
  gsashape::test::write_text(dir + "/c.toml", "[plant]\npayload_mass = -1.0\n");
  // The config's bad mass is rejected ...
  const auto bad = run_cli("simulate --horizon 0.5 --config " + dir + "/c.toml");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("payload_mass") != std::string::npos);
  // ... unless the flag overrides it.
  const auto good = run_cli("simulate --horizon 0.5 --mass 0.6 --json --config " + dir + "/c.toml");
  CHECK(good.exit_code == 0);
}

TEST_CASE("config prints every key, and its output is a valid config", "[apps][framework]") {
  const auto d = run_cli("config");
  REQUIRE(d.exit_code == 0);
  for (const char* key : {"[plant]", "payload_mass", "[controller.xy]", "[integrator]", "rtol",
                          "[uncertainty]", "[mc]", "[pce]", "[design]", "[reference]"}) {
    INFO(key);
    CHECK(d.out.find(key) != std::string::npos);
  }
  const std::string dir = gsashape::test::temp_dir("config");
  gsashape::test::write_text(dir + "/all.toml", d.out);
  const auto again = run_cli("config --config " + dir + "/all.toml");
  REQUIRE(again.exit_code == 0);
  // Same values after the header line: the defaults round-trip.
  CHECK(again.out.substr(again.out.find('\n')) == d.out.substr(d.out.find('\n')));
  gsashape::test::write_text(dir + "/one.toml", "[plant]\ncable_length = 1.5\n");
  const auto one = run_cli("config --json --config " + dir + "/one.toml");
  REQUIRE(one.exit_code == 0);
  CHECK(one.json()["plant"]["cable_length"].get<double>() == 1.5);
  CHECK(one.json()["plant"]["payload_mass"].get<double>() == 0.6);
}

TEST_CASE("a renamed flag keeps its old name for one release, with a warning",
          "[apps][framework]") {
  // --duration was the flight horizon in simulate, mc, pce and study, and the shaper's
  // t_f in design; both now have one name (--horizon, --shaper-duration).
  const auto now = run_cli("simulate --horizon 1 --json");
  const auto old = run_cli("simulate --duration 1 --json");
  REQUIRE(now.exit_code == 0);
  REQUIRE(old.exit_code == 0);
  CHECK(without_wall_time(old.json()) == without_wall_time(now.json()));
  CHECK(now.err.empty());
  CHECK(old.err ==
        "gsashape: warning: --duration is deprecated: use --horizon (the old name goes in the "
        "next release)\n");
  const auto both = run_cli("simulate --duration 1 --horizon 2");
  CHECK(both.exit_code == 2);
  const auto design = run_cli("design --duration -1");
  CHECK(design.exit_code == 2);
  CHECK(design.err.find("--duration is deprecated: use --shaper-duration") != std::string::npos);
  CHECK(design.err.find("--duration = -1") != std::string::npos);
}
