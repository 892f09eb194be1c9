// `liuw eval EST --gt GT ...`: thin CLI11 wrapper around liuw::eval::run_eval (eval/src/run_eval.cpp), and
// `liuw eval --scans scans.csv --gt GT [--scans ... --gt ...]`: the filter's consistency (eval/src/consistency.cpp),
// pooled over the runs given.
#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "liuw/eval/consistency.hpp"
#include "liuw/eval/run_eval.hpp"

namespace liuw::apps {
namespace {

struct ConsistencyOptions {
  std::vector<std::string> scans, gts;
  std::string csv;
};

int run_consistency(const ConsistencyOptions& o, bool json, std::ostream& out, std::ostream& err) {
  if (o.scans.size() != o.gts.size()) {
    err << "liuw eval: error: give one --gt per --scans (" << o.scans.size() << " --scans, " << o.gts.size()
        << " --gt)\n";
    return 1;
  }
  if (!o.csv.empty() && o.scans.size() != 1) {
    err << "liuw eval: error: --consistency-csv writes one run: give a single --scans\n";
    return 1;
  }
  try {
    std::vector<eval::ConsistencyResult> runs;
    for (std::size_t i = 0; i < o.scans.size(); ++i)
      runs.push_back(eval::evaluate_consistency(o.scans[i], eval::read_tum(o.gts[i])));
    const eval::ConsistencyResult r = runs.size() == 1 ? runs[0] : eval::pool(runs);
    if (!o.csv.empty()) eval::write_consistency_csv(r, o.csv);
    out << (json ? eval::consistency_json(r) + "\n" : eval::format_consistency(r));
  } catch (const std::exception& e) {
    err << "liuw eval: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("eval", "APE / RPE (evo's conventions), the paper's TotalErr / AvgErr, and the "
                                         "filter's consistency (--scans)");
  auto options = std::make_shared<eval::EvalOptions>();
  auto cons = std::make_shared<ConsistencyOptions>();
  auto format = std::make_shared<std::string>("tum");
  auto align = std::make_shared<std::string>("none");
  auto unit = std::make_shared<std::string>("f");
  cmd->add_option("EST", options->est_path, "estimated trajectory (TUM or KITTI)");
  cmd->add_option("--gt", cons->gts, "ground-truth trajectory, same format (with --scans: one per --scans)")->required();
  cmd->add_option("--scans", cons->scans,
                  "consistency of a run's scans.csv against --gt (repeat both for several runs: pooled)");
  cmd->add_option("--consistency-csv", cons->csv, "with one --scans: write the per-scan errors and sigmas here");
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
  cmd->callback([options, cons, format, align, unit, &exit_code]() {
    if (options->est_path.empty() && cons->scans.empty()) {
      std::cerr << "liuw eval: error: give an estimated trajectory EST, or --scans scans.csv\n";
      exit_code = 1;
      return;
    }
    if (!cons->scans.empty()) {
      exit_code = run_consistency(*cons, options->json, std::cout, std::cerr);
      if (exit_code != 0 || options->est_path.empty()) return;
    } else if (cons->gts.size() != 1) {
      std::cerr << "liuw eval: error: give one --gt for EST\n";
      exit_code = 1;
      return;
    }
    options->gt_path = cons->gts.front();
    options->format = (*format == "kitti") ? eval::TrajectoryFormat::kKitti : eval::TrajectoryFormat::kTum;
    const std::map<std::string, eval::AlignMode> modes{
        {"none", eval::AlignMode::kNone}, {"se3", eval::AlignMode::kSe3}, {"sim3", eval::AlignMode::kSim3}};
    options->align = modes.at(*align);
    options->delta_unit = (*unit == "m") ? eval::DeltaUnit::kMeters : eval::DeltaUnit::kFrames;
    exit_code = eval::run_eval(*options, std::cout, std::cerr);
  });
}

}  // namespace liuw::apps
