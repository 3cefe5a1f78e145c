// gsashape identify: exit codes and the JSON shape.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "cli_support.hpp"

using gsashape::test::run_cli;

TEST_CASE("identify --json gives alpha and beta near 0.56 Hz, zeta ~0.03", "[apps][identify]") {
  const std::string dir = gsashape::test::temp_dir("identify");
  const auto r = run_cli("identify --json --spectrum " + dir + "/spectrum.csv");
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  for (const char* axis : {"alpha", "beta"}) {
    INFO(axis);
    REQUIRE(j.contains(axis));
    const double f = j[axis]["frequency_hz"].get<double>();
    const double z = j[axis]["damping_ratio"].get<double>();
    // Spec §8: both modes of this model sit near 0.56 Hz with ζ ≈ 0.03.
    CHECK(f > 0.54);
    CHECK(f < 0.59);
    CHECK(z > 0.02);
    CHECK(z < 0.04);
  }
  CHECK(j["window_s"].size() == 2);
  std::ifstream csv(dir + "/spectrum.csv");
  REQUIRE(csv.good());
  std::string header;
  std::getline(csv, header);
  CHECK(header == "frequency_hz,amplitude_alpha_deg,amplitude_beta_deg");
}

TEST_CASE("identify: interpolation does not move the modes", "[apps][identify]") {
  const auto a = run_cli("identify --json").json();
  const auto b = run_cli("identify --json --interpolation dtft --zero-padding 16").json();
  for (const char* axis : {"alpha", "beta"}) {
    const double fa = a[axis]["frequency_hz"].get<double>();
    const double fb = b[axis]["frequency_hz"].get<double>();
    CHECK(std::abs(fa - fb) <= 1e-4 * fa);  // as in tests/shaping/identify_test.cpp
  }
}

TEST_CASE("identify: bad input exits 2 naming the flag", "[apps][identify][bad-input]") {
  const auto r = run_cli("identify --interpolation cubic");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--interpolation") != std::string::npos);
  const auto w = run_cli("identify --window-start 20");
  CHECK(w.exit_code == 2);
  CHECK(w.err.find("--window-start") != std::string::npos);
  const auto p = run_cli("identify --zero-padding 0");
  CHECK(p.exit_code == 2);
  CHECK(p.err.find("zero_padding") != std::string::npos);
}
