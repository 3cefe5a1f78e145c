#include "shaping/design/verify.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

namespace gsashape::design {

std::optional<uq::Interval> interval_of(const Estimate& e, const StatisticRef& r) {
  using K = StatisticRef::Kind;
  const auto& s = e.outputs.at(r.output);
  auto indexed = [&](const std::vector<uq::Interval>& v) -> std::optional<uq::Interval> {
    if (r.input < v.size()) return v[r.input];
    return std::nullopt;
  };
  switch (r.kind) {
    case K::kMean:
      return s.mean_ci;
    case K::kStd:
      return s.std_ci;
    case K::kShapley:
      return indexed(s.shapley_ci);
    case K::kSobolFirst:
      return indexed(s.sobol_first_ci);
    case K::kSobolTotal:
      return indexed(s.sobol_total_ci);
    default:
      return std::nullopt;
  }
}

std::vector<ConstraintVerdict> judge_constraints(const DesignProblem& problem,
                                                 const DesignResult& result,
                                                 const std::optional<Estimate>& check,
                                                 double constraint_tolerance) {
  std::vector<ConstraintVerdict> out;
  for (std::size_t i = 0; i < problem.constraints.size(); ++i) {
    const auto& k = problem.constraints[i];
    ConstraintVerdict v;
    v.name = k.name;
    v.limit = k.limit;
    v.upper = k.upper;
    v.surrogate = result.constraint_values.at(i);
    v.satisfied_surrogate = k.upper ? v.surrogate <= k.limit + constraint_tolerance
                                    : v.surrogate >= k.limit - constraint_tolerance;
    v.satisfied = v.satisfied_surrogate;
    if (check) {
      const double vc = statistic_value(*check, k.statistic);
      v.check = vc;
      v.check_ci = interval_of(*check, k.statistic);
      v.satisfied_check = k.upper ? vc <= k.limit : vc >= k.limit;
      v.satisfied_check_within_ci =
          v.check_ci ? (k.upper ? v.check_ci->lo <= k.limit : v.check_ci->hi >= k.limit)
                     : v.satisfied_check;
      // The check is the independent judge: the verdict is its own.
      v.satisfied = v.satisfied_check_within_ci;
    }
    out.push_back(v);
  }
  return out;
}

std::vector<Agreement> compare_means(const Estimate& design, const Estimate& check,
                                     const std::vector<std::string>& outputs) {
  if (design.outputs.size() != outputs.size() || check.outputs.size() != outputs.size()) {
    throw std::invalid_argument("outputs = " + std::to_string(outputs.size()) +
                                " names: expected one per output of both estimates");
  }
  std::vector<Agreement> out;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const auto& s = design.outputs[k];
    const auto& m = check.outputs[k];
    Agreement a;
    a.output = outputs[k];
    a.surrogate = s.mean;
    a.check = m.mean;
    const double diff = std::abs(s.mean - m.mean);
    a.relative_difference = diff / std::abs(m.mean);
    // The check's band, plus the design estimator's where it states one (a
    // quadrature estimator does not: its own error counts as 0, as the check's
    // rule differs); without a check band the allowance is NaN and the two are
    // not called consistent.
    a.allowed = (s.mean_ci ? uq::half_width(s.mean_ci) : 0.0) + uq::half_width(m.mean_ci);
    a.consistent = diff <= a.allowed;
    out.push_back(a);
  }
  return out;
}

}  // namespace gsashape::design
