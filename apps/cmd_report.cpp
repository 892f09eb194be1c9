// Placeholder until the report subcommand lands (replaced by its owner).
#include <iostream>

#include "commands.hpp"

namespace liuw::apps {

void add_report_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("report", "(not built yet)");
  cmd->callback([&exit_code]() {
    std::cerr << "liuw report: not built yet\n";
    exit_code = 2;
  });
}

}  // namespace liuw::apps
