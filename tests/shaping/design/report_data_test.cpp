// The report's numbers: options, plot bounds, and one tiny report of real
// flights whose numbers must agree with the flights and estimators behind them.
#include "shaping/design/report_data.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shaping/design/flight_model.hpp"
#include "test_support.hpp"

namespace gs = gsashape::design;
namespace uq = gsashape::uq;
namespace dyn = gsashape::dynamics;
using Catch::Matchers::Contains;
using gsashape::test::kEps;

namespace {

uq::JointDistribution paper_inputs() {
  return uq::JointDistribution({"mass", "length"},
                               {uq::Distribution::uniform(0.2, 1.0),
                                uq::Distribution::uniform(0.2, 1.8)});
}

gs::ReportDataOptions tiny_options() {
  gs::ReportDataOptions o;
  o.grid = 2;
  o.mc_samples = 2;
  o.pce_nodes = 2;
  o.trace_interval = 0.1;
  return o;
}

}  // namespace

TEST_CASE("report data options name the field, its value and the expectation") {
  CHECK_NOTHROW(gs::ReportDataOptions{}.validate());
  auto o = tiny_options();
  o.grid = 1;
  CHECK_THROWS_WITH(o.validate(), Contains("grid = 1"));
  o = tiny_options();
  o.mc_samples = 0;
  CHECK_THROWS_WITH(o.validate(), Contains("mc_samples = 0"));
  o = tiny_options();
  o.pce_nodes = -3;
  CHECK_THROWS_WITH(o.validate(), Contains("pce_nodes"));
  o = tiny_options();
  o.mc_seed = -1;
  CHECK_THROWS_WITH(o.validate(), Contains("mc_seed"));
  o = tiny_options();
  o.trace_interval = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(o.validate(), Contains("trace_interval"));
}

TEST_CASE("plot bounds: the support, or the central 99 % of an unbounded input") {
  const gs::Bounds u = gs::plot_bounds(uq::Distribution::uniform(0.2, 1.8));
  CHECK(u.lo == 0.2);
  CHECK(u.hi == 1.8);
  const gs::Bounds n = gs::plot_bounds(uq::Distribution::normal(1.0, 0.5));
  // Standard normal 0.5 % quantile: -2.5758293035489; 1e-12 covers Boost's inverse.
  CHECK_NEAR(n.lo, 1.0 - 0.5 * 2.5758293035489004, 1e-12);
  CHECK_NEAR(n.hi, 1.0 + 0.5 * 2.5758293035489004, 1e-12);
}

TEST_CASE("report data rejects bad input naming the field") {
  const dyn::FlightScenario flight;
  const std::vector<gs::ReportShaper> one{{"none", "unshaped", {}}};
  CHECK_THROWS_WITH(gs::build_report_data(flight, paper_inputs(), {}, {}, {}, tiny_options()),
                    Contains("shapers"));
  CHECK_THROWS_WITH(gs::build_report_data(flight, paper_inputs(), {}, one,
                                          std::vector<gs::GivenStatistics>(2), tiny_options()),
                    Contains("given"));
  const uq::JointDistribution swapped({"length", "mass"}, {uq::Distribution::uniform(0.2, 1.8),
                                                           uq::Distribution::uniform(0.2, 1.0)});
  CHECK_THROWS_WITH(gs::build_report_data(flight, swapped, {}, one, {}, tiny_options()),
                    Contains("inputs = (length, mass): expected mass, length"));
  CHECK_THROWS_WITH(gs::mc_statistics(gs::shaped_flight_model(flight, {"mass", "length"}),
                                      paper_inputs(), {}, 1, 1),
                    Contains("samples = 1"));
}

TEST_CASE("a tiny report: its numbers are the flights' and the estimators' own") {
  dyn::FlightScenario flight;
  const std::vector<gs::ReportShaper> shapers{{"none", "unshaped", {}},
                                              {"two", "two impulses", {{0.0, 0.9}, {0.5, 0.5}}}};
  const auto o = tiny_options();
  const gs::ReportData d = gs::build_report_data(flight, paper_inputs(), {}, shapers, {}, o);
  REQUIRE(d.ok());
  // Nominal flights: one per shaper, traced, the ranges as simulate_flight's.
  REQUIRE(d.nominal.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    dyn::FlightScenario f = flight.with_shaper(shapers[i].shaper);
    f.options.trace_interval = o.trace_interval;
    const auto r = dyn::simulate_flight(f.plant, f.controller, f.reference(), f.options);
    CHECK(d.nominal[i].range_alpha_deg == r.range_alpha_deg);
    CHECK(d.nominal[i].trace.size() == r.trace.size());
  }
  // The grid: 2 x 2 flights per shaper at the corners, length outer, mass inner.
  REQUIRE(d.grid.rows.size() == 2);
  const Eigen::MatrixXd& g = d.grid.rows[1];
  REQUIRE(g.rows() == 4);
  CHECK(g(1, 0) == 1.0);  // mass hi, length lo
  CHECK(g(1, 1) == 0.2);
  const auto model = gs::shaped_flight_model(flight, {"mass", "length"});
  const Eigen::VectorXd y = model(shapers[1].shaper, Eigen::Vector2d(1.0, 0.2));
  CHECK(g(1, 2) == y(0));
  CHECK(d.grid.min[1][0] <= d.grid.mean[1][0]);
  CHECK(d.grid.mean[1][0] <= d.grid.max[1][0]);
  CHECK(d.grid.overall_max[0] >= d.grid.max[1][0]);
  // Statistics: MC with the common seed, exactly mc_statistics'; PCE on the 2 x 2 grid.
  REQUIRE(d.statistics.size() == 2);
  const gs::Estimate mc = gs::mc_statistics(model, paper_inputs(), shapers[1].shaper, 2,
                                            static_cast<std::uint64_t>(o.mc_seed));
  REQUIRE(mc.ok());
  CHECK(d.statistics[1].mc.outputs[0].mean == mc.outputs[0].mean);
  CHECK(d.statistics[1].mc.flights == 8);
  CHECK(d.statistics[1].pce.flights == 4);
  CHECK(d.statistics[1].mc_note == "N = 2, seed 20251214");
  CHECK(d.statistics[1].pce_note == "2x2 Gauss grid");
  // Two inputs: the heat maps are over (mass, length), nothing chosen.
  CHECK(d.grid.axes == std::array<std::size_t, 2>{0, 1});
  CHECK(d.grid.x.hi == 1.0);
  CHECK(d.grid.y.hi == 1.8);
  CHECK(d.grid.influence.empty());
  CHECK(d.choices.empty());
  CHECK(d.sensitivity.length.lo == 0.2);
  // Sensitivity curves: 500 frequencies, one curve per shaper; unshaped is 100 % everywhere.
  REQUIRE(d.sensitivity.vibration.size() == 2);
  REQUIRE(d.sensitivity.frequency_hz.size() == 500);
  CHECK_NEAR(d.sensitivity.vibration[0][123], 100.0, 1e3 * kEps);
  CHECK(d.sensitivity.pendulum_lo_hz < d.sensitivity.pendulum_hi_hz);
  // Identification: a spectrum up to 3 Hz.
  REQUIRE_FALSE(d.identification.spectrum.empty());
  CHECK(d.identification.spectrum.back()[0] <= 3.0);
}

TEST_CASE("given statistics are used as given, with their notes") {
  dyn::FlightScenario flight;
  const std::vector<gs::ReportShaper> shapers{{"none", "unshaped", {}}};
  gs::Estimate fake;
  fake.flights = 7;
  fake.outputs.resize(2);
  fake.outputs[0].mean = 42.0;
  const std::vector<gs::GivenStatistics> given{{fake, fake, "from a design", "its PCE"}};
  const gs::ReportData d =
      gs::build_report_data(flight, paper_inputs(), {}, shapers, given, tiny_options());
  REQUIRE(d.ok());
  CHECK(d.statistics[0].mc.outputs[0].mean == 42.0);
  CHECK(d.statistics[0].pce.flights == 7);
  CHECK(d.statistics[0].mc_note == "from a design");
  CHECK(d.statistics[0].pce_note == "its PCE");
}

TEST_CASE("report data over three inputs: the axes by Shapley effect, the third held") {
  dyn::FlightScenario flight;
  // plant.uav_mass defaults to 3 kg, outside [1, 2]: held at the mean, 1.5.
  const uq::JointDistribution three(
      {"mass", "length", "plant.uav_mass"},
      {uq::Distribution::uniform(0.2, 1.0), uq::Distribution::uniform(0.2, 1.8),
       uq::Distribution::uniform(1.0, 2.0)});
  const std::vector<gs::ReportShaper> shapers{{"none", "unshaped", {}}};
  auto o = tiny_options();
  o.pce_nodes = 8;  // 8^3 = 512 flights > 500: Sobol' regression, 150 flights
  const gs::ReportData d = gs::build_report_data(flight, three, {}, shapers, {}, o);
  REQUIRE(d.ok());
  CHECK(d.statistics[0].pce.flights == 150);
  CHECK(d.statistics[0].pce_note == "Sobol' regression, 150 flights");
  REQUIRE(d.choices.size() == 1);
  CHECK_THAT(d.choices[0], Contains("150 flights") && Contains("8x8x8"));
  CHECK(d.statistics[0].mc.flights == 2 * 8);  // N 2^d
  // Per output, the PCE's Shapley effects share out its variance.
  for (const auto& out : d.statistics[0].pce.outputs) {
    REQUIRE(out.shapley.size() == 3);
    CHECK(std::abs(out.shapley[0] + out.shapley[1] + out.shapley[2] - 1.0) <= 1e-12);
  }
  // Held values: the scenario's where inside the support, else the mean.
  const auto& g = d.grid;
  REQUIRE(g.nominal.size() == 3);
  CHECK(g.nominal[0] == flight.plant.payload_mass);
  CHECK(g.nominal_from_scenario[0]);
  CHECK(g.nominal[2] == 1.5);
  CHECK_FALSE(g.nominal_from_scenario[2]);
  // The axes: the two largest summed Shapley effects, in input order.
  REQUIRE(g.influence.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& pce = d.statistics[0].pce.outputs;
    CHECK(g.influence[i] == pce[0].shapley[i] + pce[1].shapley[i]);
  }
  CHECK(g.axes[0] < g.axes[1]);
  const std::size_t held = 3 - g.axes[0] - g.axes[1];
  REQUIRE(held < 3);
  CHECK(g.influence[g.axes[0]] >= g.influence[held]);
  CHECK(g.influence[g.axes[1]] >= g.influence[held]);
  CHECK_THAT(g.choice, Contains(three.names()[g.axes[0]] + " and " + three.names()[g.axes[1]]));
  // A grid point is the flight at (x, y) with the third input at its held value.
  const Eigen::MatrixXd& rows = g.rows[0];
  REQUIRE(rows.rows() == 4);
  Eigen::Vector3d x(g.nominal[0], g.nominal[1], g.nominal[2]);
  x[static_cast<Eigen::Index>(g.axes[0])] = rows(3, 0);
  x[static_cast<Eigen::Index>(g.axes[1])] = rows(3, 1);
  CHECK(rows(3, 0) == g.x.hi);
  CHECK(rows(3, 1) == g.y.hi);
  const auto model = gs::shaped_flight_model(flight, three.names());
  const Eigen::VectorXd y = model({}, x);
  CHECK(rows(3, 2) == y(0));
  CHECK(rows(3, 3) == y(1));
}
