// gsashape config: prints every configuration key with its value (the
// defaults, or the defaults overridden by --config FILE), as TOML to start a
// config file from, or as JSON.
#include <ostream>
#include <sstream>

#include <toml++/toml.h>

#include "apps/cli.hpp"

namespace gsashape::app::cmd_config {
namespace {

Runner setup(CLI::App&) {
  return [](const Context& ctx) {
    // Loading the file (done before this runs) has already rejected unknown
    // keys and wrong types, so what is printed is exactly what commands use.
    const std::string text = AppConfig::effective_toml(ctx.config_path);
    if (ctx.json) {
      std::ostringstream os;
      os << toml::json_formatter{toml::parse(text)};
      ctx.out << os.str() << "\n";
    } else {
      ctx.out << "# gsashape configuration"
              << (ctx.config_path.empty() ? " (defaults)" : " (" + ctx.config_path + ")")
              << ". Units and meanings: docs/configuration.md\n"
              << text;
    }
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{{"config", "Print every configuration key with its value (TOML)",
                             "Examples:\n"
                             "  gsashape config > my.toml           # start a config file\n"
                             "  gsashape config --config my.toml    # check it, see the result\n",
                             90, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_config
