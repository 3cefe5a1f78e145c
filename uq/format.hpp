#pragma once
// Text helpers of every library built on uq and of apps (one copy each).
// Numbers in messages and text outputs: the shortest decimal that reads back
// to the same double ("0.2", not "0.20000000000000001"), so a value can be
// found in the file it came from; dynamics, which may not depend on uq, keeps
// its own formatter (dynamics/format.hpp).
#include <string>
#include <vector>

namespace gsashape::uq {

/// The shortest round-trip decimal of x; "nan", "inf" or "-inf" when not finite.
std::string format_number(double x);

/// `text` as a finite decimal number (no hexadecimal, nothing after it).
/// @throws std::invalid_argument "FIELD = \"TEXT\": expected a finite number".
double parse_number(const std::string& field, const std::string& text);

/// The parts of `s` between `sep`s, empty parts kept ("a::b" -> a, "", b; "" -> one
/// empty part).
std::vector<std::string> split(const std::string& s, char sep);

}  // namespace gsashape::uq
