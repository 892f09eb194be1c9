// `liuw run` end to end on a short simulated drive (scenarios/test_short.yaml: 27 s, 6 m next to the anchors):
// every output file is written and valid, the trajectory follows the simulator's exact ground truth, the
// ablations run, and bad invocations fail with a message.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "liuw/io/writers.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kLiuw = std::string(LIUW_BINARY_DIR) + "/apps/liuw";

struct Result {
  int code;
  std::string output;
};

Result sh(const std::string& cmd) {
  std::array<char, 4096> buf{};
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, ""};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WEXITSTATUS(st), out};
}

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
