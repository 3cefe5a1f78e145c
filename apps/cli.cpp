#include "apps/cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#ifndef GSASHAPE_VERSION
#define GSASHAPE_VERSION "unknown"
#endif

namespace gsashape::app {
namespace {

// Function-local so registration from other translation units is safe
// whatever the static-initialisation order.
std::vector<CommandSpec>& registry() {
  static std::vector<CommandSpec> commands;
  return commands;
}

// First line only: every error the user sees is one line.
std::string first_line(const std::string& text) {
  const auto end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

constexpr const char* kDescription =
    "gsashape - uncertainty-aware input shaping for a UAV carrying a suspended payload.\n"
    "Polynomial chaos surrogates fitted from a few dozen ODE flights give mean, variance,\n"
    "Sobol indices and Shapley effects analytically, and drive a fast shaper optimiser.";

constexpr const char* kFooter =
    "Every subcommand takes --config FILE (TOML; flags override it), --json (one JSON\n"
    "object on stdout) and --progress. Exit codes: 0 success, 1 the computation failed,\n"
    "2 bad usage or input. Run 'gsashape COMMAND --help' for a command's flags and examples.\n"
    "Documentation: docs/README.md.";

}  // namespace

CommandRegistrar::CommandRegistrar(CommandSpec spec) { registry().push_back(std::move(spec)); }

double parse_double(const std::string& field, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) {
    throw UsageError(field + " = \"" + text + "\": expected a finite number");
  }
  return value;
}

std::pair<double, double> parse_bounds(const std::string& field, const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) {
    throw UsageError(field + " = \"" + text + "\": expected LO:HI");
  }
  const double lo = parse_double(field + " (lower bound)", text.substr(0, colon));
  const double hi = parse_double(field + " (upper bound)", text.substr(colon + 1));
  if (!(lo < hi)) {
    throw UsageError(field + " = \"" + text + "\": expected LO < HI");
  }
  return {lo, hi};
}

int run(int argc, char** argv) {
  CLI::App app{kDescription, "gsashape"};
  app.footer(kFooter);
  app.set_version_flag("--version", std::string("gsashape ") + GSASHAPE_VERSION);
  // At most one; a missing one is reported after parsing, so that an unknown
  // flag is named first (CLI11 checks required subcommands before extras).
  app.require_subcommand(0, 1);

  struct Common {
    std::string config_path;
    bool json = false;
    bool progress = false;
  };
  Common common;

  auto& commands = registry();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const CommandSpec& a, const CommandSpec& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, Runner>> runners;
  for (const auto& spec : commands) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.summary);
    sub->add_option("--config", common.config_path,
                    "TOML file with model, controller and numerical settings (flags override it)")
        ->check(CLI::ExistingFile);
    sub->add_flag("--json", common.json, "Print exactly one JSON object on stdout");
    sub->add_flag("--progress", common.progress,
                  "Show progress on stderr even when it is not a terminal");
    if (!spec.examples.empty()) sub->footer(spec.examples);
    runners.emplace_back(sub, spec.setup(*sub));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "gsashape: " << first_line(e.what()) << " (see 'gsashape --help')\n";
    return kExitUsage;
  }

  try {
    const AppConfig config =
        common.config_path.empty() ? AppConfig() : AppConfig::load(common.config_path);
    const bool progress = common.progress || isatty(STDERR_FILENO) == 1;
    Context ctx{config, common.json, progress, std::cout, std::cerr, common.config_path};
    for (auto& [sub, runner] : runners) {
      if (sub->parsed()) {
        const int code = runner(ctx);
        std::cout.flush();
        return code;
      }
    }
    std::cerr << "gsashape: a subcommand is required: expected one of";
    for (const auto& spec : commands) std::cerr << " " << spec.name;
    std::cerr << " (see 'gsashape --help')\n";
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << "gsashape: " << first_line(e.what()) << "\n";
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    std::cerr << "gsashape: " << first_line(e.what()) << "\n";
    return kExitUsage;
  } catch (const ComputationError& e) {
    std::cerr << "gsashape: computation failed: " << first_line(e.what()) << "\n";
    return kExitComputationFailed;
  } catch (const std::exception& e) {
    std::cerr << "gsashape: internal error: " << first_line(e.what()) << "\n";
    return kExitComputationFailed;
  }
}

}  // namespace gsashape::app
