#pragma once
// Runs the gsashape binary for command-line tests.
#include <string>

#include <nlohmann/json.hpp>

namespace gsashape::test {

struct CliResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
  /// stdout parsed as JSON; fails the test (throws) if it is not exactly one object.
  nlohmann::json json() const;
};

/// Runs `$GSASHAPE_BIN <args>` through /bin/sh (args are shell words) and
/// captures both streams. @throws std::runtime_error if GSASHAPE_BIN is unset.
CliResult run_cli(const std::string& args);

/// `j` without its "wall_time_s": for comparing two runs' results.
nlohmann::json without_wall_time(nlohmann::json j);

/// A fresh empty directory under the system temp dir, unique per call.
std::string temp_dir(const std::string& tag);

/// Writes `content` to `path`.
void write_text(const std::string& path, const std::string& content);

}  // namespace gsashape::test
