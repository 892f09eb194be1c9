// `liuw`: LiDAR-Inertial-UWB-Wheel odometry for underground mines. One subcommand per file (cmd_*.cpp).
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"liuw: LiDAR-Inertial-UWB-Wheel odometry for GPS-denied mines and tunnels"};
  app.require_subcommand(1);
  int exit_code = 0;
  liuw::apps::add_run_command(app, exit_code);
  liuw::apps::add_sim_command(app, exit_code);
  liuw::apps::add_eval_command(app, exit_code);
  liuw::apps::add_report_command(app, exit_code);
  liuw::apps::add_bench_command(app, exit_code);
  liuw::apps::add_config_command(app, exit_code);
  liuw::apps::add_inspect_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "liuw: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
