#pragma once
// Numbers in messages and text outputs: the shortest decimal that reads back
// to the same double ("0.2", not "0.20000000000000001"), so a value can be
// found in the file it came from. The one formatter of every library built on
// uq; dynamics, which may not depend on uq, keeps its own (dynamics/format.hpp).
#include <string>

namespace gsashape::uq {

/// The shortest round-trip decimal of x; "nan", "inf" or "-inf" when not finite.
std::string format_number(double x);

}  // namespace gsashape::uq
