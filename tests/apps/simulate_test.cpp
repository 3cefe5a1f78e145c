// gsashape simulate: the JSON keys, the trace file, and bad input.
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "cli_support.hpp"

using gsashape::test::run_cli;
using gsashape::test::write_text;

TEST_CASE("simulate prints the observables", "[apps][simulate]") {
  const auto r = run_cli("simulate --horizon 3 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  for (const char* key : {"range_alpha_deg", "range_beta_deg", "final_position", "max_tilt_deg",
                          "steps", "rhs_evaluations", "status", "residual_alpha_deg"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  CHECK(j["final_position"].size() == 3);
  CHECK(j["status"] == "success");
  CHECK(j["range_alpha_deg"].get<double>() > 0.0);
}

TEST_CASE("simulate writes a trace with a header", "[apps][simulate]") {
  const std::string dir = gsashape::test::temp_dir("simulate");
  const auto r = run_cli("simulate --horizon 1 --trace " + dir + "/t.csv --trace-interval 0.1");
  REQUIRE(r.exit_code == 0);
  std::ifstream in(dir + "/t.csv");
  std::string header;
  std::getline(in, header);
  CHECK(header == "t_s,x_m,y_m,z_m,phi_deg,theta_deg,psi_deg,alpha_deg,beta_deg");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  CHECK(rows == 11);  // t = 0, 0.1, ..., 1.0
}

TEST_CASE("a shaper file is flown, and a bad one exits 2 naming the field", "[apps][simulate]") {
  const std::string dir = gsashape::test::temp_dir("simulate");
  write_text(dir + "/zv.json", R"({"times": [0, 0.89], "amplitudes": [0.52, 0.48]})");
  const auto ok = run_cli("simulate --horizon 2 --json --shaper-file " + dir + "/zv.json");
  REQUIRE(ok.exit_code == 0);
  CHECK(ok.json()["shaper"]["times"].size() == 2);

  const std::vector<std::pair<std::string, std::string>> files = {
      {R"({"times": [0, 1], "amplitudes": [0.5, 0.4]})", "amplitudes"},
      {R"({"times": [-1, 1], "amplitudes": [0.5, 0.5]})", "times"},
      {R"({"times": [0, 1, 0.5], "amplitudes": [0.3, 0.3, 0.4]})", "times"},
      {R"({"times": [0, 1], "amplitudes": [0.5]})", "amplitudes"},
      {R"({"times": [0, 1]})", "amplitudes"},
      {R"({"times": [0, "x"], "amplitudes": [0.5, 0.5]})", "times"},
      {R"({"times": [0, 1], "amplitudes": [0.5, 0.5)", "malformed"},
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string f = dir + "/bad" + std::to_string(i) + ".json";
    write_text(f, files[i].first);
    INFO(files[i].first);
    const auto r = run_cli("simulate --horizon 1 --shaper-file " + f);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(files[i].second) != std::string::npos);
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
}

TEST_CASE("simulate rejects bad parameters with exit 2 naming the field", "[apps][simulate]") {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--mass 0", "payload_mass"},     {"--mass -1", "payload_mass"},
      {"--length 0", "cable_length"},   {"--length -2", "cable_length"},
      {"--mass nan", "mass"},           {"--horizon -1", "duration"},
      {"--rtol 0", "rtol"},             {"--trace-interval 0 --trace x.csv", "trace-interval"},
  };
  for (const auto& [args, field] : cases) {
    INFO(args);
    const auto r = run_cli("simulate " + args);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(field) != std::string::npos);
  }
}
