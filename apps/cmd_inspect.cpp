// `liuw inspect BAG [--write-config FILE]`: what a bag holds and how liuw reads it (io/include/liuw/io/inspect.hpp),
// and a starter config for it. Any container `liuw run` reads; docs/inputs.md shows the output on real bags.
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "liuw/io/config_yaml.hpp"
#include "liuw/io/inspect.hpp"

namespace liuw::apps {
namespace {

struct InspectArgs {
  std::string bag, write_config;
  size_t max_clouds = 200;
  double max_seconds = 0.0;
};

int run_inspect(const InspectArgs& a) {
  io::InspectOptions opt;
  opt.max_clouds = a.max_clouds;
  opt.max_seconds = a.max_seconds;
  io::Inspection ins;
  try {
    ins = io::inspect_bag(a.bag, opt);
  } catch (const std::exception& e) {
    std::cerr << "liuw inspect: error: " << e.what() << "\n";
    return 1;
  }
  std::cout << io::format_inspection(ins);
  if (!a.write_config.empty()) {
    std::vector<std::string> chosen;
    const std::string yaml = io::starter_config(ins, &chosen);
    try {
      io::parse_config(yaml, a.write_config);  // what it writes must read back
    } catch (const std::exception& e) {
      std::cerr << "liuw inspect: error: the starter config does not parse (a bug): " << e.what() << "\n";
      return 1;
    }
    std::ofstream out(a.write_config);
    out << yaml;
    out.close();
    if (!out) {
      std::cerr << "liuw inspect: error: cannot write " << a.write_config << "\n";
      return 1;
    }
    std::cout << "starter config written to " << a.write_config << ":";
    for (const std::string& c : chosen) std::cout << "\n  " << c;
    std::cout << "\n  complete every \"GIVE:\" comment (extrinsics, start pose, anchors, noise) before `liuw run`\n";
  }
  if (!ins.read_error.empty()) {
    std::cerr << "liuw inspect: error: " << ins.read_error << " (the report covers what was read)\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_inspect_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<InspectArgs>();
  auto* cmd = app.add_subcommand("inspect",
                                 "What a bag holds (topics, cloud layout and time field, IMU units and rest "
                                 "noise, UWB anchors) and a starter config for it");
  cmd->add_option("bag", args->bag, "ROS1 .bag, .mcap, rosbag2 folder or .db3")->required();
  cmd->add_option("--write-config", args->write_config,
                  "write a starter config: one topic per role, every detected setting, comments for the rest");
  cmd->add_option("--max-clouds", args->max_clouds, "clouds decoded per topic, spread over the bag")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-seconds", args->max_seconds, "read only the first S seconds of the bag")
      ->check(CLI::PositiveNumber);
  cmd->callback([args, &exit_code]() { exit_code = run_inspect(*args); });
}

}  // namespace liuw::apps
