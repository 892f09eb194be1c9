// `liuw eval EST --gt GT ...`: thin CLI11 wrapper around liuw::eval::run_eval (eval/src/run_eval.cpp).
#include <iostream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "liuw/eval/run_eval.hpp"

namespace liuw::apps {

void add_eval_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("eval", "APE / RPE (evo's conventions) and the paper's TotalErr / AvgErr");
  auto options = std::make_shared<eval::EvalOptions>();
  auto format = std::make_shared<std::string>("tum");
  auto align = std::make_shared<std::string>("none");
  auto unit = std::make_shared<std::string>("f");
  cmd->add_option("EST", options->est_path, "estimated trajectory (TUM or KITTI)")->required();
  cmd->add_option("--gt", options->gt_path, "ground-truth trajectory, same format")->required();
  cmd->add_option("--points", options->points_path, "control points CSV 't,x,y,z' for TotalErr / AvgErr");
  cmd->add_option("--format", *format, "trajectory format")->check(CLI::IsMember({"tum", "kitti"}))
      ->capture_default_str();
  cmd->add_option("--align", *align, "Umeyama alignment of the estimate onto the ground truth")
      ->check(CLI::IsMember({"none", "se3", "sim3"}))->capture_default_str();
  cmd->add_option("--delta", options->delta, "RPE delta")->capture_default_str();
  cmd->add_option("--delta-unit", *unit, "RPE delta unit: m (path length) or f (frames)")
      ->check(CLI::IsMember({"m", "f"}))->capture_default_str();
  cmd->add_option("--t-max-diff", options->t_max_diff, "max. time difference for association [s]")
      ->capture_default_str();
  cmd->add_option("--max-distance", options->max_distance,
                  "evaluate only the first D metres of ground-truth path, from the first associated pose (0: all)")
      ->capture_default_str();
  cmd->add_flag("--json", options->json, "print one JSON object instead of the table");
  cmd->callback([options, format, align, unit, &exit_code]() {
    options->format = (*format == "kitti") ? eval::TrajectoryFormat::kKitti : eval::TrajectoryFormat::kTum;
    const std::map<std::string, eval::AlignMode> modes{
        {"none", eval::AlignMode::kNone}, {"se3", eval::AlignMode::kSe3}, {"sim3", eval::AlignMode::kSim3}};
    options->align = modes.at(*align);
    options->delta_unit = (*unit == "m") ? eval::DeltaUnit::kMeters : eval::DeltaUnit::kFrames;
    exit_code = eval::run_eval(*options, std::cout, std::cerr);
  });
}

}  // namespace liuw::apps
