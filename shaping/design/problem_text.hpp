#pragma once
// The text form of a design problem's statistics, objective and constraints,
// as `gsashape design --objective/--constraint/--shapley-limit`, the
// [design] config keys and the Python module write them:
//   statistic   KIND:OUTPUT (mean, std, variance, qP) or KIND:INPUT:OUTPUT
//               (sobol_first, sobol_total, shapley), e.g. "shapley:length:alpha";
//   objective   "mean:alpha,mean:beta" or "1*mean:alpha,0.5*std:beta";
//   constraint  "STATISTIC<=LIMIT" or "STATISTIC>=LIMIT";
//   Shapley     "INPUT:OUTPUT:MAX", the paper's "L:alpha:0.85".
// OUTPUT is alpha or beta (also a, b, range_alpha_deg, range_beta_deg); INPUT
// is an uncertain input's name, with m and L short for mass and length.
// Every message starts with `field`, the name of the flag or key the text
// came from, so the caller can pass it on as it is.
#include <string>
#include <vector>

#include "shaping/design/estimator.hpp"
#include "shaping/design/optimizer.hpp"

namespace gsashape::design {

/// @throws std::invalid_argument "FIELD = \"TEXT\": expected ..." for a bad kind, output,
/// input (not among `inputs`), quantile level outside (0, 1) or a malformed text.
StatisticRef parse_statistic(const std::string& field, const std::string& text,
                             const std::vector<std::string>& inputs);

/// Comma-separated weighted terms. @throws std::invalid_argument as parse_statistic, or
/// for a weight that is not a finite number.
std::vector<ObjectiveTerm> parse_objective(const std::string& field, const std::string& text,
                                           const std::vector<std::string>& inputs);

/// A constraint named for reports as "shapley(length, range_alpha_deg) <= 0.85".
/// @throws std::invalid_argument as parse_statistic, for neither or both of <= and >=,
/// or a limit that is not a finite number (limits by kind: DesignProblem::validate()).
DesignConstraint parse_constraint(const std::string& field, const std::string& text,
                                  const std::vector<std::string>& inputs);

/// "L:alpha:0.85" as shapley(length, range_alpha_deg) <= 0.85; `field` names the flag.
/// @throws std::invalid_argument as parse_constraint, or when not three parts.
DesignConstraint parse_shapley_limit(const std::string& field, const std::string& text,
                                     const std::vector<std::string>& inputs);

}  // namespace gsashape::design
