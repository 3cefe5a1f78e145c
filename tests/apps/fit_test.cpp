// gsashape fit: JSON shape, analytic answers on small exact problems, save/eval
// round trip, projection on a grid, and bad input (exit 2 naming the field).
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::run_cli;
using gsashape::test::temp_dir;
using gsashape::test::write_text;

// y = 1 + 2 x1 + 3 x1 x2 on x ~ U[0, 1]^2, exactly quadratic: every fit of degree >= 2
// is exact. With t = x - 1/2 (variance 1/12): y = 1 + 2(t1 + 1/2) + 3 (t1 + 1/2)(t2 + 1/2),
// mean 1 + 1 + 3/4 = 2.75; y - mean = 3.5 t1 + 1.5 t2 + 3 t1 t2, so
// V1 = 12.25/12, V2 = 2.25/12, V12 = 9/144, V = 14.5/12 + 1/16.
std::string exact_csv(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::ostringstream s;
  s.precision(17);
  s << "x1,x2,y,unused\n";
  for (int k = 0; k < n; ++k) {
    const double a = u(rng), b = u(rng);
    s << a << "," << b << "," << 1 + 2 * a + 3 * a * b << ",0\n";
  }
  return s.str();
}

const std::string kInputs = " --input x1=uniform:0:1 --input x2=uniform:0:1 --output y";

TEST_CASE("fit --json gives the analytic moments, indices and Shapley effects", "[fit]") {
  const std::string dir = temp_dir("fit");
  write_text(dir + "/runs.csv", exact_csv(30, 1));
  for (const char* method : {"ols", "lars", "omp"}) {
    INFO(method);
    const auto r = run_cli("fit --data " + dir + "/runs.csv" + kInputs + " --method " + method +
                           " --degree 3 --json");
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const auto j = r.json();
    const auto& y = j.at("outputs").at("y");
    const double v1 = 12.25 / 12, v2 = 2.25 / 12, v12 = 9.0 / 144, v = v1 + v2 + v12;
    // An exact fit from 30 runs: rounding only, amplified by the design's conditioning.
    const double tol = 1e-10;
    CHECK_NEAR(y.at("mean").get<double>(), 2.75, tol);
    CHECK_NEAR(y.at("variance").get<double>(), v, tol);
    CHECK_NEAR(y.at("sobol_first").at("x1").get<double>(), v1 / v, tol);
    CHECK_NEAR(y.at("sobol_total").at("x2").get<double>(), (v2 + v12) / v, tol);
    CHECK_NEAR(y.at("shapley").at("x1").get<double>(), (v1 + v12 / 2) / v, tol);
    CHECK_NEAR(y.at("shapley").at("x2").get<double>(), (v2 + v12 / 2) / v, tol);
    CHECK(y.at("loo_error").get<double>() < 1e-20);
    CHECK(y.at("degree") == 3);
    CHECK(y.at("terms").get<int>() >= 4);
  }
}

TEST_CASE("fit --save then eval reproduces the fitted values", "[fit]") {
  const std::string dir = temp_dir("fit-save");
  write_text(dir + "/runs.csv", exact_csv(40, 2));
  const auto r = run_cli("fit --data " + dir + "/runs.csv" + kInputs + " --save " + dir +
                         "/model.json --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  write_text(dir + "/points.csv", "x2,x1\n0.25,0.5\n1,0\n0.125,0.875\n");
  const auto e =
      run_cli("eval --model " + dir + "/model.json --data " + dir + "/points.csv --json");
  INFO(e.err);
  REQUIRE(e.exit_code == 0);
  const auto e_json = e.json();
  const auto& v = e_json.at("outputs").at("y");
  REQUIRE(v.size() == 3);
  auto f = [](double a, double b) { return 1 + 2 * a + 3 * a * b; };
  CHECK_NEAR(v[0].get<double>(), f(0.5, 0.25), 1e-10);
  CHECK_NEAR(v[1].get<double>(), f(0.0, 1.0), 1e-10);
  CHECK_NEAR(v[2].get<double>(), f(0.875, 0.125), 1e-10);
  // The CSV form, to a file.
  const auto c = run_cli("eval --model " + dir + "/model.json --data " + dir +
                         "/points.csv --out " + dir + "/pred.csv");
  REQUIRE(c.exit_code == 0);
  std::ifstream in(dir + "/pred.csv");
  std::string header;
  std::getline(in, header);
  CHECK(header == "x1,x2,y");
}

TEST_CASE("fit --method projection on a Gauss grid of normal inputs", "[fit]") {
  // 5-point Gauss-Hermite nodes of N(0,1): y = x^2 has mean 1, variance 2 exactly.
  const double n[5] = {-2.8569700138728056, -1.3556261799742659, 0.0, 1.3556261799742659,
                       2.8569700138728056};
  std::ostringstream s;
  s.precision(17);
  s << "x,y\n";
  for (double x : n) s << 3.0 + 2.0 * x << "," << x * x << "\n";  // x ~ normal:3:2
  const std::string dir = temp_dir("fit-proj");
  write_text(dir + "/grid.csv", s.str());
  const auto r = run_cli("fit --data " + dir +
                         "/grid.csv --input x=normal:3:2 --output y "
                         "--method projection --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto r_json = r.json();
  const auto& y = r_json.at("outputs").at("y");
  CHECK_NEAR(y.at("mean").get<double>(), 1.0, 1e-12);
  CHECK_NEAR(y.at("variance").get<double>(), 2.0, 1e-12);
  CHECK(y.at("degree") == 4);
  // Not a grid: refused with a message naming the method.
  write_text(dir + "/bad.csv", "x,y\n0.1,1\n0.5,2\n0.9,3\n");
  const auto b = run_cli("fit --data " + dir +
                         "/bad.csv --input x=normal:3:2 --output y "
                         "--method projection");
  CHECK(b.exit_code == 2);
  CHECK_THAT(b.err, Contains("--method = projection"));
}

TEST_CASE("fit bad input exits 2 naming the field", "[fit]") {
  const std::string dir = temp_dir("fit-bad");
  write_text(dir + "/runs.csv", exact_csv(8, 3));
  const std::string data = "fit --data " + dir + "/runs.csv";
  // Too few runs for the basis: a clear message, not a singular solve.
  auto r = run_cli(data + kInputs + " --method ols --degree 4");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("runs = 8") && Contains("basis terms"));
  r = run_cli(data + " --input x1=uniform:0:1 --input x2=weibull:1:2 --output y");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("x2"));
  r = run_cli(data + " --input x1=uniform:0:1 --input x3=uniform:0:1 --output y");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("x3"));
  r = run_cli(data + kInputs + " --method kriging");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("--method"));
  write_text(dir + "/nan.csv", "x1,x2,y\n0.1,0.2,nan\n0.3,0.4,1\n");
  r = run_cli("fit --data " + dir + "/nan.csv" + kInputs);
  CHECK(r.exit_code == 2);
  write_text(dir + "/out.csv", "x1,x2,y\n0.1,1.5,1\n0.3,0.4,1\n");
  r = run_cli("fit --data " + dir + "/out.csv" + kInputs);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("x2"));
}

}  // namespace
