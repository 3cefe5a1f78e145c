#pragma once
// Sample statistics with confidence intervals. All intervals are two-sided at
// the given confidence level (e.g. 0.95) and computed in sample order, so
// they do not depend on how the samples were produced in parallel.
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace gsashape::uq {

struct Interval {
  double lo = 0.0, hi = 0.0;
  double width() const { return hi - lo; }
  bool contains(double x) const { return lo <= x && x <= hi; }
};

/// Half the width of an interval, NaN when there is none (so that a test
/// against it fails rather than passes).
inline double half_width(const std::optional<Interval>& i) {
  return i ? 0.5 * i->width() : std::numeric_limits<double>::quiet_NaN();
}

/// One output's statistics as every estimator reports them (Monte Carlo, a PCE,
/// a quadrature rule, the design's estimators; the commands' JSON "outputs"
/// block): index vectors are per input, in the inputs' order. An empty vector
/// or an absent interval means "not estimated", never a placeholder.
struct OutputStatistics {
  double mean = 0.0, std = 0.0;
  /// Monte Carlo: confidence intervals; a surrogate: its own error band.
  std::optional<Interval> mean_ci, std_ci;
  std::vector<double> sobol_first, sobol_total, shapley;
  /// Monte Carlo only (a surrogate's indices are exact for the surrogate).
  std::vector<Interval> sobol_first_ci, sobol_total_ci, shapley_ci;
  struct Quantile {
    double level = 0.0, value = 0.0;
    std::optional<Interval> ci;
  };
  std::vector<Quantile> quantiles;  ///< at the requested levels
};

/// Mean and standard deviation with confidence intervals.
struct MomentEstimate {
  std::size_t n = 0;
  double mean = 0.0;
  double std = 0.0;  ///< sample standard deviation (divisor n - 1)
  Interval mean_ci;  ///< mean +- t_{n-1} std / sqrt(n) (Student t; CLT for non-normal data)
  /// std +- t_{n-1} se, se = sqrt(Var(s^2)) / (2 s) with the distribution-free
  /// asymptotic Var(s^2) = (m4 - s^4 (n-3)/(n-1)) / n (m4 the sample fourth
  /// central moment): valid for non-normal data, unlike the chi-square
  /// interval. Lower end clamped at 0.
  Interval std_ci;
  double confidence = 0.95;
};

/// @throws std::invalid_argument naming "samples" (fewer than 2 or non-finite
/// values) or "confidence" (not in (0, 1)).
MomentEstimate estimate_moments(const Eigen::Ref<const Eigen::VectorXd>& y,
                                double confidence = 0.95);

/// A sample's size, mean and central moment sums M_k = sum (y_i - mean)^k,
/// k = 2, 3, 4: what estimate_moments needs, mergeable, so a sample given in
/// parts is summarised part by part without being held.
struct CentralMoments {
  std::size_t n = 0;
  double mean = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0;
  /// Two passes in sample order (mean, then the centred sums). No checks.
  static CentralMoments of(const Eigen::Ref<const Eigen::VectorXd>& y);
  /// Adds the part `later` (its samples come after this one's): the pairwise
  /// update of Pébay (2008), stable for parts of any sizes. Deterministic in
  /// the order of the merges.
  void merge(const CentralMoments& later);
};

/// estimate_moments from a summary. @throws std::invalid_argument naming
/// "samples" (n < 2 or non-finite sums) or "confidence".
MomentEstimate estimate_moments(const CentralMoments& c, double confidence = 0.95);

/// The p-quantile with a distribution-free interval.
struct QuantileEstimate {
  double p = 0.5;
  double value = 0.0;  ///< linear interpolation between order statistics (Hyndman–Fan type 7)
  /// [y_(l), y_(u)] (order statistics, 1-based) with l, u from the Binomial(n, p)
  /// quantiles at (1 -+ confidence) / 2: coverage >= confidence up to the
  /// discreteness of the binomial. Exact for any continuous distribution.
  Interval ci;
  double confidence = 0.95;
};

/// @throws std::invalid_argument naming "samples" (none, or non-finite values),
/// "p" (not in [0, 1]) or "confidence".
QuantileEstimate estimate_quantile(const Eigen::Ref<const Eigen::VectorXd>& y, double p,
                                   double confidence = 0.95);

/// The standard normal quantile z with P(|Z| <= z) = confidence.
/// @throws std::invalid_argument naming "confidence" unless 0 < confidence < 1.
double normal_critical_value(double confidence);

}  // namespace gsashape::uq
