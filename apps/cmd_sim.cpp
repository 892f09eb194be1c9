// Placeholder until the sim subcommand lands (replaced by its owner).
#include <iostream>

#include "commands.hpp"

namespace liuw::apps {

void add_sim_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("sim", "(not built yet)");
  cmd->callback([&exit_code]() {
    std::cerr << "liuw sim: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace liuw::apps
