#pragma once
// The convolution of input shapers (dynamics::Shaper): a shaper per mode,
// cascaded, shapes every mode at once (spec §5).
#include <vector>

#include "dynamics/shaper.hpp"

namespace gsashape::shaping {

/// The convolution of two shapers: every pair of impulses gives one impulse at
/// T_a + T_b with amplitude A_a A_b; the result is sorted by time and
/// coincident impulses are merged with `merge_tolerance` [s].
/// @throws std::invalid_argument if merge_tolerance is negative or not finite.
dynamics::Shaper cascade(const dynamics::Shaper& a, const dynamics::Shaper& b,
                         double merge_tolerance = dynamics::kMergeTolerance);

/// The convolution of several shapers, in order (the identity for none).
/// @throws std::invalid_argument as above.
dynamics::Shaper cascade(const std::vector<dynamics::Shaper>& shapers,
                         double merge_tolerance = dynamics::kMergeTolerance);

}  // namespace gsashape::shaping
