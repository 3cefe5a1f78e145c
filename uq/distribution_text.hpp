#pragma once
// The text form of an input distribution, the inverse of Distribution::describe():
//   "uniform:LO:HI", "normal:MU:SIGMA", "truncnormal:MU:SIGMA:LO:HI",
//   "lognormal:MU:SIGMA" (of log X), "beta:A:B:LO:HI", "gamma:SHAPE:SCALE".
#include <string>

#include "uq/distribution.hpp"

namespace gsashape::uq {

/// The distribution a spec names.
/// @throws std::invalid_argument saying what is wrong with the text, e.g. "expected
/// uniform:LO:HI (2 numbers)" or, from the constructor, "hi = 0.2: expected a number > lo = 1";
/// the caller adds where the text came from.
Distribution parse_distribution(const std::string& text);

}  // namespace gsashape::uq
