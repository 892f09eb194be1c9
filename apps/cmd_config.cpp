// `liuw config [FILE] [--markdown | --defaults]`: checks a config file (every error names file, key and line),
// prints it with every default filled in, prints the built-in defaults, or the key reference of docs/config.md.
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::apps {
namespace {

struct ConfigOptions {
  std::string file;
  bool markdown = false, defaults = false;
};

int run(const ConfigOptions& o) {
  if (o.markdown) {
    std::cout << io::config_reference_markdown();
    return 0;
  }
  if (o.defaults) {
    std::cout << io::to_yaml(Config{});
    return 0;
  }
  if (o.file.empty()) {
    std::cerr << "liuw config: error: give a config FILE to check, or --defaults, or --markdown\n";
    return 1;
  }
  try {
    std::cout << io::to_yaml(io::load_config(o.file));
  } catch (const std::exception& e) {
    std::cerr << "liuw config: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_config_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ConfigOptions>();
  auto* cmd = app.add_subcommand("config", "Check a config file and print it complete; print the defaults or the key reference");
  cmd->add_option("FILE", opt->file, "config file to check (printed with every key, defaults filled in)");
  cmd->add_flag("--markdown", opt->markdown, "print the key reference (docs/config.md's tables)");
  cmd->add_flag("--defaults", opt->defaults, "print the built-in defaults as YAML");
  cmd->callback([opt, &exit_code]() { exit_code = run(*opt); });
}

}  // namespace liuw::apps
