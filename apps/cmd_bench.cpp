// Placeholder until the bench subcommand lands (replaced by its owner).
#include <iostream>

#include "commands.hpp"

namespace liuw::apps {

void add_bench_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("bench", "(not built yet)");
  cmd->callback([&exit_code]() {
    std::cerr << "liuw bench: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace liuw::apps
