#include "apps/cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "uq/format.hpp"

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

// Edit distance, for "did you mean" on a misspelt command or flag.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The closest of `names` to `word`, if close enough to be a typo (a third of
// its letters, at least 2 edits), else "".
std::string nearest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  return best;
}

// Every option that takes a value rejects an empty one: `--mass ""` must not
// silently mean the default.
void reject_empty_values(CLI::App& sub) {
  const CLI::Validator non_empty(
      [](std::string& value) {
        return value.empty() ? std::string(
                                   "empty value: expected a value (omit the flag for "
                                   "the default)")
                             : std::string();
      },
      "");
  // CLI11 reads "0x10" as 16 for a number flag; the house reads numbers in
  // decimal only (uq::parse_number, which every LO:HI, spec and CSV cell uses).
  const CLI::Validator decimal(
      [](std::string& value) {
        const bool hex =
            value.find("0x") != std::string::npos || value.find("0X") != std::string::npos;
        return hex ? "\"" + value + "\": expected a decimal number, not hexadecimal"
                   : std::string();
      },
      "");
  for (CLI::Option* o : sub.get_options()) {
    if (o->get_type_size_max() > 0) o->check(non_empty);
    const std::string type = o->get_type_name();
    if (type == "INT" || type == "UINT" || type == "FLOAT") o->check(decimal);
  }
}

// CLI11's "Could not convert: --samples = 1e4" as the house's one line naming
// the flag, the value and what was expected.
std::string conversion_message(const std::string& what, CLI::App& app) {
  const std::string prefix = "Could not convert: ";
  if (what.rfind(prefix, 0) != 0) return what;
  const std::string rest = what.substr(prefix.size());
  const auto eq = rest.find(" = ");
  if (eq == std::string::npos) return what;
  const std::string name = rest.substr(0, eq), value = rest.substr(eq + 3);
  // The type of the flag in the command being parsed: "--mass" is LO:HI text
  // in paper but a number in simulate.
  std::string type;
  for (const bool parsed_only : {true, false}) {
    for (CLI::App* sub : app.get_subcommands({})) {
      if (parsed_only && !sub->parsed()) continue;
      for (const CLI::Option* o : sub->get_options()) {
        if (o->check_name(name) && type.empty()) type = o->get_type_name();
      }
    }
  }
  std::string expected = "a value of type " + type;
  if (type == "INT" || type == "UINT") {
    expected = type == "UINT" ? "a non-negative integer" : "an integer";
    // "1e4" is a number, just not an integer literal: say how to write it.
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    const bool literal = value.find_first_of(".eE") != std::string::npos;
    if (literal && end != value.c_str() && *end == '\0' && std::isfinite(v) && v == std::floor(v) &&
        v >= (type == "UINT" ? 0.0 : -9.2e18) && v < 9.2e18) {
      expected += " written in digits (" + std::to_string(static_cast<long long>(v)) + ")";
    }
  } else if (type == "FLOAT") {
    expected = "a number";
  }
  return name + " = \"" + value + "\": expected " + expected;
}

// An unknown flag or argument, with the nearest flag of the subcommand.
std::string extras_message(const std::string& what, CLI::App& app) {
  const auto colon = what.find(": ");
  if (colon == std::string::npos) return what;
  // CLI11 lists the extras last first ("0.5 --mas"): find the one that is a flag.
  std::string flag;
  std::istringstream words(what.substr(colon + 2));
  for (std::string w; words >> w;) {
    if (w.rfind("--", 0) == 0) flag = w.substr(0, w.find('='));
  }
  if (flag.empty()) return what;
  for (CLI::App* sub : app.get_subcommands({})) {
    if (!sub->parsed()) continue;
    std::vector<std::string> names;
    for (const CLI::Option* o : sub->get_options()) {
      for (const auto& n : o->get_lnames()) names.push_back("--" + n);
    }
    const std::string guess = nearest(flag, names);
    if (!guess.empty()) {
      return "unknown flag '" + flag + "' for '" + sub->get_name() + "': did you mean '" + guess +
             "'?";
    }
  }
  return what;
}

}  // namespace

CommandRegistrar::CommandRegistrar(CommandSpec spec) { registry().push_back(std::move(spec)); }

void warn_deprecated(const Context& ctx, bool used, const std::string& old_name,
                     const std::string& new_name) {
  if (!used) return;
  ctx.err << "gsashape: warning: " << old_name << " is deprecated: use " << new_name
          << " (the old name goes in the next release)\n";
}

double parse_double(const std::string& field, const std::string& text) {
  try {
    return uq::parse_number(field, text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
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
    reject_empty_values(*sub);
  }

  // A first word that is no command: name the nearest one (CLI11 would only
  // say the argument was not expected).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::vector<std::string> names;
    for (const auto& spec : commands) names.push_back(spec.name);
    if (std::find(names.begin(), names.end(), word) == names.end()) {
      const std::string guess = nearest(word, names);
      std::cerr << "gsashape: unknown command '" << word << "': "
                << (guess.empty() ? "expected one of" : "did you mean '" + guess + "'? Commands:");
      for (const auto& n : names) std::cerr << " " << n;
      std::cerr << " (see 'gsashape --help')\n";
      return kExitUsage;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ConversionError& e) {
    std::cerr << "gsashape: " << first_line(conversion_message(e.what(), app)) << "\n";
    return kExitUsage;
  } catch (const CLI::ExtrasError& e) {
    std::cerr << "gsashape: " << first_line(extras_message(e.what(), app))
              << " (see 'gsashape --help')\n";
    return kExitUsage;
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
        // A result nobody received is a failure: `gsashape simulate --json >
        // /dev/full` must not exit 0.
        errno = 0;
        std::cout.flush();
        if (!std::cout) {
          const int e = errno;
          std::cerr << "gsashape: writing the result to stdout failed"
                    << (e != 0 ? std::string(": ") + std::strerror(e) : std::string()) << "\n";
          return kExitComputationFailed;
        }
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
  } catch (const OutputError& e) {
    std::cerr << "gsashape: " << first_line(e.what()) << "\n";
    return kExitComputationFailed;
  } catch (const std::bad_alloc&) {
    // Every size a user sets is bounded before it is allocated; this is the
    // machine running out for a size within the bounds.
    std::cerr << "gsashape: out of memory: the run needs more memory than is available\n";
    return kExitComputationFailed;
  } catch (const std::exception& e) {
    std::cerr << "gsashape: internal error: " << first_line(e.what()) << "\n";
    return kExitComputationFailed;
  }
}

}  // namespace gsashape::app
