#pragma once
// Internal: numbers in error messages, to 17 significant digits so that the
// value quoted is exactly the value rejected.
#include <sstream>
#include <string>

namespace gsashape::shaping::detail {

inline std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

}  // namespace gsashape::shaping::detail
