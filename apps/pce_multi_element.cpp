#include "apps/pce_multi_element.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <iomanip>
#include <ostream>

#include <nlohmann/json.hpp>

#include "apps/design_run.hpp"
#include "apps/format.hpp"
#include "shaping/design/estimator.hpp"
#include "shaping/design/flight_model.hpp"

namespace gsashape::app {

int run_multi_element_pce(const Context& ctx, const MultiElementRequest& r) {
  if (r.max_flights < 8) {
    throw UsageError("--max-flights = " + std::to_string(r.max_flights) +
                     ": expected >= 8 flights for the adaptive multi-element PCE");
  }
  if (!(r.tolerance > 0.0)) {
    throw UsageError("--tolerance = " + fmt(r.tolerance) +
                     ": expected a relative mean-square error > 0");
  }
  surrogate::AdaptiveMultiElementOptions mo;
  mo.max_flights = static_cast<std::size_t>(r.max_flights);
  mo.tolerance = r.tolerance;
  mo.degree = r.degree;
  try {
    mo.validate(surrogate::families_of(r.inputs));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  uq::BatchOptions batch;
  batch.threads = r.threads;
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<design::MultiElementEstimator> me;
  try {
    me = std::make_unique<design::MultiElementEstimator>(
        design::shaped_flight_model(r.flight, r.inputs.names()), r.inputs,
        r.flight.shaper.value_or(dynamics::Shaper()), mo, batch);
  } catch (const std::runtime_error& e) {
    throw ComputationError(e.what());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const design::Estimate& e = me->adapted_estimate();
  nlohmann::json elements = nlohmann::json::array();
  for (const auto& rec : me->element_records()) {
    nlohmann::json b = nlohmann::json::object();
    for (std::size_t i = 0; i < r.inputs.dimension(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      b[r.inputs.names()[i]] = {rec.physical_lower(k), rec.physical_upper(k)};
    }
    elements.push_back({{"bounds", b},
                        {"probability", rec.probability},
                        {"flights", rec.nodes},
                        {"degree", rec.degree},
                        {"terms", rec.terms},
                        {"depth", rec.depth},
                        {"error_indicator", rec.error}});
  }
  if (ctx.json) {
    nlohmann::json j{{"flights", me->adaptation_flights()},
                     {"estimator", "pce"},
                     {"method", "multi-element"},
                     {"adaptation", {{"status", surrogate::to_string(me->adaptation_stop())},
                                     {"message", me->adaptation_status()},
                                     {"max_flights", r.max_flights},
                                     {"tolerance", r.tolerance}}},
                     {"ci_method", "surrogate error band: +- sqrt(error_estimate * variance)"},
                     {"wall_time_s", wall},
                     {"inputs", nlohmann::json::object()},
                     {"elements", elements},
                     {"outputs", estimate_json(e, r.inputs.names())}};
    for (std::size_t i = 0; i < r.inputs.dimension(); ++i) {
      j["inputs"][r.inputs.names()[i]] = r.inputs.marginal(i).describe();
    }
    ctx.out << j.dump(2) << "\n";
    return kExitSuccess;
  }
  auto& o = ctx.out;
  o << "adaptive multi-element PCE: " << me->adaptation_flights() << " flights, "
    << me->elements() << " elements, " << std::fixed << std::setprecision(1) << wall << " s\n"
    << "stop: " << me->adaptation_status() << "\n\nelements:\n";
  o << std::setprecision(4);
  for (const auto& rec : me->element_records()) {
    o << " ";
    for (std::size_t i = 0; i < r.inputs.dimension(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      o << " " << r.inputs.names()[i] << " [" << rec.physical_lower(k) << ", "
        << rec.physical_upper(k) << "]";
    }
    o << "  flights " << rec.nodes << ", degree " << rec.degree << ", error "
      << std::setprecision(2) << std::scientific << rec.error << std::fixed
      << std::setprecision(4) << "\n";
  }
  o << "\n";
  const auto& names = design::flight_outputs();
  for (std::size_t k = 0; k < e.outputs.size(); ++k) {
    const auto& s = e.outputs[k];
    o << names[k] << ": mean " << s.mean << " +- " << uq::half_width(s.mean_ci) << ", std "
      << s.std << ", Shapley";
    for (std::size_t i = 0; i < s.shapley.size(); ++i) {
      o << " " << r.inputs.names()[i] << " " << s.shapley[i];
    }
    o << "\n";
  }
  o.unsetf(std::ios::fixed);
  o << "\nbands: the surrogate's estimated error, not a sampling CI.\n";
  return kExitSuccess;
}

int run_split_pce(const Context& ctx, const SplitRequest& r) {
  const auto& names = r.inputs.names();
  const auto cut = std::find(names.begin(), names.end(), r.split_input);
  if (cut == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("--split-input = " + r.split_input +
                     ": expected one of the uncertain inputs (" + known + ")");
  }
  surrogate::SplitRegressionOptions so;
  so.split_input = static_cast<std::size_t>(cut - names.begin());
  so.breaks = r.breaks;
  const std::size_t elements = r.breaks.size() + 1;
  const long samples =
      r.samples > 0 ? r.samples : std::max<long>(100, 50 * static_cast<long>(r.inputs.dimension()));
  try {
    so.design = uq::parse_design_kind(r.design);
  } catch (const std::invalid_argument&) {
    throw UsageError("--design = \"" + r.design + "\": expected one of mc, lhs, sobol");
  }
  const bool lhs = so.design == uq::DesignKind::kLatinHypercube;
  std::string allocation = r.allocate.empty() ? (lhs ? "equal" : "error") : r.allocate;
  if (allocation != "equal" && allocation != "error") {
    throw UsageError("--allocate = \"" + allocation + "\": expected equal or error");
  }
  if (allocation == "error" && lhs) {
    throw UsageError("--allocate = error: expected --design sobol or mc (a larger Latin "
                     "hypercube does not start with the smaller one's points)");
  }
  // With "error" the first stage has half the flights (design::fit_split_pce).
  const auto total = static_cast<std::size_t>(samples);
  const std::size_t first = allocation == "error" ? total / 2 : total;
  so.runs = design::share_equally(first, elements);  // as fit_split_pce will; checked here
  so.seed = static_cast<std::uint64_t>(r.seed);
  if (r.max_degree < 1 || r.max_degree > 30) {
    throw UsageError("--degree = " + std::to_string(r.max_degree) +
                     ": expected 1 .. 30 (the largest degree each element may choose)");
  }
  so.fit.max_degree = static_cast<unsigned>(r.max_degree);
  try {
    so.validate(r.inputs);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind("breaks", 0) == 0) throw UsageError("--split: " + what);
    // "split_input = NAME: expected ...": the flag's name in place of the field's.
    if (what.rfind("split_input", 0) == 0) throw UsageError("--split-input" + what.substr(11));
    if (what.rfind("runs", 0) == 0) throw UsageError("--samples = " + std::to_string(samples) + ": " + what);
    throw UsageError(what);
  }
  uq::BatchOptions batch;
  batch.threads = r.threads;
  const auto t0 = std::chrono::steady_clock::now();
  const design::ShapedModel model = design::shaped_flight_model(r.flight, names);
  const dynamics::Shaper shaper = r.flight.shaper.value_or(dynamics::Shaper());
  auto fly = [&](const Eigen::MatrixXd& x) {
    const uq::Model flat = [&](const Eigen::Ref<const Eigen::VectorXd>& xi) { return model(shaper, xi); };
    const uq::BatchResult b = uq::evaluate_batch(flat, x, batch);
    if (!b.ok()) {
      throw ComputationError("pce --split: " + std::to_string(b.failures.size()) + " of " +
                             std::to_string(x.rows()) + " flights failed; first: " +
                             b.failures.front().message);
    }
    return b.outputs;
  };
  design::SplitPceFit fit;
  try {
    fit = design::fit_split_pce(model, r.inputs, so, first, total, fly, batch);
  } catch (const ComputationError&) {
    throw;  // a flight failed: said by `fly`
  } catch (const std::runtime_error& ex) {
    throw ComputationError(std::string("pce --split: ") + ex.what());
  }
  const design::Estimate& e = fit.estimate;
  so = fit.options;
  const std::vector<std::size_t>& first_runs = fit.first_stage_runs;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (ctx.json) {
    nlohmann::json j{{"flights", e.flights},
                     {"estimator", "pce"},
                     {"method", "multi-element"},
                     {"split", {{"input", r.split_input},
                                {"breaks", r.breaks},
                                {"runs_per_element", so.runs},
                                {"allocation", allocation},
                                {"first_stage_runs", first_runs},
                                {"design", r.design},
                                {"seed", r.seed},
                                {"fit", "lars, degree 1.." + std::to_string(r.max_degree) +
                                            " by corrected leave-one-out, per element"}}},
                     {"ci_method", "surrogate error band: +- sqrt(error_estimate * variance)"},
                     {"wall_time_s", wall},
                     {"inputs", nlohmann::json::object()},
                     {"outputs", estimate_json(e, names)}};
    for (std::size_t i = 0; i < r.inputs.dimension(); ++i) {
      j["inputs"][names[i]] = r.inputs.marginal(i).describe();
    }
    ctx.out << j.dump(2) << "\n";
    return kExitSuccess;
  }
  auto& o = ctx.out;
  o << "multi-element PCE split in " << r.split_input << " at";
  for (double b : r.breaks) o << " " << b;
  o << (r.split_input == "length" ? " m: " : ": ") << e.flights << " flights (" << elements << " elements, " << r.design
    << " design each, lars, runs shared by " << allocation << "), " << std::fixed << std::setprecision(1) << wall << " s\n\n"
    << std::setprecision(4);
  const auto& outputs = design::flight_outputs();
  for (std::size_t k = 0; k < e.outputs.size(); ++k) {
    const auto& s = e.outputs[k];
    o << outputs[k] << ": mean " << s.mean << " +- " << uq::half_width(s.mean_ci) << ", std "
      << s.std << ", LOO " << std::scientific << std::setprecision(2) << s.loo_error
      << std::fixed << std::setprecision(4) << ", Shapley";
    for (std::size_t i = 0; i < s.shapley.size(); ++i) o << " " << names[i] << " " << s.shapley[i];
    o << "\n";
  }
  o.unsetf(std::ios::fixed);
  o << "\nbands: the surrogate's estimated error, not a sampling CI.\n";
  return kExitSuccess;
}

}  // namespace gsashape::app
