#include "shaping/design/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "surrogate/multi_element.hpp"
#include "surrogate/quadrature.hpp"
#include "uq/design.hpp"

namespace gsashape::design {

std::vector<Estimate> Estimator::estimate_many(const std::vector<dynamics::Shaper>& shapers) const {
  std::vector<Estimate> out;
  out.reserve(shapers.size());
  for (const auto& s : shapers) out.push_back(estimate(s));
  return out;
}

void PceEstimatorOptions::validate() const {
  if (nodes == 1) {
    throw std::invalid_argument("pce.nodes = 1: expected 0 (regression) or >= 2 Gauss points");
  }
  if (nodes == 0 && samples < 4) {
    throw std::invalid_argument("pce.samples = " + std::to_string(samples) +
                                ": expected >= 4 regression runs when pce.nodes = 0");
  }
  if (nodes > 0 && degree > nodes - 1) {
    throw std::invalid_argument("pce.degree = " + std::to_string(degree) +
                                ": expected <= nodes - 1 = " + std::to_string(nodes - 1) +
                                " (projection is exact only up to that degree)");
  }
  for (double p : quantiles) {
    if (!(p > 0.0 && p < 1.0)) {
      throw std::invalid_argument("quantile p = " + std::to_string(p) + ": expected 0 < p < 1");
    }
  }
  if (!quantiles.empty() && quantile_samples < 100) {
    throw std::invalid_argument("pce.quantile_samples = " + std::to_string(quantile_samples) +
                                ": expected >= 100");
  }
}

namespace {

std::vector<double> to_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// Runs every (shaper, design point) flight in one batch: rows are
// shaper-major, so shaper s owns rows [s n, (s + 1) n).
uq::BatchResult fly_all(const ShapedModel& model, const std::vector<dynamics::Shaper>& shapers,
                        const Eigen::MatrixXd& points, const uq::BatchOptions& batch) {
  const Eigen::Index n = points.rows(), d = points.cols();
  Eigen::MatrixXd stacked(n * static_cast<Eigen::Index>(shapers.size()), d + 1);
  for (std::size_t s = 0; s < shapers.size(); ++s) {
    const Eigen::Index r0 = static_cast<Eigen::Index>(s) * n;
    stacked.block(r0, 0, n, 1).setConstant(static_cast<double>(s));
    stacked.block(r0, 1, n, d) = points;
  }
  const uq::Model flat = [&model, &shapers](const Eigen::Ref<const Eigen::VectorXd>& row) {
    const auto s = static_cast<std::size_t>(row(0));
    return model(shapers[s], row.tail(row.size() - 1));
  };
  uq::BatchOptions options = batch;
  options.cache = nullptr;  // the shaper is not part of the cache key
  return uq::evaluate_batch(flat, stacked, options);
}

}  // namespace

PceEstimator::PceEstimator(ShapedModel model, uq::JointDistribution inputs,
                           PceEstimatorOptions options)
    : NodeEstimator(std::move(model), std::move(inputs), options.batch),
      options_(std::move(options)) {
  options_.validate();
  const std::size_t dim = inputs_.dimension();
  const auto families = surrogate::families_of(inputs_);
  if (options_.nodes > 0) {
    const unsigned degree = options_.degree > 0 ? options_.degree : options_.nodes - 1;
    auto rule = surrogate::tensor_gauss_grid(families, std::vector<unsigned>(dim, options_.nodes));
    germ_ = rule.nodes;
    surrogate::PolynomialBasis basis(families, surrogate::MultiIndexSet::total_degree(dim, degree));
    fitter_ = std::make_shared<const surrogate::Fitter>(std::move(basis), std::move(rule));
  } else {
    const Eigen::MatrixXd unit = uq::sobol_design(options_.samples, dim, options_.seed);
    Eigen::MatrixXd x(unit.rows(), unit.cols());
    for (Eigen::Index i = 0; i < unit.rows(); ++i) x.row(i) = inputs_.from_unit(unit.row(i).transpose()).transpose();
    germ_ = inputs_.to_germ_rows(x);
    unsigned degree = options_.degree;
    if (degree == 0) {
      // The largest total degree with at least two runs per term.
      degree = 1;
      while (surrogate::MultiIndexSet::total_degree(dim, degree + 1).size() * 2 <= options_.samples) {
        ++degree;
      }
    }
    surrogate::PolynomialBasis basis(families, surrogate::MultiIndexSet::total_degree(dim, degree));
    fitter_ = std::make_shared<const surrogate::Fitter>(std::move(basis), germ_);
  }
  physical_ = inputs_.from_germ_rows(germ_);
  if (!options_.quantiles.empty()) {
    const Eigen::MatrixXd unit = uq::monte_carlo_design(options_.quantile_samples, dim, options_.seed);
    Eigen::MatrixXd x(unit.rows(), unit.cols());
    for (Eigen::Index i = 0; i < unit.rows(); ++i) x.row(i) = inputs_.from_unit(unit.row(i).transpose()).transpose();
    quantile_points_ = inputs_.to_germ_rows(x);
  }
}

Estimate PceEstimator::from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const {
  Estimate e;
  e.flights = static_cast<std::size_t>(outputs.rows());
  const auto fits = fitter_->fit(outputs);
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const auto& f = fits[k];
    if (!f.ok()) {
      e.message = "output " + std::to_string(k) + ": fit refused: " + f.report.message;
      e.outputs.clear();
      return e;
    }
    const auto& pce = *f.expansion;
    OutputStatistics s;
    s.mean = pce.mean();
    s.std = std::sqrt(std::max(0.0, pce.variance()));
    const double rel = std::isfinite(f.loo_error) ? std::sqrt(std::max(0.0, f.loo_error)) : 0.0;
    s.mean_ci = {s.mean - rel * s.std, s.mean + rel * s.std};
    s.std_ci = {std::max(0.0, s.std * (1.0 - rel)), s.std * (1.0 + rel)};
    s.sobol_first = to_std(pce.sobol_first());
    s.sobol_total = to_std(pce.sobol_total());
    s.shapley = to_std(pce.shapley());
    s.loo_error = f.loo_error;
    s.degree = pce.basis().indices().total_degree();
    s.terms = pce.basis().size();
    if (!options_.quantiles.empty()) {
      Eigen::VectorXd y = pce.evaluate_rows(quantile_points_);
      for (double p : options_.quantiles) {
        s.quantiles.emplace_back(p, uq::estimate_quantile(y, p).value);
      }
    }
    e.outputs.push_back(std::move(s));
  }
  return e;
}

SplitRegressionEstimator::SplitRegressionEstimator(ShapedModel model,
                                                   uq::JointDistribution inputs,
                                                   surrogate::SplitRegressionOptions options,
                                                   uq::BatchOptions batch)
    : NodeEstimator(std::move(model), std::move(inputs), batch), options_(std::move(options)) {
  regression_ = std::make_shared<const surrogate::SplitRegression>(inputs_, options_);
}

Estimate SplitRegressionEstimator::from_outputs(
    const Eigen::Ref<const Eigen::MatrixXd>& outputs) const {
  Estimate e;
  e.flights = static_cast<std::size_t>(outputs.rows());
  for (Eigen::Index k = 0; k < outputs.cols(); ++k) {
    std::optional<surrogate::SplitRegression::Result> r;
    try {
      r = regression_->fit(outputs.col(k));
    } catch (const std::invalid_argument& ex) {
      e.message = "output " + std::to_string(k) + ": " + ex.what();
      e.outputs.clear();
      return e;
    }
    const auto sens = r->expansion.sensitivity();
    OutputStatistics s;
    s.mean = sens.mean;
    s.std = std::sqrt(std::max(0.0, sens.variance));
    const double rel = std::isfinite(r->loo_error) ? std::sqrt(std::max(0.0, r->loo_error)) : 0.0;
    s.mean_ci = {s.mean - rel * s.std, s.mean + rel * s.std};
    s.std_ci = {std::max(0.0, s.std * (1.0 - rel)), s.std * (1.0 + rel)};
    s.sobol_first = to_std(sens.first);
    s.sobol_total = to_std(sens.total);
    s.shapley = to_std(sens.shapley);
    s.loo_error = r->loo_error;
    s.degree = *std::max_element(r->degrees.begin(), r->degrees.end());
    for (const auto& el : r->expansion.elements()) s.terms += el.basis().size();
    e.outputs.push_back(std::move(s));
  }
  return e;
}

std::vector<std::size_t> share_equally(std::size_t runs, std::size_t elements) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < elements; ++k) out.push_back(runs / elements + (k < runs % elements ? 1 : 0));
  return out;
}

SplitPceFit fit_split_pce(const ShapedModel& model, const uq::JointDistribution& inputs,
                          surrogate::SplitRegressionOptions options, std::size_t first_stage,
                          std::size_t total,
                          const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& fly,
                          uq::BatchOptions batch) {
  if (total < first_stage) {
    throw std::invalid_argument("total = " + std::to_string(total) +
                                ": expected >= first_stage = " + std::to_string(first_stage));
  }
  options.runs = share_equally(first_stage, options.breaks.size() + 1);
  SplitPceFit out;
  out.first_stage_runs = options.runs;
  auto est = std::make_unique<SplitRegressionEstimator>(model, inputs, options, batch);
  Eigen::MatrixXd y = fly(est->design());
  if (total > first_stage) {
    surrogate::Refinement more;
    try {
      more = surrogate::refine_by_error(inputs, est->regression(), y, total - first_stage, fly);
    } catch (const std::invalid_argument& ex) {
      throw std::runtime_error(std::string("first stage: ") + ex.what());
    }
    options.runs = more.options.runs;
    est = std::make_unique<SplitRegressionEstimator>(model, inputs, options, batch);
    y = std::move(more.values);
  }
  out.estimate = est->from_outputs(y);
  if (!out.estimate.ok()) throw std::runtime_error(out.estimate.message);
  out.options = std::move(options);
  return out;
}

NodeEstimator::NodeEstimator(ShapedModel model, uq::JointDistribution inputs,
                             uq::BatchOptions batch)
    : model_(std::move(model)), inputs_(std::move(inputs)), batch_(std::move(batch)) {}

NodeEstimator::Runs NodeEstimator::fly(const std::vector<dynamics::Shaper>& shapers) const {
  return fly(shapers, model_);
}

NodeEstimator::Runs NodeEstimator::fly(const std::vector<dynamics::Shaper>& shapers,
                                       const ShapedModel& model) const {
  const Eigen::MatrixXd& points = design();
  const auto batch = fly_all(model, shapers, points, batch_);
  const Eigen::Index n = points.rows();
  Runs runs;
  for (std::size_t s = 0; s < shapers.size(); ++s) {
    const Eigen::Index r0 = static_cast<Eigen::Index>(s) * n;
    std::vector<uq::SampleFailure> failed;
    for (const auto& f : batch.failures) {
      const auto idx = static_cast<Eigen::Index>(f.index);
      if (idx >= r0 && idx < r0 + n) failed.push_back({static_cast<std::size_t>(idx - r0), f.message});
    }
    runs.failures.push_back(failed.empty() ? std::string()
                                           : std::to_string(failed.size()) + " of " +
                                                 std::to_string(n) + " flights failed; first: " +
                                                 failed.front().message);
    runs.outputs.push_back(failed.empty() ? Eigen::MatrixXd(batch.outputs.middleRows(r0, n))
                                          : Eigen::MatrixXd());
    runs.failed.push_back(std::move(failed));
  }
  return runs;
}

std::vector<Estimate> NodeEstimator::estimate_many(
    const std::vector<dynamics::Shaper>& shapers) const {
  const Runs runs = fly(shapers);
  std::vector<Estimate> out;
  out.reserve(shapers.size());
  for (std::size_t s = 0; s < shapers.size(); ++s) {
    Estimate e;
    if (runs.failures[s].empty()) {
      e = from_outputs(runs.outputs[s]);
    } else {
      e.flights = static_cast<std::size_t>(design().rows());
      e.failures = runs.failed[s];
      e.message = runs.failures[s];
    }
    out.push_back(std::move(e));
  }
  return out;
}

Estimate NodeEstimator::estimate(const dynamics::Shaper& shaper) const {
  return estimate_many({shaper}).front();
}

void QuadratureOptions::validate() const {
  if (panels < 1) throw std::invalid_argument("quadrature.panels = 0: expected >= 1");
  if (points < 1) throw std::invalid_argument("quadrature.points = 0: expected >= 1");
}

QuadratureEstimator::QuadratureEstimator(ShapedModel model, uq::JointDistribution inputs,
                                         QuadratureOptions options)
    : NodeEstimator(std::move(model), std::move(inputs), options.batch),
      options_(std::move(options)) {
  options_.validate();
  std::vector<surrogate::Rule1D> axes;
  for (const auto& family : surrogate::families_of(inputs_)) {
    if (family.kind() == surrogate::OrthonormalFamily::Kind::kLegendre) {
      std::vector<double> edges;
      for (unsigned k = 0; k <= options_.panels; ++k) {
        edges.push_back(-1.0 + 2.0 * k / options_.panels);
      }
      edges.back() = 1.0;
      axes.push_back(surrogate::composite_gauss_legendre(edges, options_.points));
    } else {
      axes.push_back(family.gauss(options_.points * options_.panels));
    }
  }
  rule_ = std::make_shared<const surrogate::TensorRule>(std::move(axes));
  physical_ = inputs_.from_germ_rows(rule_->nodes());
}

Estimate QuadratureEstimator::from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const {
  Estimate e;
  e.flights = static_cast<std::size_t>(outputs.rows());
  for (Eigen::Index k = 0; k < outputs.cols(); ++k) {
    const auto st = rule_->statistics(outputs.col(k));
    OutputStatistics s;
    s.mean = st.mean;
    s.std = std::sqrt(std::max(0.0, st.variance));
    // No band: one rule gives no estimate of its own error (the check's
    // comes from a second, coarser rule, run_design), and a zero-width interval
    // would claim exactness.
    s.sobol_first = to_std(st.first);
    s.sobol_total = to_std(st.total);
    s.shapley = to_std(st.shapley);
    e.outputs.push_back(std::move(s));
  }
  return e;
}

MultiElementEstimator::MultiElementEstimator(ShapedModel model, uq::JointDistribution inputs,
                                             const dynamics::Shaper& reference,
                                             surrogate::AdaptiveMultiElementOptions options,
                                             uq::BatchOptions batch)
    : NodeEstimator(std::move(model), std::move(inputs), batch) {
  const uq::Model flat = [this, &reference](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return model_(reference, x);
  };
  uq::BatchOptions b = batch;
  b.cache = nullptr;  // the shaper is not part of the cache key
  auto result = surrogate::adapt_multi_element(flat, inputs_, options, b);
  adaptation_flights_ = result.flights;
  if (!result.ok()) {
    throw std::runtime_error("multi-element adaptation: " + result.message);
  }
  status_ = result.message;
  records_ = result.elements;
  partition_ = std::make_shared<const surrogate::PartitionDesign>(std::move(*result.design));
  physical_ = inputs_.from_germ_rows(partition_->nodes());
  stop_ = result.status;
  adapted_ = from_outputs(result.values);
}

Estimate MultiElementEstimator::from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const {
  Estimate e;
  e.flights = static_cast<std::size_t>(outputs.rows());
  const surrogate::PartitionFit fit = partition_->fit(outputs);
  for (const auto& o : fit.outputs) {
    const auto& st = o.statistics;
    OutputStatistics s;
    s.mean = st.mean;
    s.std = std::sqrt(std::max(0.0, st.variance));
    const double rel =
        std::isfinite(o.error_estimate) ? std::sqrt(std::max(0.0, o.error_estimate)) : 0.0;
    s.mean_ci = {s.mean - rel * s.std, s.mean + rel * s.std};
    s.std_ci = {std::max(0.0, s.std * (1.0 - rel)), s.std * (1.0 + rel)};
    s.sobol_first = to_std(st.first);
    s.sobol_total = to_std(st.total);
    s.shapley = to_std(st.shapley);
    s.loo_error = o.error_estimate;
    s.terms = 0;
    for (std::size_t k = 0; k < partition_->elements(); ++k) s.terms += partition_->terms(k);
    s.degree = partition_->degree(0);
    e.outputs.push_back(std::move(s));
  }
  return e;
}

McEstimator::McEstimator(ShapedModel model, uq::JointDistribution inputs,
                         uq::SensitivityOptions options, std::vector<double> quantiles)
    : model_(std::move(model)), inputs_(std::move(inputs)), options_(std::move(options)),
      quantiles_(std::move(quantiles)) {
  options_.shapley = true;
  if (options_.samples == 0) throw std::invalid_argument("mc.samples = 0: expected >= 2");
}

std::size_t McEstimator::flights_per_estimate() const {
  return uq::model_runs(options_.samples, inputs_.dimension(), true);
}

Estimate McEstimator::estimate(const dynamics::Shaper& shaper) const {
  const uq::Model flat = [this, &shaper](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return model_(shaper, x);
  };
  uq::SensitivityOptions options = options_;
  options.batch.cache = nullptr;
  // The design rows are needed again for the quantiles, so evaluate them here.
  const Eigen::MatrixXd design = uq::pick_freeze_inputs(inputs_, options);
  const auto batch = uq::evaluate_batch(flat, design, options.batch);
  Estimate e;
  e.flights = static_cast<std::size_t>(design.rows());
  e.failures = batch.failures;
  if (!batch.ok()) {
    e.message = std::to_string(batch.failures.size()) + " of " + std::to_string(design.rows()) +
                " flights failed; first: " + batch.failures.front().message;
    return e;
  }
  const auto result = uq::sensitivity_from_outputs(batch.outputs, inputs_.dimension(), options);
  const auto n = static_cast<Eigen::Index>(options.samples);
  for (std::size_t k = 0; k < result.outputs.size(); ++k) {
    const auto& o = result.outputs[k];
    OutputStatistics s;
    s.mean = o.moments.mean;
    s.std = o.moments.std;
    s.mean_ci = o.moments.mean_ci;
    s.std_ci = o.moments.std_ci;
    for (const auto& v : o.first) {
      s.sobol_first.push_back(v.value);
      s.sobol_first_ci.push_back(v.ci);
    }
    for (const auto& v : o.total) {
      s.sobol_total.push_back(v.value);
      s.sobol_total_ci.push_back(v.ci);
    }
    for (const auto& v : o.shapley) {
      s.shapley.push_back(v.value);
      s.shapley_ci.push_back(v.ci);
    }
    // Quantiles from the 2N independent rows of A and B.
    const Eigen::VectorXd y = batch.outputs.col(static_cast<Eigen::Index>(k)).head(2 * n);
    for (double p : quantiles_) s.quantiles.emplace_back(p, uq::estimate_quantile(y, p).value);
    e.outputs.push_back(std::move(s));
  }
  if (e.outputs.empty()) e.message = "too few complete Monte Carlo rows";
  return e;
}

double statistic_value(const Estimate& estimate, const StatisticRef& ref) {
  if (ref.output >= estimate.outputs.size()) {
    throw std::invalid_argument("output = " + std::to_string(ref.output) + ": expected < " +
                                std::to_string(estimate.outputs.size()));
  }
  const auto& s = estimate.outputs[ref.output];
  auto indexed = [&](const std::vector<double>& v) {
    if (ref.input >= v.size()) {
      throw std::invalid_argument("input = " + std::to_string(ref.input) + ": expected < " +
                                  std::to_string(v.size()));
    }
    return v[ref.input];
  };
  using K = StatisticRef::Kind;
  switch (ref.kind) {
    case K::kMean: return s.mean;
    case K::kStd: return s.std;
    case K::kVariance: return s.std * s.std;
    case K::kSobolFirst: return indexed(s.sobol_first);
    case K::kSobolTotal: return indexed(s.sobol_total);
    case K::kShapley: return indexed(s.shapley);
    case K::kQuantile:
      for (const auto& q : s.quantiles) {
        if (q.level == ref.p) return q.value;
      }
      throw std::invalid_argument("quantile p = " + std::to_string(ref.p) +
                                  ": expected one of the estimator's quantiles");
  }
  throw std::invalid_argument("statistic kind: unknown");
}

std::string describe(const StatisticRef& ref, const std::vector<std::string>& input_names,
                     const std::vector<std::string>& output_names) {
  const std::string out = ref.output < output_names.size() ? output_names[ref.output]
                                                           : std::to_string(ref.output);
  const std::string in = ref.input < input_names.size() ? input_names[ref.input]
                                                        : std::to_string(ref.input);
  using K = StatisticRef::Kind;
  switch (ref.kind) {
    case K::kMean: return "mean(" + out + ")";
    case K::kStd: return "std(" + out + ")";
    case K::kVariance: return "variance(" + out + ")";
    case K::kQuantile: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", ref.p);
      return std::string("quantile_") + buf + "(" + out + ")";
    }
    case K::kSobolFirst: return "sobol_first(" + in + ", " + out + ")";
    case K::kSobolTotal: return "sobol_total(" + in + ", " + out + ")";
    case K::kShapley: return "shapley(" + in + ", " + out + ")";
  }
  return "?";
}

}  // namespace gsashape::design
