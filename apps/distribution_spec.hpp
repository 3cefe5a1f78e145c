#pragma once
// Text specs of input distributions, for flags and config files.
#include <string>

#include "uq/distribution.hpp"

namespace gsashape::app {

/// Parses a distribution spec:
///   "uniform:LO:HI", "normal:MU:SIGMA", "truncnormal:MU:SIGMA:LO:HI",
///   "lognormal:MU:SIGMA" (of log X), "beta:A:B:LO:HI", "gamma:SHAPE:SCALE".
/// uq::parse_distribution (the inverse of uq::Distribution::describe()) with the field.
/// @throws UsageError with one line "<field> = \"<text>\": <what is wrong>", e.g.
///   `uncertainty.mass = "uniform:1:0.2": hi = 0.2: expected a number > lo = 1`.
uq::Distribution parse_distribution(const std::string& field, const std::string& text);

}  // namespace gsashape::app
