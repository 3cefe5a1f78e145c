#pragma once
// Shared by the fuzz targets: the property every parser must keep is that bad
// input ends as std::invalid_argument (UsageError is one), the program's exit
// 2, and nothing else: any other exception escapes LLVMFuzzerTestOneInput and
// libFuzzer reports it as a crash, as it does ASan and UBSan findings.
#include <cstddef>
#include <cstdint>
#include <string>

namespace gsashape::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace gsashape::fuzz
