#pragma once
// The small text and JSON helpers every subcommand shares (one copy each):
// numbers at full precision for CSV and messages, JSON numbers that are null
// when not finite, and per-input JSON objects.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "uq/format.hpp"
#include "uq/statistics.hpp"

namespace gsashape::app {

/// A number as the shortest decimal that round-trips ("0.6"); "nan" when not finite.
std::string fmt(double x);

/// A number with `decimals` digits after the point, for tables a person reads.
std::string fixed(double x, int decimals = 4);

/// The parts of `s` between `sep`s (empty parts kept: "a::b" -> a, "", b).
using uq::split;

/// A JSON number, or null when not finite (never a fake value).
nlohmann::json number(double x);

/// {"mass": v[0], "length": v[1], ...}: one entry per name that has a value.
nlohmann::json per_input(const std::vector<std::string>& names, const std::vector<double>& v);
/// {"mass": [lo, hi], ...}.
nlohmann::json per_input(const std::vector<std::string>& names,
                         const std::vector<uq::Interval>& v);

}  // namespace gsashape::app
