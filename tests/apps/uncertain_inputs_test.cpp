// Uncertain inputs by configuration key (--uncertain KEY=DIST, [uncertainty]):
// naming, flight counts, exact invariants of the estimators in d inputs, and bad
// input. Tiny studies (2-s flights, a few base samples) keep this fast.
#include <cmath>
#include <string>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::run_cli;
using gsashape::test::without_wall_time;
using gsashape::test::temp_dir;
using gsashape::test::write_text;

const std::string kMc = "mc --samples 8 --horizon 2 --json";
const std::string kUav = " --uncertain plant.uav_mass=uniform:2.7:3.3";
const std::string kGain = " --uncertain controller.xy.kpv=uniform:0.72:1.08";

// Shapley effects and first/total indices sum to one within rounding of a
// sum of d numbers in [0, 1] (PCE: exact up to floating point).
constexpr double kSumTolerance = 1e-12;

TEST_CASE("mc --uncertain names each input by its key and flies N 2^d flights", "[uncertain]") {
  const auto r = run_cli(kMc + kUav + kGain);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("inputs").size() == 4);
  CHECK(j.at("inputs").at("mass") == "uniform:0.2:1");
  CHECK(j.at("inputs").at("length") == "uniform:0.2:1.8");
  CHECK(j.at("inputs").at("plant.uav_mass") == "uniform:2.7:3.3");
  CHECK(j.at("inputs").at("controller.xy.kpv") == "uniform:0.72:1.08");
  CHECK(j.at("flights") == 8 * 16);  // N 2^d, d = 4
  CHECK(j.at("flight_cost").at("shapley") == 8 * 16);
  CHECK(j.at("flight_cost").at("sobol_first_total") == 8 * 6);  // N (d + 2)
  const auto& sh = j.at("outputs").at("range_alpha_deg").at("shapley");
  REQUIRE(sh.size() == 4);
  double sum = 0.0;
  for (const auto& [name, v] : sh.items()) sum += v.get<double>();
  // The closed-index Shapley combination sums to exactly V / V (one) by construction.
  CHECK(std::abs(sum - 1.0) <= kSumTolerance);
}

TEST_CASE("mc --no-shapley flies N (d + 2) flights and reports no Shapley effects",
          "[uncertain]") {
  const auto r = run_cli(kMc + kUav + kGain + " --no-shapley");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("flights") == 8 * 6);
  CHECK_FALSE(j.at("flight_cost").contains("shapley"));
  CHECK_FALSE(j.at("outputs").at("range_alpha_deg").contains("shapley"));
  CHECK(j.at("outputs").at("range_alpha_deg").at("sobol_total").size() == 4);
}

TEST_CASE("an input the flight does not depend on gets a total index of exactly zero",
          "[uncertain]") {
  // The velocity of a velocity-pulse mission does nothing in the default step
  // mission: f(A) and f(A_B^i) are the same flights bit for bit, so Jansen's
  // total index, mean((f(A) - f(A_B^i))^2) / 2V, is exactly 0.
  const auto r = run_cli(kMc + " --uncertain reference.velocity.x=uniform:4:6");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    INFO(out);
    CHECK(j.at("outputs").at(out).at("sobol_total").at("reference.velocity.x") == 0.0);
  }
}

TEST_CASE("the two classic inputs by key, flag or config give the same numbers", "[uncertain]") {
  const auto plain = run_cli(kMc + " --mass 0.3:0.9");
  const auto by_key = run_cli(kMc + " --uncertain plant.payload_mass=uniform:0.3:0.9");
  const auto by_short = run_cli(kMc + " --uncertain mass=uniform:0.3:0.9");
  REQUIRE(plain.exit_code == 0);
  REQUIRE(by_key.exit_code == 0);
  REQUIRE(by_short.exit_code == 0);
  CHECK(without_wall_time(by_key.json()) == without_wall_time(plain.json()));
  CHECK(without_wall_time(by_short.json()) == without_wall_time(plain.json()));

  const std::string dir = temp_dir("uncertain-config");
  write_text(dir + "/u.toml",
             "[uncertainty]\n\"plant.uav_mass\" = \"uniform:2.7:3.3\"\n"
             "controller.xy.kpv = \"uniform:0.72:1.08\"\n");
  const auto from_config = run_cli(kMc + " --config " + dir + "/u.toml");
  const auto from_flags = run_cli(kMc + kGain + kUav);
  INFO(from_config.err);
  REQUIRE(from_config.exit_code == 0);
  REQUIRE(from_flags.exit_code == 0);
  // Config keys come in key order (controller.* before plant.*); flags in the
  // order given, here the same.
  CHECK(without_wall_time(from_config.json()) == without_wall_time(from_flags.json()));
  // A flag replaces the config's distribution of the same key.
  const auto replaced =
      run_cli(kMc + " --config " + dir + "/u.toml --uncertain plant.uav_mass=uniform:0.8:1.2");
  REQUIRE(replaced.exit_code == 0);
  CHECK(replaced.json().at("inputs").at("plant.uav_mass") == "uniform:0.8:1.2");
}

TEST_CASE("pce switches to a sparse design when the tensor grid is unaffordable, and says so",
          "[uncertain]") {
  // Five inputs: 8^5 = 32768 grid flights > 1000, so a Sobol' design of 50 d = 250 flights
  // with LARS. Exact PCE indices: Shapley effects sum to one and are non-negative.
  const auto r = run_cli("pce --horizon 2 --json" + kUav + kGain +
                         " --uncertain reference.scale=uniform:0.75:1.25");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("flights") == 250);
  CHECK(j.at("design") == "sobol");
  CHECK(j.at("method") == "lars");
  CHECK_THAT(j.at("automatic_choice").get<std::string>(), Contains("8^5"));
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    INFO(out);
    double sum = 0.0;
    for (const auto& [name, v] : j.at("outputs").at(out).at("shapley").items()) {
      CHECK(v.get<double>() >= 0.0);
      sum += v.get<double>();
    }
    CHECK(std::abs(sum - 1.0) <= kSumTolerance);
  }
  // With the grid asked for, or two inputs, nothing is chosen for the user.
  const auto two = run_cli("pce --horizon 2 --json");
  REQUIRE(two.exit_code == 0);
  CHECK_FALSE(two.json().contains("automatic_choice"));
  CHECK(two.json().at("flights") == 64);
}

TEST_CASE("design on three inputs: a constraint names any input, and the grids it cannot afford "
          "are replaced, said in the result", "[uncertain]") {
  // A 12^3 quadrature rule (the estimator a Shapley constraint gets for two inputs),
  // 10^3 grid nodes and a 16^3 check rule are all over the design's 500-flight tensor
  // limit: regression on 150 Sobol' flights (50 per input), and a Monte Carlo check.
  const auto r = run_cli(
      "design --max-evaluations 3 --check-flights 64 --horizon 4 --no-comparison "
      "--modes 0.5615:0.0318,0.5619:0.0278 --json" +
      kUav + " --constraint 'shapley:plant.uav_mass:alpha<=0.9'");
  INFO(r.err);
  REQUIRE((r.exit_code == 0 || r.exit_code == 1));  // 3 evaluations cannot converge
  const auto j = r.json();
  CHECK(j.at("inputs").size() == 3);
  const auto& choices = j.at("automatic_choices");
  REQUIRE(choices.size() == 3);
  CHECK_THAT(choices[0].get<std::string>(), Contains("pce, not quadrature (its rule has 12^3"));
  CHECK_THAT(choices[1].get<std::string>(), Contains("Sobol' design of 150 flights"));
  CHECK_THAT(choices[2].get<std::string>(), Contains("check: mc"));
  CHECK(j.at("flights_per_evaluation") == 150);
  CHECK(j.at("check").at("estimator") == "mc");
  CHECK_THAT(j.at("constraints").at(0).at("name").get<std::string>(),
             Contains("plant.uav_mass"));
  CHECK(j.at("surrogate").at("outputs").at("range_alpha_deg").at("shapley").contains(
      "plant.uav_mass"));
}

TEST_CASE("bad uncertain inputs exit 2 naming the key, the value and what was expected",
          "[uncertain]") {
  struct Case {
    std::string args, message;
  };
  const std::string dir = temp_dir("uncertain-bad");
  write_text(dir + "/twice.toml",
             "[uncertainty]\n\"plant.payload_mass\" = \"uniform:0.3:1\"\n");
  write_text(dir + "/number.toml", "[uncertainty]\n\"plant.uav_mass\" = 1.0\n");
  write_text(dir + "/unknown.toml", "[uncertainty]\n\"plant.wings\" = \"uniform:1:2\"\n");
  const Case cases[] = {
      {"mc --uncertain plant.wings=uniform:1:2",
       "--uncertain = \"plant.wings\": expected mass, length or a numeric"},
      {"mc --uncertain plant.actuation=uniform:0:1",
       "--uncertain = \"plant.actuation\": expected a numeric model parameter"},
      {"pce --uncertain integrator.rtol=uniform:1e-9:1e-8",
       "--uncertain = \"integrator.rtol\": expected"},
      {"mc --uncertain plant.uav_mass", "--uncertain = \"plant.uav_mass\": expected KEY=DIST"},
      {"mc --uncertain =uniform:0:1", "--uncertain = \"=uniform:0:1\": expected KEY=DIST"},
      {"mc" + kUav + kUav, "expected each parameter once (plant.uav_mass is already set by"},
      {"mc --mass 0.3:0.9 --uncertain plant.payload_mass=uniform:0.3:1",
       "expected each parameter once (mass is already set by --mass)"},
      {"mc --uncertain plant.uav_mass=uniform:1.1:0.9",
       "--uncertain plant.uav_mass = \"uniform:1.1:0.9\""},
      {"mc --uncertain controller.xy.kp=normal:1:0.1",
       "expected a distribution whose support keeps controller.xy.kp valid"},
      {"mc --uncertain reference.scale=uniform:-1:1",
       "expected a distribution whose support keeps reference.scale valid"},
      {"mc --config " + dir + "/twice.toml",
       "config: key 'uncertainty.plant.payload_mass': expected each parameter once"},
      {"mc --config " + dir + "/number.toml",
       "config: key 'uncertainty.plant.uav_mass' = 1.0: expected a non-empty string"},
      {"mc --config " + dir + "/unknown.toml",
       "config: key 'uncertainty.plant.wings': expected mass, length or a numeric"},
      {"design --uncertain plant.uav_mass=uniform:2.7:3.3 --constraint "
       "'shapley:plant.ixx:alpha<=0.3'",
       "input = \"plant.ixx\": expected one of the uncertain inputs (mass, length, "
       "plant.uav_mass;"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args + " --horizon 2");
    INFO(c.args << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
  }
}

}  // namespace

TEST_CASE("study takes a third uncertain input: its reference, indices and kink sweeps cover it",
          "[uncertain]") {
  const auto r = run_cli("study --quick --uncertain plant.uav_mass=uniform:2.7:3.3 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["inputs"].size() == 3);
  for (const auto& sh : j["shapers"]) {
    for (const auto& [name, out] : sh["reference"]["outputs"].items()) {
      INFO(name);
      REQUIRE(out["shapley"].size() == 3);
      double sum = 0.0;
      for (const auto& [input, v] : out["shapley"].items()) sum += v.get<double>();
      // The quadrature's Shapley effects from exact closed variances sum to one.
      CHECK(std::abs(sum - 1.0) <= 1e-12);
    }
    // One sweep per input, length first, each holding the other two at their centres.
    REQUIRE(sh["kinks"].size() == 3);
    CHECK(sh["kinks"][0]["input"] == "length");
    for (const auto& k : sh["kinks"]) {
      CHECK(k["held"].size() == 2);
      CHECK_FALSE(k["held"].contains(k["input"].get<std::string>()));
      CHECK_FALSE(k.contains("fixed"));  // only two-input sweeps have one other input
    }
  }
}

TEST_CASE("paper takes a third uncertain input: Table VI names it, without a paper value",
          "[uncertain]") {
  const std::string dir = temp_dir("uncertain-paper");
  const auto r = run_cli("paper --quick --uncertain plant.uav_mass=uniform:2.7:3.3 --out " + dir +
                         "/o --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto& rows = j["paper_tables"]["table_VI"]["rows"];
  // Two designs x two outputs x three inputs.
  REQUIRE(rows.size() == 12);
  int third = 0;
  double sum = 0.0;  // the standard design's PCE Shapley effects of R_alpha
  for (const auto& row : rows) {
    const std::string effect = row[1].get<std::string>();
    if (row[0] == "standard GSA" && effect.find("(R_α)") != std::string::npos) {
      sum += row[5].get<double>();
    }
    if (effect.rfind("Sh_plant.uav_mass(", 0) == 0) {
      ++third;
      CHECK(row[2] == "");  // the paper has no such input
    } else {
      CHECK(row[2].is_number());
    }
  }
  CHECK(third == 4);
  // Exact Shapley effects from the PCE sum to one over the three inputs.
  CHECK(std::abs(sum - 1.0) <= 1e-12);
  // Pick-freeze with all closed indices: N (2 + 2^3 - 2) = 16 x 8 flights per shaper.
  CHECK_THAT(j["paper_tables"]["table_III"]["note"].get<std::string>(),
             Contains("N = 16 (128 flights per shaper)"));
}
