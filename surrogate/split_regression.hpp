#pragma once
// A multi-element PCE with a given split and sparse regression inside each
// element: for more inputs than a tensor grid per element can afford (a
// 6-input n^6 grid), each element gets its own space-filling design in its
// own box, and each element's expansion is the degree-adaptive regression of
// fit_adaptive (LARS with the corrected leave-one-out by default). The result
// is a MultiElementExpansion, so mean, variance, every closed Sobol variance
// and the Shapley effects stay exact for the piecewise surrogate.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "surrogate/fit.hpp"
#include "surrogate/multi_element.hpp"
#include "uq/design.hpp"
#include "uq/distribution.hpp"

namespace gsashape::surrogate {

struct SplitRegressionOptions {
  std::size_t split_input = 1;        ///< the input split (uniform marginal)
  std::vector<double> breaks;         ///< interior breaks of that input, physical units, increasing
  std::vector<std::size_t> runs;      ///< runs per element (breaks.size() + 1 entries)
  uq::DesignKind design = uq::DesignKind::kSobol;
  std::uint64_t seed = 1;             ///< element k's design uses seed + k
  AdaptiveOptions fit = default_fit();
  /// LARS, degrees 1..8: more degrees than a few hundred runs in six inputs can hold.
  static AdaptiveOptions default_fit();
  /// @throws std::invalid_argument naming "split_input" (out of range or not uniform),
  /// "breaks" (outside the support or not increasing), "runs" (wrong count, or fewer
  /// than 2 in an element) or as AdaptiveOptions::validate.
  void validate(const uq::JointDistribution& inputs) const;
};

class SplitRegression {
 public:
  /// Draws every element's design. @throws std::invalid_argument as
  /// SplitRegressionOptions::validate.
  SplitRegression(uq::JointDistribution inputs, SplitRegressionOptions options);

  /// Every run in physical units, element by element (rows = runs).
  const Eigen::MatrixXd& points() const { return points_; }
  std::size_t elements() const { return options_.runs.size(); }
  const SplitRegressionOptions& options() const { return options_; }

  struct Result {
    MultiElementExpansion expansion;
    /// sum_k p_k e_k v_k / V: the elements' corrected LOO errors e_k (relative to
    /// their own variance v_k) recombined relative to the global variance V.
    double loo_error;
    std::vector<unsigned> degrees;  ///< per element, the degree fit_adaptive chose
    /// Per element, p_k e_k v_k / V: its share of the estimated mean-square
    /// error (they sum to loo_error).
    std::vector<double> contributions;
  };
  /// Fits one output known at points(). @throws std::invalid_argument naming
  /// "values" on a wrong length or a non-finite value, or when an element
  /// cannot be fitted.
  Result fit(const Eigen::Ref<const Eigen::VectorXd>& values) const;

 private:
  uq::JointDistribution inputs_;
  SplitRegressionOptions options_;
  std::vector<uq::JointDistribution> element_inputs_;
  std::vector<double> edges_;  // in the split input's global germ coordinate
  Eigen::MatrixXd points_;
};

/// Runs to add per element so that `extra` more go where the error is: in
/// proportion to each element's contribution to the estimated mean-square
/// error, averaged over the outputs `fits` (each output's contributions
/// normalised to sum to one, so every output counts alike). Sobol' and Monte
/// Carlo designs of a larger size start with the smaller one's points (a
/// prefix), so a second SplitRegression with runs + these keeps every run of
/// the first. Rounded by largest remainders: the result sums to `extra`.
/// @throws std::invalid_argument naming "fits" if empty or of another element count.
std::vector<std::size_t> allocate_by_error(const std::vector<SplitRegression::Result>& fits,
                                           std::size_t extra);

/// The values at `larger`'s points from `values` at `smaller`'s: each element's
/// larger design starts with the smaller one's points (Sobol', Monte Carlo), so
/// those rows are copied, and `evaluate` is called once with every new row
/// (rows = runs; it returns one row of outputs per run).
/// @throws std::invalid_argument naming "larger" unless it is `smaller` with at
/// least as many runs in every element and the same points where they overlap,
/// or "values" on a wrong row count.
Eigen::MatrixXd extend_values(
    const SplitRegression& smaller, const SplitRegression& larger,
    const Eigen::Ref<const Eigen::MatrixXd>& values,
    const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& evaluate);

/// The second stage of a two-stage design: `values` at `first`'s points (one
/// column per output) are fitted, `extra` more runs are shared by
/// allocate_by_error, and the values at the larger design follow by
/// extend_values (one call of `evaluate`). Returns the larger design's options
/// (`first`'s with the runs added) and its values.
/// @throws std::invalid_argument as SplitRegression::fit (naming "values").
struct Refinement {
  SplitRegressionOptions options;
  Eigen::MatrixXd values;
};
Refinement refine_by_error(const uq::JointDistribution& inputs, const SplitRegression& first,
                           const Eigen::Ref<const Eigen::MatrixXd>& values, std::size_t extra,
                           const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& evaluate);

}  // namespace gsashape::surrogate
