#pragma once
// The command-line framework: every subcommand lives in its own apps/cmd_*.cpp
// and registers itself with a static CommandRegistrar, so adding a command
// touches no shared file. Only main() maps exceptions to exit codes.
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/config.hpp"

namespace gsashape::app {

/// Exit codes of every subcommand.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitComputationFailed = 1;  ///< the numerics failed (status reported)
inline constexpr int kExitUsage = 2;              ///< bad flag, value, file or config

/// Bad usage or input. main() prints its one-line message and exits 2.
/// std::invalid_argument thrown by the libraries is treated the same way.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A computation that could not complete (integrator or optimiser failure).
/// main() prints the message and exits 1.
class ComputationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An output that could not be written (disk full, stdout closed): exit 1.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a running subcommand gets: the strict, fully validated config, the
/// output mode and the streams. Progress goes to err only when `progress`.
struct Context {
  const AppConfig& config;
  bool json = false;      ///< print exactly one JSON object on `out`
  bool progress = false;  ///< stderr is a terminal, or --progress was given
  std::ostream& out;
  std::ostream& err;
  std::string config_path;  ///< the --config file, empty if none
};

/// A subcommand's body; returns the exit code (normally kExitSuccess).
using Runner = std::function<int(const Context&)>;

/// setup() adds the subcommand's own options to `sub` (its flags bind to
/// variables the returned Runner captures) and returns that Runner.
using CommandSetup = std::function<Runner(CLI::App& sub)>;

struct CommandSpec {
  std::string name;
  std::string summary;   ///< one line for `gsashape --help`
  std::string examples;  ///< appended to `gsashape NAME --help`
  int order = 100;       ///< position in the help listing
  CommandSetup setup;
};

/// Registers a subcommand at static-initialisation time:
///   static const CommandRegistrar kReg{{"simulate", "one flight", "...", 10, &setup}};
/// Each cmd_NAME.cpp keeps its code in an anonymous namespace inside its own
/// gsashape::app::cmd_NAME: the unity build (apps/CMakeLists.txt) compiles the
/// command files as one source, where a shared anonymous namespace would hold
/// every command's Options, setup and kReg (and mix same-named helpers' overloads).
struct CommandRegistrar {
  explicit CommandRegistrar(CommandSpec spec);
};

/// Parses `text` as "LO:HI" for flag `field`; throws UsageError unless both are
/// finite numbers with LO < HI.
std::pair<double, double> parse_bounds(const std::string& field, const std::string& text);

/// Parses a finite double for `field`; throws UsageError naming field and text.
double parse_double(const std::string& field, const std::string& text);

/// A renamed flag's old name, kept for one release: `old_name` (e.g. "--duration") writes
/// the same `value` as `renamed`, is listed under "Deprecated" in --help, excludes `renamed`
/// (both given is a usage error) and sets `used`, so the command can warn_deprecated().
template <class T>
void add_deprecated_alias(CLI::App& sub, const std::string& old_name, CLI::Option* renamed,
                          T& value, bool& used) {
  sub.add_option(old_name, value, "Deprecated: use " + renamed->get_name())
      ->group("Deprecated")
      ->excludes(renamed)
      ->each([&used](const std::string&) { used = true; });
}

/// "gsashape: warning: --duration is deprecated: use --horizon (...)" on ctx.err, when `used`.
void warn_deprecated(const Context& ctx, bool used, const std::string& old_name,
                     const std::string& new_name);

/// Runs the whole program; main() is just `return gsashape::app::run(argc, argv);`.
int run(int argc, char** argv);

}  // namespace gsashape::app
