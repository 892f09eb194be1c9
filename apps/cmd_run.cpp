// Placeholder until the run subcommand lands (replaced by its owner).
#include <iostream>

#include "commands.hpp"

namespace liuw::apps {

void add_run_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("run", "(not built yet)");
  cmd->callback([&exit_code]() {
    std::cerr << "liuw run: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace liuw::apps
