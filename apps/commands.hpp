// Each subcommand of `liuw` lives in its own cmd_<name>.cpp and registers itself through one function.
// The callback stores the subcommand's exit code in `exit_code`; errors are printed by the subcommand
// (naming the file, topic, field or line) and give a non-zero code.
#pragma once

#include <CLI/CLI.hpp>

namespace liuw::apps {

void add_run_command(CLI::App& app, int& exit_code);
void add_sim_command(CLI::App& app, int& exit_code);
void add_eval_command(CLI::App& app, int& exit_code);
void add_report_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);
void add_config_command(CLI::App& app, int& exit_code);
void add_inspect_command(CLI::App& app, int& exit_code);

}  // namespace liuw::apps
