// Placeholder until the eval subcommand lands (replaced by its owner).
#include <iostream>

#include "commands.hpp"

namespace liuw::apps {

void add_eval_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("eval", "(not built yet)");
  cmd->callback([&exit_code]() {
    std::cerr << "liuw eval: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace liuw::apps
