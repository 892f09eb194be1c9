// `liuw run` end to end on a short simulated drive (scenarios/test_short.yaml: 27 s, 6 m next to the anchors):
// every output file is written and valid, the trajectory follows the simulator's exact ground truth, the
// ablations run, and bad invocations fail with a message.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "liuw/io/config_yaml.hpp"
#include "liuw/io/writers.hpp"
#include "shell.hpp"

namespace fs = std::filesystem;

namespace {

using namespace liuw::test;  // NOLINT(google-build-using-namespace): kLiuw, sh, Result, read_file (shell.hpp)

class RunShort : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("liuw_run_test_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    const Result r = sh(kLiuw + " sim test_short --out " + (*dir_ / "sim").string() + " --quiet");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* RunShort::dir_ = nullptr;

/// Position error of each estimated pose against the nearest ground-truth pose (200 Hz).
std::vector<double> errors(const std::vector<liuw::io::TumPose>& est, const std::vector<liuw::io::TumPose>& gt) {
  std::vector<double> e;
  size_t j = 0;
  for (const auto& p : est) {
    while (j + 1 < gt.size() && std::abs(gt[j + 1].t - p.t) <= std::abs(gt[j].t - p.t)) ++j;
    e.push_back((p.p_G_I - gt[j].p_G_I).norm());
  }
  return e;
}

}  // namespace

TEST_F(RunShort, FullSystemFollowsGroundTruth) {
  const fs::path out = *dir_ / "full";
  const Result r = sh(kLiuw + " run " + (*dir_ / "sim/data.bag").string() + " --out " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("real-time factor"), std::string::npos);
  for (const char* f : {"trajectory.tum", "scans.csv", "map.pcd", "run_info.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto est = liuw::io::read_tum((out / "trajectory.tum").string());
  const auto gt = liuw::io::read_tum((*dir_ / "sim/groundtruth.tum").string());
  ASSERT_GT(est.size(), 200u);  // ~259 scans in 27 s at 10 Hz
  const auto e = errors(est, gt);
  double worst = 0.0, sum = 0.0;
  for (double v : e) {
    ASSERT_TRUE(std::isfinite(v));
    worst = std::max(worst, v);
    sum += v;
  }
  // LIU mode next to the anchors: centimetres (measured 2 cm mean, 4.5 cm max).
  EXPECT_LT(sum / static_cast<double>(e.size()), 0.05);
  EXPECT_LT(worst, 0.15);
  EXPECT_GT(liuw::io::read_pcd((out / "map.pcd").string()).size(), 1000u);
  // Every scan row has the mode LIU after the first scans (inside the UWB sphere).
  std::ifstream csv(out / "scans.csv");
  std::string line;
  std::getline(csv, line);
  int liu = 0, rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    if (line.find(",LIU,") != std::string::npos) ++liu;
  }
  EXPECT_EQ(rows, static_cast<int>(est.size()));
  EXPECT_GT(liu, rows - 5);
}

TEST_F(RunShort, AblationsRunAndEvalReadsTheirOutput) {
  for (const std::string flags : {"--no-uwb", "--no-wheel", "--no-uwb --no-wheel"}) {
    const fs::path out = *dir_ / ("abl" + std::to_string(flags.size()));
    const Result r = sh(kLiuw + " run " + (*dir_ / "sim/data.bag").string() + " --out " + out.string() + " -q " + flags);
    ASSERT_EQ(r.code, 0) << flags << "\n" << r.output;
    const Result ev = sh(kLiuw + " eval " + (out / "trajectory.tum").string() + " --gt " +
                         (*dir_ / "sim/groundtruth.tum").string() + " --points " +
                         (*dir_ / "sim/control_points.csv").string() + " --json");
    ASSERT_EQ(ev.code, 0) << ev.output;
    EXPECT_NE(ev.output.find("\"avg_err\""), std::string::npos);
    std::ifstream info(out / "run_info.json");
    std::stringstream ss;
    ss << info.rdbuf();
    EXPECT_NE(ss.str().find(flags == "--no-uwb" ? "w/o UWB" : flags == "--no-wheel" ? "w/o wheel" : "w/o both"),
              std::string::npos);
  }
}

// LiDAR-inertial odometry alone (the LIO mode, no UWB, no wheel) over the first 5 m, and `liuw eval --max-distance`
// against the same figure computed here from the files (nearest ground-truth pose, path length summed at 200 Hz).
TEST_F(RunShort, LioAloneOverTheFirstMetresAndEvalMaxDistance) {
  const fs::path out = *dir_ / "lio";
  const std::string gt_path = (*dir_ / "sim/groundtruth.tum").string();
  const Result r = sh(kLiuw + " run " + (*dir_ / "sim/data.bag").string() + " --out " + out.string() +
                      " -q --no-map --no-uwb --no-wheel");
  ASSERT_EQ(r.code, 0) << r.output;
  const Result ev = sh(kLiuw + " eval " + (out / "trajectory.tum").string() + " --gt " + gt_path + " --max-distance 5");
  ASSERT_EQ(ev.code, 0) << ev.output;
  EXPECT_NE(ev.output.find("within the first 5 m of ground-truth path"), std::string::npos) << ev.output;
  std::istringstream table(ev.output.substr(ev.output.find("\nAPE ") + 1));
  std::string name;
  size_t n = 0;
  double rmse, mean, median, stddev, min, max;
  table >> name >> n >> rmse >> mean >> median >> stddev >> min >> max;
  ASSERT_TRUE(table) << ev.output;

  const auto est = liuw::io::read_tum((out / "trajectory.tum").string());
  const auto gt = liuw::io::read_tum(gt_path);
  const auto e = errors(est, gt);
  size_t j = 0, kept = 0;
  double path = 0.0, worst = 0.0;
  while (j + 1 < gt.size() && gt[j + 1].t <= est.front().t + 1e-9) ++j;
  for (size_t k = 0; k < est.size(); ++k) {
    for (; j + 1 < gt.size() && gt[j + 1].t <= est[k].t + 1e-9; ++j) path += (gt[j + 1].p_G_I - gt[j].p_G_I).norm();
    if (path > 5.0) break;
    worst = std::max(worst, e[k]);
    ++kept;
  }
  EXPECT_GT(kept, 50u);
  EXPECT_LT(kept, est.size());  // test_short drives 6 m: the cut is inside
  EXPECT_NEAR(static_cast<double>(n), static_cast<double>(kept), 2.0);
  EXPECT_NEAR(max, worst, 0.002);
  // Structured outer tunnel, 5 m of LIO from a surveyed start: centimetres (measured 3.4 cm max).
  EXPECT_LT(max, 0.06);
}

TEST_F(RunShort, BadInvocationsFailWithAMessage) {
  Result r = sh(kLiuw + " run /nonexistent/x.bag --out " + (*dir_ / "bad").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("/nonexistent/x.bag"), std::string::npos);
  std::ofstream(*dir_ / "bad.yaml") << "lidar:\n  blind: 0.5\n  no_such_key: 3\n";
  r = sh(kLiuw + " run " + (*dir_ / "sim/data.bag").string() + " --config " + (*dir_ / "bad.yaml").string() +
         " --out " + (*dir_ / "bad").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("lidar.no_such_key"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(":3"), std::string::npos) << r.output;  // the line
}

namespace {

/// The bag's first message time and a copy of the messages with bag time in [t0 + from, t0 + to], made here
/// with rosbag directly (what `rosbag filter` does), independently of liuw's reader.
double cut_bag(const fs::path& in, const fs::path& out, double from, double to) {
  rosbag::Bag src(in.string(), rosbag::bagmode::Read);
  rosbag::View all(src);
  const double t0 = all.getBeginTime().toSec();
  rosbag::Bag dst(out.string(), rosbag::bagmode::Write);
  for (const rosbag::MessageInstance& m : all) {
    const double t = m.getTime().toSec();
    if (t >= t0 + from && t <= t0 + to) dst.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
  }
  return t0;
}

}  // namespace

// `liuw run --start S --duration D` gives the same trajectory, bit for bit, as a run on a bag cut to that window
// (the start pose not surveyed and the UWB off, as --start > 0 says); t_rel counts from the full bag's first
// message. S and D are chosen between message stamps (IMU 200 Hz, wheel 50 Hz, LiDAR 10 Hz).
TEST_F(RunShort, WindowEqualsARunOnACutOfTheBag) {
  const fs::path bag = *dir_ / "sim/data.bag";
  const double start = 1.0013, duration = 14.0017;
  const double t0 = cut_bag(bag, *dir_ / "cut.bag", start, start + duration);
  liuw::Config cfg = liuw::io::load_config((*dir_ / "sim/config.yaml").string());
  ASSERT_TRUE(cfg.init.p_G_I.has_value());  // the simulator surveys the start
  cfg.init.p_G_I.reset();
  cfg.init.yaw_deg.reset();
  cfg.uwb.enabled = false;
  liuw::io::save_config(cfg, (*dir_ / "cut.yaml").string());

  const Result cut = sh(kLiuw + " run " + (*dir_ / "cut.bag").string() + " --config " + (*dir_ / "cut.yaml").string() +
                        " --out " + (*dir_ / "cut").string() + " -q --no-map");
  ASSERT_EQ(cut.code, 0) << cut.output;
  const Result win = sh(kLiuw + " run " + bag.string() + " --out " + (*dir_ / "window").string() +
                        " --no-map --start 1.0013 --duration 14.0017");
  ASSERT_EQ(win.code, 0) << win.output;
  EXPECT_NE(win.output.find("init.p_G_I and init.yaw_deg are the surveyed pose at the bag's start"), std::string::npos)
      << win.output;
  EXPECT_NE(win.output.find("UWB not used"), std::string::npos) << win.output;
  EXPECT_NE(win.output.find("window 1.001 .. 15.003 s"), std::string::npos) << win.output;

  const std::string tum_cut = read_file(*dir_ / "cut/trajectory.tum");
  const std::string tum_win = read_file(*dir_ / "window/trajectory.tum");
  EXPECT_GT(std::count(tum_win.begin(), tum_win.end(), '\n'), 100);  // ~13 s of scans after the 1 s initialisation
  EXPECT_EQ(tum_win, tum_cut);
  const auto est = liuw::io::read_tum((*dir_ / "window/trajectory.tum").string());
  ASSERT_FALSE(est.empty());
  EXPECT_GE(est.front().t, t0 + start);
  EXPECT_LE(est.back().t, t0 + start + duration);

  // scans.csv: t_rel = t - (the full bag's first message), for every row.
  std::ifstream csv(*dir_ / "window/scans.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.rfind("t,t_rel,mode,", 0), 0u) << line;
  size_t rows = 0;
  while (std::getline(csv, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    const double t_rel = std::stod(line.substr(line.find(',') + 1));
    EXPECT_NEAR(t_rel, t - t0, 2e-6) << line;
    ++rows;
  }
  EXPECT_EQ(rows, est.size());
  const std::string info = read_file(*dir_ / "window/run_info.json");
  EXPECT_NE(info.find("\"start\": 1.0013"), std::string::npos) << info;
  EXPECT_NE(info.find("\"frame\": \"local\""), std::string::npos) << info;

  // --duration alone keeps the surveyed start (S = 0) and the UWB: the same as the cut [t0, t0 + D].
  cut_bag(bag, *dir_ / "head.bag", 0.0, 10.0031);
  const Result head = sh(kLiuw + " run " + (*dir_ / "head.bag").string() + " --config " +
                         (*dir_ / "sim/config.yaml").string() + " --out " + (*dir_ / "head").string() + " -q --no-map");
  ASSERT_EQ(head.code, 0) << head.output;
  const Result first = sh(kLiuw + " run " + bag.string() + " --out " + (*dir_ / "first").string() +
                          " -q --no-map --duration 10.0031");
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_EQ(read_file(*dir_ / "first/trajectory.tum"), read_file(*dir_ / "head/trajectory.tum"));
  EXPECT_GT(liuw::io::read_tum((*dir_ / "first/trajectory.tum").string()).size(), 80u);
}

// A window that does not begin at rest stops with an error that says so and names the nearest rest; the start it
// suggests works. test_short stands still for 3 s, then drives.
TEST_F(RunShort, WindowNotBeginningAtRestFailsNamingTheNearestRest) {
  const fs::path bag = *dir_ / "sim/data.bag";
  const Result r = sh(kLiuw + " run " + bag.string() + " --out " + (*dir_ / "moving").string() + " --start 10");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--start 10.00 s: the robot is not at rest there (wheel speed up to"), std::string::npos)
      << r.output;
  // (sscanf, not std::regex: in the ASan+UBSan build GCC 12 warns inside <regex>, and -Werror stops the build)
  const size_t at = r.output.find("The nearest rest is 0.00 .. ");
  ASSERT_NE(at, std::string::npos) << r.output;
  double rest_end = 0.0, suggested = 0.0;
  char start_text[32] = {0};
  ASSERT_EQ(std::sscanf(r.output.c_str() + at, "The nearest rest is 0.00 .. %lf s: use --start %31[0-9.]", &rest_end,
                        start_text),
            2)
      << r.output;
  suggested = std::stod(start_text);
  EXPECT_GE(rest_end, 3.0);  // still for the first 3 s (the start of the ramp is still slower than a rest)
  EXPECT_LT(rest_end, 4.0);
  EXPECT_NEAR(suggested, rest_end - 1.0, 0.011);  // init.stationary_time = 1 s before the rest ends
  const Result ok = sh(kLiuw + " run " + bag.string() + " --out " + (*dir_ / "suggested").string() + " -q --no-map --start " +
                       start_text);
  EXPECT_EQ(ok.code, 0) << ok.output;
  const Result past = sh(kLiuw + " run " + bag.string() + " --out " + (*dir_ / "past").string() + " --start 60");
  EXPECT_NE(past.code, 0);
  EXPECT_NE(past.output.find("past the end"), std::string::npos) << past.output;
}

// Without a terminal (popen here, like CI or `| tee`) the progress is one line per 10 % with rate and ETA, no
// carriage returns; times in the log are seconds after the first message, printed once in full.
TEST_F(RunShort, ProgressWithoutATerminalIsOneLinePerTenPercent) {
  const Result r = sh(kLiuw + " run " + (*dir_ / "sim/data.bag").string() + " --out " + (*dir_ / "log").string() +
                      " --no-map");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
  EXPECT_NE(r.output.find("t0 = 1700000000.000000000 (first message)"), std::string::npos) << r.output;
  // "liuw run:  40 % (10.8 of 27.0 s of data) after 4.1 s: 25.4 scans/s, 2.6x real time, ETA 6 s"
  std::vector<int> percents;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    int percent = 0, eta = 0, end = 0;
    double data = 0, after = 0, rate = 0, rtf = 0;
    if (std::sscanf(line.c_str(), "liuw run: %d %% (%lf of 27.0 s of data) after %lf s: %lf scans/s, %lfx real time, "
                    "ETA %d s%n", &percent, &data, &after, &rate, &rtf, &eta, &end) == 6 &&
        static_cast<size_t>(end) == line.size()) {
      percents.push_back(percent);
      EXPECT_NEAR(data, 0.27 * percent, 0.3) << line;
    }
  }
  ASSERT_EQ(percents.size(), 10u) << r.output;
  for (size_t i = 0; i < percents.size(); ++i) {
    EXPECT_GE(percents[i], static_cast<int>(10 * (i + 1))) << r.output;
    EXPECT_LT(percents[i], static_cast<int>(10 * (i + 2))) << r.output;
  }
  EXPECT_EQ(percents.back(), 100);
  const size_t mode = r.output.find("liuw run: mode LIU from t = ");
  ASSERT_NE(mode, std::string::npos) << r.output;
  double t_mode = -1.0;
  char tail[8] = {0};
  EXPECT_EQ(std::sscanf(r.output.c_str() + mode, "liuw run: mode LIU from t = %lf s a%1s", &t_mode, tail), 2) << r.output;
  EXPECT_GT(t_mode, 0.0);
  EXPECT_LT(t_mode, 27.0);
  EXPECT_EQ(r.output.find("t=17"), std::string::npos) << r.output;  // no absolute time in the log
}
