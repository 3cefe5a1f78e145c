#include "shaping/design/report_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "shaping/analysis.hpp"
#include "shaping/design/flight_model.hpp"
#include "shaping/design/pipeline.hpp"
#include "uq/batch.hpp"
#include "uq/sensitivity.hpp"

namespace gsashape::design {
namespace {

// The sensitivity curves' band: the swing modes and twice the notches.
constexpr int kCurvePoints = 500;
constexpr double kCurveFmin = 0.05, kCurveFmax = 2.0;  // [Hz]
constexpr double kSpectrumFmax = 3.0;                  // [Hz] shown of the spectrum
constexpr double kIdentificationTrace = 0.01;          // [s] sampling of the identification flight

// Three significant digits, for the sentences of ReportData::choices.
std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Binds a stage name to the report's progress (or to nothing).
uq::BatchOptions batch_for(const ReportProgress& progress, const std::string& stage,
                           unsigned threads) {
  uq::BatchOptions b;
  b.threads = threads;
  if (progress) {
    b.progress = [&progress, stage](std::size_t done, std::size_t total) {
      progress(stage, done, total);
    };
  }
  return b;
}

void identify(const dynamics::FlightScenario& flight, ReportData& data) {
  dynamics::FlightScenario nominal = flight;
  nominal.shaper = {};
  nominal.options.trace_interval = kIdentificationTrace;
  const auto id = shaping::identify_flight(nominal.plant, nominal.controller, nominal.reference(),
                                           nominal.options);
  if (id.flight.status != dynamics::IntegrationStatus::kSuccess) {
    data.message = "identification flight: " + id.flight.message;
    return;
  }
  auto& out = data.identification;
  const auto segment = shaping::trace_segment(id.flight.trace, id.used);
  out.t_start = segment.t_start;
  out.t_end = segment.t_end;
  out.modes = id.modes;
  const auto spec_a = shaping::amplitude_spectrum(segment.alpha_deg, segment.dt);
  const auto spec_b = shaping::amplitude_spectrum(segment.beta_deg, segment.dt);
  for (std::size_t i = 0; i < spec_a.frequency_hz.size() && spec_a.frequency_hz[i] <= kSpectrumFmax;
       ++i) {
    out.spectrum.push_back({spec_a.frequency_hz[i], spec_a.amplitude[i], spec_b.amplitude[i]});
  }
}

SensitivityCurves sensitivity(const std::vector<ReportShaper>& shapers,
                              const std::vector<shaping::Mode>& modes, const Bounds& length,
                              double gravity) {
  SensitivityCurves c;
  c.length = length;
  c.damping_ratio = modes.empty() ? 0.0 : modes.front().damping_ratio;
  c.pendulum_lo_hz = std::sqrt(gravity / length.hi) / (2.0 * std::numbers::pi);
  c.pendulum_hi_hz = std::sqrt(gravity / length.lo) / (2.0 * std::numbers::pi);
  for (int p = 0; p < kCurvePoints; ++p) {
    c.frequency_hz.push_back(kCurveFmin + (kCurveFmax - kCurveFmin) * p / (kCurvePoints - 1));
  }
  for (const auto& s : shapers) {
    const auto curve =
        shaping::sensitivity_curve(s.shaper, kCurveFmin, kCurveFmax, kCurvePoints, c.damping_ratio);
    std::vector<double> v;
    for (const auto& point : curve) v.push_back(point.vibration);
    c.vibration.push_back(std::move(v));
  }
  return c;
}

void fly_nominal(const dynamics::FlightScenario& flight, const std::vector<ReportShaper>& shapers,
                 double trace_interval, const ReportProgress& progress, ReportData& data) {
  for (std::size_t i = 0; i < shapers.size(); ++i) {
    dynamics::FlightScenario f = flight;
    f.shaper = shapers[i].shaper;
    f.options.trace_interval = trace_interval;
    auto r = dynamics::simulate_flight(f.plant, f.controller, f.reference(), f.options);
    if (r.status != dynamics::IntegrationStatus::kSuccess) {
      data.message = "nominal flight (" + shapers[i].label + "): " + r.message;
      return;
    }
    data.nominal.push_back(std::move(r));
    if (progress) progress("nominal flights", i + 1, shapers.size());
  }
}

// The held values of every input, and the heat maps' axes: for two inputs
// (mass, length) as always; else the two inputs that explain most of the
// variance of the first shaper (the unshaped one in `gsashape report`) by its
// PCE, whose Shapley effects are exact for the surrogate and sum to one, so
// they compare across inputs without the Monte Carlo noise.
void choose_axes(const dynamics::FlightScenario& flight, const uq::JointDistribution& inputs,
                 const std::vector<ReportShaper>& shapers, ReportData& data) {
  GridFlights& g = data.grid;
  const std::size_t d = inputs.dimension();
  const auto& names = inputs.names();
  dynamics::FlightScenario scenario = flight;
  for (std::size_t i = 0; i < d; ++i) {
    const uq::Distribution& m = inputs.marginal(i);
    const double v = dynamics::scenario_parameter(scenario, names[i]);
    const bool inside = std::isfinite(v) && v >= m.lower() && v <= m.upper();
    g.nominal.push_back(inside ? v : m.mean());
    g.nominal_from_scenario.push_back(inside);
  }
  if (d == 2) {
    g.axes = {0, 1};
    g.choice = names[0] + " and " + names[1] + ": the only two inputs.";
  } else {
    const Estimate& pce = data.statistics.front().pce;
    g.influence.assign(d, 0.0);
    for (const auto& o : pce.outputs) {
      for (std::size_t i = 0; i < d && i < o.shapley.size(); ++i) g.influence[i] += o.shapley[i];
    }
    // NaN (no variance) ranks last; ties keep the input order.
    auto key = [&g](std::size_t i) {
      return std::isnan(g.influence[i]) ? -std::numeric_limits<double>::infinity() : g.influence[i];
    };
    std::vector<std::size_t> order(d);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&key](std::size_t a, std::size_t b) { return key(a) > key(b); });
    g.axes = {std::min(order[0], order[1]), std::max(order[0], order[1])};
    const std::size_t third = order[2];
    g.choice = names[g.axes[0]] + " and " + names[g.axes[1]] +
               ": the two largest Shapley effects by the PCE of the first shaper, " +
               shapers.front().label + ", summed over R_α and R_β (" +
               short_number(g.influence[g.axes[0]]) + " and " +
               short_number(g.influence[g.axes[1]]) + "; next: " + names[third] + ", " +
               short_number(g.influence[third]) + "); the other input" +
               (d == 3 ? " is" : "s are") + " held at nominal.";
  }
  g.x = plot_bounds(inputs.marginal(g.axes[0]));
  g.y = plot_bounds(inputs.marginal(g.axes[1]));
}

void fly_grid(const ShapedModel& model, const std::vector<ReportShaper>& shapers, long n,
              unsigned threads, const ReportProgress& progress, ReportData& data) {
  GridFlights& g = data.grid;
  g.n = n;
  const std::size_t ns = shapers.size(), per = static_cast<std::size_t>(n * n);
  const auto d = static_cast<Eigen::Index>(g.nominal.size());
  const auto cx = static_cast<Eigen::Index>(1 + g.axes[0]);
  const auto cy = static_cast<Eigen::Index>(1 + g.axes[1]);
  // Columns: the shaper's index, then every input (the held ones at nominal).
  Eigen::MatrixXd points(static_cast<Eigen::Index>(ns * per), 1 + d);
  for (std::size_t i = 0; i < ns; ++i) {
    for (long a = 0; a < n; ++a) {    // y, outer (one scan line per y)
      for (long b = 0; b < n; ++b) {  // x, inner
        const auto row = static_cast<Eigen::Index>(i * per + a * n + b);
        points(row, 0) = static_cast<double>(i);
        for (Eigen::Index k = 0; k < d; ++k) points(row, 1 + k) = g.nominal[k];
        points(row, cx) = g.x.lo + (g.x.hi - g.x.lo) * b / (n - 1);
        points(row, cy) = g.y.lo + (g.y.hi - g.y.lo) * a / (n - 1);
      }
    }
  }
  const uq::Model grid_model = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const Eigen::VectorXd values = x.tail(d);
    return model(shapers[static_cast<std::size_t>(x[0])].shaper, values);
  };
  const uq::BatchResult r =
      uq::evaluate_batch(grid_model, points, batch_for(progress, "heat-map flights", threads));
  if (!r.ok()) {
    data.message = "heat-map flight " + std::to_string(r.failures.front().index) + ": " +
                   r.failures.front().message;
    return;
  }
  g.overall_max = {0.0, 0.0};
  g.overall_min = {1e300, 1e300};
  for (Eigen::Index k = 0; k < r.outputs.rows(); ++k) {
    for (int o = 0; o < 2; ++o) {
      g.overall_max[o] = std::max(g.overall_max[o], r.outputs(k, o));
      g.overall_min[o] = std::min(g.overall_min[o], r.outputs(k, o));
    }
  }
  for (std::size_t i = 0; i < ns; ++i) {
    Eigen::MatrixXd rows(static_cast<Eigen::Index>(per), 4);
    std::array<double, 2> lo{1e300, 1e300}, hi{0, 0}, sum{0, 0};
    for (std::size_t k = 0; k < per; ++k) {
      const auto at = static_cast<Eigen::Index>(i * per + k);
      const auto row = static_cast<Eigen::Index>(k);
      rows.row(row) << points(at, cx), points(at, cy), r.outputs(at, 0), r.outputs(at, 1);
      for (int o = 0; o < 2; ++o) {
        lo[o] = std::min(lo[o], r.outputs(at, o));
        hi[o] = std::max(hi[o], r.outputs(at, o));
        sum[o] += r.outputs(at, o);
      }
    }
    g.rows.push_back(std::move(rows));
    g.min.push_back(lo);
    g.max.push_back(hi);
    g.mean.push_back({sum[0] / per, sum[1] / per});
  }
}

void estimate_all(const ShapedModel& model, const uq::JointDistribution& inputs,
                  const std::vector<ReportShaper>& shapers,
                  const std::vector<GivenStatistics>& given, const ReportDataOptions& opt,
                  const ReportProgress& progress, ReportData& data) {
  const std::size_t ns = shapers.size();
  data.statistics.resize(ns);
  std::vector<std::size_t> need_pce;
  for (std::size_t i = 0; i < ns; ++i) {
    ShaperStatistics& s = data.statistics[i];
    const GivenStatistics* g = given.empty() ? nullptr : &given[i];
    if (g && g->pce) {
      s.pce = *g->pce;
      s.pce_note = g->pce_note;
      s.pce_name = g->pce_name;
    } else {
      need_pce.push_back(i);
    }
    if (g && g->mc) {
      s.mc = *g->mc;
      s.mc_note = g->mc_note;
      s.mc_name = g->mc_name;
      continue;
    }
    s.mc = mc_statistics(model, inputs, shapers[i].shaper, static_cast<std::size_t>(opt.mc_samples),
                         static_cast<std::uint64_t>(opt.mc_seed),
                         batch_for(progress, "Monte Carlo " + shapers[i].label, opt.threads));
    if (!s.mc.ok()) {
      data.message = "Monte Carlo (" + shapers[i].label + "): " +
                     (!s.mc.failures.empty() ? s.mc.failures.front().message : s.mc.message);
      return;
    }
    s.mc_note = "N = " + std::to_string(opt.mc_samples) + ", seed " + std::to_string(opt.mc_seed);
  }
  if (need_pce.empty()) return;
  PceEstimatorOptions po;
  po.nodes = static_cast<unsigned>(opt.pce_nodes);
  const std::size_t d = inputs.dimension();
  const double grid_flights = std::pow(static_cast<double>(opt.pce_nodes), static_cast<double>(d));
  std::string grid_text = std::to_string(opt.pce_nodes);
  for (std::size_t k = 1; k < d; ++k) grid_text += "x" + std::to_string(opt.pce_nodes);
  std::string note = grid_text + " Gauss grid";
  // The tensor grid grows as nodes^d: past the design's limit, a Sobol'
  // regression design of the design's size (pipeline.cpp, make_estimator).
  // Two inputs keep their grid whatever its size (up to 64^2, as always asked for).
  if (d > 2 && grid_flights > kMaxTensorFlights) {
    po.nodes = 0;
    po.samples = EstimatorSettings{}.regression_runs_per_input * d;
    note = "Sobol' regression, " + std::to_string(po.samples) + " flights";
    data.choices.push_back("PCE by regression on a Sobol' design of " + std::to_string(po.samples) +
                           " flights per shaper (the " + grid_text + " Gauss grid has " +
                           short_number(grid_flights) + " flights, over the limit of " +
                           short_number(kMaxTensorFlights) + ")");
  }
  po.batch = batch_for(progress, "PCE flights", opt.threads);
  const PceEstimator est(model, inputs, po);
  std::vector<dynamics::Shaper> list;
  for (std::size_t i : need_pce) list.push_back(shapers[i].shaper);
  const auto estimates = est.estimate_many(list);
  for (std::size_t k = 0; k < need_pce.size(); ++k) {
    ShaperStatistics& s = data.statistics[need_pce[k]];
    s.pce = estimates[k];
    if (!s.pce.ok()) {
      data.message = "PCE (" + shapers[need_pce[k]].label + "): " + s.pce.message;
      return;
    }
    s.pce_note = note;
  }
}

}  // namespace

void ReportDataOptions::validate() const {
  const std::pair<const char*, long> counts[] = {
      {"grid", grid}, {"mc_samples", mc_samples}, {"pce_nodes", pce_nodes}};
  for (const auto& [name, value] : counts) {
    if (value < 2) {
      throw std::invalid_argument(std::string(name) + " = " + std::to_string(value) +
                                  ": expected >= 2");
    }
  }
  if (mc_seed < 0) {
    throw std::invalid_argument("mc_seed = " + std::to_string(mc_seed) + ": expected >= 0");
  }
  if (!(trace_interval > 0.0)) {
    throw std::invalid_argument("trace_interval = " + std::to_string(trace_interval) +
                                ": expected > 0 [s]");
  }
}

Bounds plot_bounds(const uq::Distribution& d) {
  const double lo = std::isfinite(d.lower()) ? d.lower() : d.quantile(0.005);
  const double hi = std::isfinite(d.upper()) ? d.upper() : d.quantile(0.995);
  return {lo, hi};
}

Estimate mc_statistics(const ShapedModel& model, const uq::JointDistribution& inputs,
                       const dynamics::Shaper& shaper, std::size_t samples, std::uint64_t seed,
                       uq::BatchOptions batch) {
  if (samples < 2) {
    throw std::invalid_argument("samples = " + std::to_string(samples) + ": expected >= 2");
  }
  uq::SensitivityOptions so;
  so.samples = samples;
  so.seed = seed;
  so.shapley = true;
  so.batch = std::move(batch);
  const McEstimator est(model, inputs, so);
  return est.estimate(shaper);
}

ReportData build_report_data(const dynamics::FlightScenario& flight,
                             const uq::JointDistribution& inputs,
                             const std::vector<shaping::Mode>& modes,
                             const std::vector<ReportShaper>& shapers,
                             const std::vector<GivenStatistics>& given,
                             const ReportDataOptions& options, const ReportProgress& progress) {
  options.validate();
  if (shapers.empty()) throw std::invalid_argument("shapers: none: expected at least one");
  if (!given.empty() && given.size() != shapers.size()) {
    throw std::invalid_argument("given = [" + std::to_string(given.size()) +
                                " statistics]: expected none or one per shaper (" +
                                std::to_string(shapers.size()) + ")");
  }
  const auto& names = inputs.names();
  if (names.size() < 2 || dynamics::canonical_parameter(names[0]) != "mass" ||
      dynamics::canonical_parameter(names[1]) != "length") {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("inputs = (" + list +
                                "): expected mass, length, then any other parameters");
  }
  ReportData data;
  identify(flight, data);
  if (!data.ok()) return data;
  // The pendulum band needs the cable lengths, always input 1.
  data.sensitivity =
      sensitivity(shapers, modes, plot_bounds(inputs.marginal(1)), flight.plant.gravity);
  fly_nominal(flight, shapers, options.trace_interval, progress, data);
  if (!data.ok()) return data;
  const ShapedModel model = shaped_flight_model(flight, names);
  // Statistics first: for more than two inputs they choose the heat maps' axes.
  estimate_all(model, inputs, shapers, given, options, progress, data);
  if (!data.ok()) return data;
  choose_axes(flight, inputs, shapers, data);
  fly_grid(model, shapers, options.grid, options.threads, progress, data);
  return data;
}

}  // namespace gsashape::design
