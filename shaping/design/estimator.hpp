#pragma once
// Statistics of a shaped flight over uncertain inputs, for the GSA shaper
// optimiser: mean, standard deviation, quantiles, Sobol indices and Shapley
// effects of every output, from a polynomial chaos surrogate (default) or
// from plain Monte Carlo pick-freeze (the paper's formulation).
//
// The PCE estimator fixes its design points once; each candidate shaper costs
// one batch of flights at those points and one back-substitution through the
// factorisation built at construction, shared by every output and every
// candidate.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dynamics/reference.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/adaptive_multi_element.hpp"
#include "surrogate/multi_element.hpp"
#include "surrogate/split_regression.hpp"
#include "uq/batch.hpp"
#include "uq/distribution.hpp"
#include "uq/sensitivity.hpp"
#include "uq/statistics.hpp"

namespace gsashape::design {

/// A flight model with the shaper as a parameter: (shaper, uncertain inputs x
/// in physical units) -> outputs (e.g. R_alpha, R_beta [deg]). Called from
/// several threads at once; it throws on a failed flight.
using ShapedModel = std::function<Eigen::VectorXd(const dynamics::Shaper& shaper,
                                                  const Eigen::Ref<const Eigen::VectorXd>& x)>;

/// Statistics of one output under the uncertain inputs (uq::OutputStatistics; every design estimator sets mean_ci
/// and std_ci: MC its confidence intervals, a PCE mean +- and std +- its own
/// error band, see PceEstimator) with the surrogate's diagnostics.
struct OutputStatistics : uq::OutputStatistics {
  double loo_error = std::numeric_limits<double>::quiet_NaN();  ///< PCE: relative LOO error
  unsigned degree = 0;                                          ///< PCE: total degree
  std::size_t terms = 0;                                        ///< PCE: basis size
};

/// One estimate for one shaper.
struct Estimate {
  std::vector<OutputStatistics> outputs;
  std::size_t flights = 0;                 ///< flights this estimate ran
  std::vector<uq::SampleFailure> failures; ///< failed flights (none when ok())
  std::string message;                     ///< why the estimate is unusable, if it is
  bool ok() const { return failures.empty() && message.empty() && !outputs.empty(); }
};

/// Any estimator of Estimate from a shaper. Implementations are immutable and
/// estimate() may be called concurrently.
class Estimator {
 public:
  virtual ~Estimator() = default;
  /// "pce" or "mc".
  virtual std::string name() const = 0;
  /// Estimates every output's statistics for `shaper`. Failed flights are
  /// reported in the result, never thrown.
  virtual Estimate estimate(const dynamics::Shaper& shaper) const = 0;
  /// Several shapers in one batch of flights (finite-difference gradients):
  /// better use of the cores than one call each. Same results as estimate().
  virtual std::vector<Estimate> estimate_many(const std::vector<dynamics::Shaper>& shapers) const;
  /// Flights per estimate.
  virtual std::size_t flights_per_estimate() const = 0;
  /// The uncertain inputs.
  virtual const uq::JointDistribution& inputs() const = 0;
};

/// An estimator whose statistics are a deterministic function of the outputs
/// of flights at fixed design points: one batch of flights per shaper, then
/// from_outputs(). Because the points never move, the statistics are smooth
/// functions of the node outputs and their derivatives follow by the chain rule.
class NodeEstimator : public Estimator {
 public:
  /// The design points in physical units (rows = flights).
  virtual const Eigen::MatrixXd& design() const = 0;
  /// The statistics of outputs known at design() (rows as design(), one column per output).
  virtual Estimate from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const = 0;

  /// Node outputs of several shapers, flown in one batch.
  struct Runs {
    std::vector<Eigen::MatrixXd> outputs;  ///< per shaper: rows = design points
    std::vector<std::string> failures;     ///< per shaper: empty, or why its flights failed
    std::vector<std::vector<uq::SampleFailure>> failed;  ///< per shaper
  };
  Runs fly(const std::vector<dynamics::Shaper>& shapers) const;
  /// Same, with another model at the same points (e.g. one that also returns
  /// the peaks behind each range, shaped_peaks_model()); its outputs may have
  /// more columns than this estimator's.
  Runs fly(const std::vector<dynamics::Shaper>& shapers, const ShapedModel& model) const;

  Estimate estimate(const dynamics::Shaper& shaper) const override;
  std::vector<Estimate> estimate_many(const std::vector<dynamics::Shaper>& shapers) const override;
  std::size_t flights_per_estimate() const override {
    return static_cast<std::size_t>(design().rows());
  }
  const uq::JointDistribution& inputs() const override { return inputs_; }

 protected:
  NodeEstimator(ShapedModel model, uq::JointDistribution inputs, uq::BatchOptions batch);
  ShapedModel model_;
  uq::JointDistribution inputs_;
  uq::BatchOptions batch_;
};

struct PceEstimatorOptions {
  /// Gauss points per input of the tensor grid the flights run on (projection).
  /// 0 selects regression on a scrambled Sobol' design of `samples` runs instead.
  unsigned nodes = 10;
  /// Total degree of the expansion; 0 = nodes - 1 (projection) or the largest
  /// degree with at least 2 runs per term (regression).
  unsigned degree = 0;
  std::size_t samples = 0;  ///< regression runs (nodes == 0)
  std::uint64_t seed = 1;   ///< Sobol' scrambling (regression) and quantile sampling
  std::vector<double> quantiles;        ///< p in (0, 1) to report
  std::size_t quantile_samples = 20000; ///< surrogate samples per quantile estimate
  uq::BatchOptions batch;               ///< threads, progress
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// Statistics from a PCE fitted to flights at fixed design points.
/// Error band: the expansion's relative LOO error e estimates the mean squared
/// surrogate error as e Var; the mean's band is +- sqrt(e Var) (a bound on the
/// mean's error, which is an average of the pointwise error), and the std's is
/// std (1 -+ sqrt(e)).
class PceEstimator : public NodeEstimator {
 public:
  /// @throws std::invalid_argument naming the option at fault.
  PceEstimator(ShapedModel model, uq::JointDistribution inputs, PceEstimatorOptions options);
  std::string name() const override { return "pce"; }
  const Eigen::MatrixXd& design() const override { return physical_; }
  Estimate from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const override;

 private:
  PceEstimatorOptions options_;
  Eigen::MatrixXd germ_;      // design in germ coordinates
  Eigen::MatrixXd physical_;  // the same points in physical units
  std::shared_ptr<const surrogate::Fitter> fitter_;
  Eigen::MatrixXd quantile_points_;  // germ samples for quantiles (fixed: smooth objective)
};

struct QuadratureOptions {
  /// Panels per uniform (Legendre) input of the composite Gauss-Legendre rule:
  /// the rule is exact for piecewise polynomials broken at the panel edges, so
  /// panels absorb kinks that a global rule resolves only slowly.
  unsigned panels = 3;
  /// Gauss points per panel (per input for non-uniform inputs, which get one
  /// panel: a Gauss rule of their own family).
  unsigned points = 4;
  uq::BatchOptions batch;
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// Statistics by a tensor composite Gauss quadrature of the flights
/// themselves (no surrogate): mean, variance and the closed variances of
/// every subset of inputs are the rule's (exact for the tensor rule), so
/// Sobol indices and Shapley effects follow exactly for the discrete measure.
/// The independent check of a design: its nodes are not the design's. Its
/// statistics carry no intervals (one rule has no error estimate of its own).
class QuadratureEstimator : public NodeEstimator {
 public:
  /// @throws std::invalid_argument for invalid options.
  QuadratureEstimator(ShapedModel model, uq::JointDistribution inputs,
                      QuadratureOptions options = {});
  std::string name() const override { return "quadrature"; }
  const Eigen::MatrixXd& design() const override { return physical_; }
  Estimate from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const override;

 private:
  QuadratureOptions options_;
  std::shared_ptr<const surrogate::TensorRule> rule_;
  Eigen::MatrixXd physical_;
};

/// Statistics from the adaptive multi-element PCE (surrogate/adaptive_multi_element.hpp):
/// the partition and its nodes are adapted once, on the flights of one shaper
/// (the design's start), then fixed, so every later shaper costs one batch of
/// flights at the same nodes and a refit. Error band as PceEstimator, with the
/// partition's own relative error estimate in place of the LOO error.
class MultiElementEstimator : public NodeEstimator {
 public:
  /// Adapts the partition on `reference` (flights counted in adaptation_flights()).
  /// @throws std::invalid_argument for invalid options; std::runtime_error if the
  /// adaptation's flights fail.
  MultiElementEstimator(ShapedModel model, uq::JointDistribution inputs,
                        const dynamics::Shaper& reference,
                        surrogate::AdaptiveMultiElementOptions options = {},
                        uq::BatchOptions batch = {});
  std::string name() const override { return "multi-element"; }
  const Eigen::MatrixXd& design() const override { return physical_; }
  Estimate from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const override;
  std::size_t adaptation_flights() const { return adaptation_flights_; }
  std::size_t elements() const { return partition_->elements(); }
  /// The adaptation's element records (bounds, nodes, degree, error share).
  const std::vector<surrogate::ElementRecord>& element_records() const { return records_; }
  const std::string& adaptation_status() const { return status_; }
  /// The statistics of the reference shaper from the adaptation's own flights.
  const Estimate& adapted_estimate() const { return adapted_; }
  /// The adaptation's stop: tolerance met, budget reached, ...
  surrogate::AdaptiveStatus adaptation_stop() const { return stop_; }

 private:
  std::shared_ptr<const surrogate::PartitionDesign> partition_;
  Estimate adapted_;
  surrogate::AdaptiveStatus stop_ = surrogate::AdaptiveStatus::kBudgetReached;
  Eigen::MatrixXd physical_;
  std::vector<surrogate::ElementRecord> records_;
  std::size_t adaptation_flights_ = 0;
  std::string status_;
};

/// Statistics from a multi-element PCE with a given split and sparse regression
/// in each element (surrogate::SplitRegression): for many inputs, where a tensor
/// grid per element cannot be afforded. Fixed nodes (each element's own
/// space-filling design), so it is a NodeEstimator. Error band as PceEstimator,
/// with the recombined LOO error of the elements.
class SplitRegressionEstimator : public NodeEstimator {
 public:
  /// @throws std::invalid_argument as surrogate::SplitRegressionOptions::validate.
  SplitRegressionEstimator(ShapedModel model, uq::JointDistribution inputs,
                           surrogate::SplitRegressionOptions options, uq::BatchOptions batch = {});
  std::string name() const override { return "split-regression"; }
  const Eigen::MatrixXd& design() const override { return regression_->points(); }
  Estimate from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs) const override;
  const surrogate::SplitRegressionOptions& options() const { return options_; }
  const surrogate::SplitRegression& regression() const { return *regression_; }

 private:
  surrogate::SplitRegressionOptions options_;
  std::shared_ptr<const surrogate::SplitRegression> regression_;
};

/// A split PCE of the flight whose runs are shared in two stages: the first
/// stage (`first_stage` runs, shared equally, since where the kinks are, not
/// where the probability is, decides what an element needs, and neither is
/// known before the flights) is flown and fitted, then the elements' estimated
/// error contributions share the rest (surrogate::refine_by_error: each
/// element's larger design starts with the smaller one's points, so every
/// first-stage flight is kept). `first_stage == total` is the one-stage fit.
struct SplitPceFit {
  Estimate estimate;
  surrogate::SplitRegressionOptions options;  ///< with the final runs per element
  std::vector<std::size_t> first_stage_runs;
};

/// `runs` shared as equally as they go, the first elements taking the remainder.
std::vector<std::size_t> share_equally(std::size_t runs, std::size_t elements);

/// `options.runs` is ignored; the runs are as above. `fly` gives the outputs at
/// physical points (rows) and throws what the caller wants said of failed flights.
/// @throws std::invalid_argument as surrogate::SplitRegressionOptions::validate (for
/// `first_stage` shared out), or "total = N: expected >= first_stage = M"; std::runtime_error
/// "first stage: ..." when the first fit cannot share the rest, or the estimate's message
/// when the last fit is refused; whatever `fly` throws.
SplitPceFit fit_split_pce(const ShapedModel& model, const uq::JointDistribution& inputs,
                          surrogate::SplitRegressionOptions options, std::size_t first_stage,
                          std::size_t total,
                          const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& fly,
                          uq::BatchOptions batch = {});

/// Statistics by Monte Carlo pick-freeze (uq::estimate_sensitivity): N 2^d
/// flights per estimate for Shapley effects (4N for mass and length).
class McEstimator : public Estimator {
 public:
  /// @throws std::invalid_argument as uq::pick_freeze_inputs.
  McEstimator(ShapedModel model, uq::JointDistribution inputs, uq::SensitivityOptions options,
              std::vector<double> quantiles = {});
  std::string name() const override { return "mc"; }
  Estimate estimate(const dynamics::Shaper& shaper) const override;
  std::size_t flights_per_estimate() const override;
  const uq::JointDistribution& inputs() const override { return inputs_; }

 private:
  ShapedModel model_;
  uq::JointDistribution inputs_;
  uq::SensitivityOptions options_;
  std::vector<double> quantiles_;
};

/// What a statistic is: the objective's terms and the constraints refer to
/// statistics by this.
struct StatisticRef {
  enum class Kind { kMean, kStd, kVariance, kQuantile, kSobolFirst, kSobolTotal, kShapley };
  Kind kind = Kind::kMean;
  std::size_t output = 0;  ///< index into Estimate::outputs
  std::size_t input = 0;   ///< for Sobol and Shapley
  double p = 0.5;          ///< for quantiles (must be among the estimator's quantiles)
};

/// The value of `ref` in `estimate`.
/// @throws std::invalid_argument naming "output", "input" or "quantile" when
/// the estimate has no such entry.
double statistic_value(const Estimate& estimate, const StatisticRef& ref);

/// "shapley(length, range_alpha_deg)" style label, for reports.
std::string describe(const StatisticRef& ref, const std::vector<std::string>& input_names,
                     const std::vector<std::string>& output_names);

}  // namespace gsashape::design
