// `liuw report DIR... [--out REPORT_DIR] [--gt GT] [--points CP]`: thin CLI11 wrapper around
// liuw::eval::run_report (eval/src/report.cpp). Figures come from scripts/report.py run with /usr/bin/python3.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "liuw/core/uwb_zones.hpp"
#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/report.hpp"
#include "liuw/io/config_yaml.hpp"

#ifndef LIUW_SOURCE_DIR
#define LIUW_SOURCE_DIR ""
#endif

namespace liuw::apps {
namespace {

/// The anchors and the coverage zones of a run's config for its map figure (the anchors are drawn even when the
/// run had UWB off: they are where they are): every zone's sphere of eq. (18) (uwb_zones.hpp).
eval::UwbLayout uwb_layout(const std::string& config_path) {
  const Config cfg = io::load_config(config_path);
  eval::UwbLayout layout;
  for (const Anchor& a : cfg.uwb.anchors) layout.anchors.push_back({a.id, a.p_G});
  if (!cfg.uwb.anchors.empty()) {
    for (const UwbZone& z : uwb_zones(cfg.uwb)) layout.zones.push_back({z.center, z.radius});
  }
  return layout;
}

}  // namespace

void add_report_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("report", "Table II-style Markdown and paper-like figures for `liuw run` folders");
  auto options = std::make_shared<eval::ReportOptions>();
  cmd->add_option("DIR", options->run_dirs, "one or more `liuw run` output folders")->required();
  cmd->add_option("--out", options->out_dir, "report folder (default: <parent of the first DIR>/report)");
  cmd->add_option("--gt", options->gt_path, "ground truth TUM for every run (default: each run_info.json's)");
  cmd->add_option("--points", options->points_path, "control points CSV for every run (default: run_info.json's)");
  cmd->add_option("--python", options->python, "Python with matplotlib")->capture_default_str();
  cmd->add_flag("!--no-figures", options->figures, "write report.md and the plot data only");
  options->uwb_layout = uwb_layout;
  cmd->callback([options, &exit_code]() {
    if (options->figures) {
      try {
        options->script = eval::find_report_script(LIUW_SOURCE_DIR);
      } catch (const eval::EvalError& e) {
        std::cerr << "liuw report: error: " << e.what() << "\n";
        exit_code = 1;
        return;
      }
    }
    exit_code = eval::run_report(*options, std::cout, std::cerr);
  });
}

}  // namespace liuw::apps
