#pragma once
// Helpers shared by the dynamics tests.
#include <stdexcept>
#include <string>

namespace gsashape::test {

/// The what() of the std::invalid_argument that f throws, or a marker if it throws
/// nothing (so CHECK_THAT(..., Contains(field)) fails readably).
template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument thrown>";
}

}  // namespace gsashape::test
