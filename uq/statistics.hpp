#pragma once
// Sample statistics with confidence intervals. All intervals are two-sided at
// the given confidence level (e.g. 0.95) and computed in sample order, so
// they do not depend on how the samples were produced in parallel.
#include <Eigen/Core>
#include <cstddef>

namespace gsashape::uq {

struct Interval {
  double lo = 0.0, hi = 0.0;
  double width() const { return hi - lo; }
  bool contains(double x) const { return lo <= x && x <= hi; }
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
