// gsashape eval: bad model files and point files exit 2 naming what is wrong.
#include <string>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::run_cli;
using gsashape::test::temp_dir;
using gsashape::test::write_text;

// y = 2 + 3 psi_1(z) with z = 2x - 1 for x ~ U[0, 1]: psi_1 = sqrt(3) z.
const std::string kModel = R"({"format": "gsashape-pce/1",
  "inputs": [{"name": "x", "distribution": "uniform:0:1", "family": "legendre"}],
  "outputs": [{"name": "y", "method": "ols", "degree": 1, "loo_error": 0,
               "indices": [[1], [0]], "coefficients": [3, 2]}]})";

TEST_CASE("eval evaluates a hand-written model file", "[eval]") {
  const std::string dir = temp_dir("eval");
  write_text(dir + "/m.json", kModel);
  write_text(dir + "/p.csv", "x\n0\n0.5\n1\n");
  const auto r = run_cli("eval --model " + dir + "/m.json --data " + dir + "/p.csv --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto r_json = r.json();
  const auto& y = r_json.at("outputs").at("y");
  const double s3 = std::sqrt(3.0);
  CHECK_NEAR(y[0].get<double>(), 2 - 3 * s3, 1e-14);
  CHECK_NEAR(y[1].get<double>(), 2.0, 1e-14);
  CHECK_NEAR(y[2].get<double>(), 2 + 3 * s3, 1e-14);
}

TEST_CASE("eval reads a CSV with a UTF-8 byte-order mark as without", "[eval]") {
  // Spreadsheets save CSV with one; it was part of the first column's name
  // ("column 'x' not in p.csv: expected one of \xEF\xBB\xBFx").
  const std::string dir = temp_dir("eval-bom");
  write_text(dir + "/m.json", kModel);
  write_text(dir + "/p.csv", "x\n0.5\n");
  write_text(dir + "/b.csv", "\xEF\xBB\xBFx\n0.5\n");
  const auto plain = run_cli("eval --model " + dir + "/m.json --data " + dir + "/p.csv");
  const auto bom = run_cli("eval --model " + dir + "/m.json --data " + dir + "/b.csv");
  INFO(bom.err);
  REQUIRE(plain.exit_code == 0);
  CHECK(bom.exit_code == 0);
  CHECK(bom.out == plain.out);
}

TEST_CASE("eval rejects broken models and points", "[eval]") {
  const std::string dir = temp_dir("eval-bad");
  write_text(dir + "/p.csv", "x\n0.5\n");
  write_text(dir + "/q.csv", "w\n0.5\n");
  write_text(dir + "/m.json", kModel);
  auto r = run_cli("eval --model " + dir + "/m.json --data " + dir + "/q.csv");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("x"));
  write_text(dir + "/bad1.json", R"({"format": "other"})");
  r = run_cli("eval --model " + dir + "/bad1.json --data " + dir + "/p.csv");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("format"));
  std::string m = kModel;
  m.replace(m.find("[3, 2]"), 6, "[3]");
  write_text(dir + "/bad2.json", m);
  r = run_cli("eval --model " + dir + "/bad2.json --data " + dir + "/p.csv");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("outputs[0]"));
  m = kModel;
  m.replace(m.find("legendre"), 8, "chebyshev");
  write_text(dir + "/bad3.json", m);
  r = run_cli("eval --model " + dir + "/bad3.json --data " + dir + "/p.csv");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("family"));
}

}  // namespace
