#pragma once
// Internal: numbers in error messages, with every digit a user needs to find
// the offending value in a file (%.16g round-trips a typed decimal).
#include <cstdio>
#include <string>

namespace gsashape::dynamics::detail {

inline std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.16g", v);
  return buf;
}

}  // namespace gsashape::dynamics::detail
