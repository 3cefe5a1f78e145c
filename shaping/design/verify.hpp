#pragma once
// Verification of a design: the constraints judged by the optimiser's
// estimator and by an independent check, and whether the two agree.
#include <optional>
#include <string>
#include <vector>

#include "shaping/design/estimator.hpp"
#include "shaping/design/optimizer.hpp"
#include "uq/statistics.hpp"

namespace gsashape::design {

/// One constraint of a design, by the design's estimator and by the check.
struct ConstraintVerdict {
  std::string name;
  double limit = 0.0;
  bool upper = true;
  double surrogate = 0.0;            ///< by the design's estimator
  bool satisfied_surrogate = false;  ///< within the optimiser's constraint tolerance
  std::optional<double> check;       ///< by the independent check, if one ran
  std::optional<uq::Interval> check_ci;
  bool satisfied_check = false;            ///< the check's point value holds
  bool satisfied_check_within_ci = false;  ///< the limit is not excluded by the check's CI
  /// The check's verdict (satisfied_check_within_ci) when a check ran, else the surrogate's.
  bool satisfied = false;
};

/// Does the design's estimate of an output's mean agree with the check's?
struct Agreement {
  std::string output;
  double surrogate = 0.0, check = 0.0;
  double relative_difference = 0.0;  ///< |surrogate - check| / |check|
  double allowed = 0.0;              ///< half the sum of the two error bands' widths
  bool consistent = false;           ///< |surrogate - check| <= allowed
};

/// The confidence interval of a statistic in an estimate, when it has one.
std::optional<uq::Interval> interval_of(const Estimate& estimate, const StatisticRef& ref);

/// Every constraint of `problem` judged by the design's values (`result`)
/// and, when given, by the check: a check's verdict holds unless its
/// confidence interval excludes the limit.
std::vector<ConstraintVerdict> judge_constraints(const DesignProblem& problem,
                                                 const DesignResult& result,
                                                 const std::optional<Estimate>& check,
                                                 double constraint_tolerance);

/// The mean of every output by the design's estimator against the check.
/// @throws std::invalid_argument naming "outputs" if the names do not match the estimates.
std::vector<Agreement> compare_means(const Estimate& design, const Estimate& check,
                                     const std::vector<std::string>& outputs);

}  // namespace gsashape::design
