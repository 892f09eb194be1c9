// What `liuw run` and liuw_node share (apps/): the progress lines without a terminal, the rest test of
// `--start`, the output folder (t_rel, run_info.json, map.pcd by temporary file and rename) and the global map.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "global_map.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/io/writers.hpp"
#include "progress.hpp"
#include "rest_check.hpp"
#include "run_output.hpp"

namespace liuw::apps {
namespace {

namespace fs = std::filesystem;
using Clock = Progress::Clock;

/// Everything written to a FILE* (a tmpfile) so far.
std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ProgressLine, FormatsRateAndEta) {
  // 40 % of 27 s after 4 s with 100 scans: 10.8 s of data, 25 scans/s, 10.8 / 4 = 2.7x, ETA 4 * 0.6 / 0.4 = 6 s.
  EXPECT_EQ(format_progress_line("liuw run", 0.4, 4.0, 100, 27.0),
            "liuw run:  40 % (10.8 of 27.0 s of data) after 4.0 s: 25.0 scans/s, 2.7x real time, ETA 6 s");
  EXPECT_EQ(format_progress_line("liuw run", 1.0, 10.0, 500, 300.0),
            "liuw run: 100 % (300.0 of 300.0 s of data) after 10.0 s: 50.0 scans/s, 30.0x real time, ETA 0 s");
}

TEST(Progress, WithoutATerminalOneLineEveryTenPercent) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  const Clock::time_point t0{};
  Progress p(f, /*tty=*/false, /*enabled=*/true, "liuw run", 27.0, t0);
  // The reader reports every 1 % (here 0.5 %), 0.1 s of wall time apart: 200 updates, 10 lines.
  for (int k = 0; k <= 200; ++k) p.update(k / 200.0, static_cast<size_t>(k), t0 + std::chrono::milliseconds(100 * k));
  p.finish();
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  const auto lines = lines_of(text);
  ASSERT_EQ(lines.size(), 10u) << text;
  EXPECT_EQ(p.lines_written(), 10u);
  for (size_t i = 0; i < lines.size(); ++i) {
    char percent[16];
    std::snprintf(percent, sizeof percent, ": %3d %%", static_cast<int>(10 * (i + 1)));
    EXPECT_NE(lines[i].find(percent), std::string::npos) << lines[i];
    EXPECT_NE(lines[i].find("scans/s"), std::string::npos);
    EXPECT_NE(lines[i].find("x real time"), std::string::npos);
    EXPECT_NE(lines[i].find("ETA"), std::string::npos);
  }
  // 10 % after 2 s (update 20) with 20 scans: 10 scans/s, 2.7 s of data in 2 s = 1.4x, ETA 18 s.
  EXPECT_EQ(lines[0], "liuw run:  10 % (2.7 of 27.0 s of data) after 2.0 s: 10.0 scans/s, 1.4x real time, ETA 18 s");
}

TEST(Progress, WithoutATerminalAtLeastOneLineAMinute) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  const Clock::time_point t0{};
  Progress p(f, false, true, "liuw run", 3600.0, t0);
  // A slow run: 1 % every 30 s of wall time up to 25 %: lines at each minute (every 2 updates), plus at 10 and 20 %.
  for (int k = 1; k <= 25; ++k) p.update(k / 100.0, 0, t0 + std::chrono::seconds(30 * k));
  const auto lines = lines_of(contents(f));
  std::fclose(f);
  // Minutes at k = 2, 4, ..., 24 (12 lines); k = 10 and 20 are both a minute and a decile: 12 lines in all.
  EXPECT_EQ(lines.size(), 12u);
  EXPECT_NE(lines.front().find("   2 %"), std::string::npos) << lines.front();
}

TEST(Progress, OnATerminalABarRedrawnInPlaceAndMessagesClearIt) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  const Clock::time_point t0{};
  Progress p(f, true, true, "liuw run", 27.0, t0);
  for (int k = 0; k <= 100; ++k) p.update(k / 100.0, static_cast<size_t>(k), t0 + std::chrono::milliseconds(100 * k));
  p.message("liuw run: warning: something");
  p.finish();
  const std::string text = contents(f);
  std::fclose(f);
  EXPECT_NE(text.find("\r[###"), std::string::npos);
  EXPECT_NE(text.find("100.0%"), std::string::npos);
  EXPECT_NE(text.find("\r\033[Kliuw run: warning: something\n"), std::string::npos);
  EXPECT_EQ(p.lines_written(), 0u);
  // Redrawn at most every 200 ms: 100 updates 100 ms apart give about 51 bars (the first, every second, the last).
  size_t bars = 0;
  for (size_t i = text.find("\r["); i != std::string::npos; i = text.find("\r[", i + 1)) ++bars;
  EXPECT_GE(bars, 50u);
  EXPECT_LE(bars, 52u);
}

TEST(Progress, DisabledWritesNothing) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Progress p(f, false, false, "liuw run", 10.0);
  for (int k = 0; k <= 10; ++k) p.update(k / 10.0, 0);
  p.finish();
  EXPECT_TRUE(contents(f).empty());
  std::fclose(f);
}

// ---- the rest test of `liuw run --start` ----

/// 200 Hz IMU: at rest (gravity + 0.005 noise) except on [move_from, move_to), where the vertical specific
/// force swings by +-0.5 m/s^2 (driving over a rough floor; the initialiser's test looks at the norm, which a
/// lateral swing hardly changes); wheel at 50 Hz: 0 at rest, 0.4 m/s while moving.
struct Recording {
  std::vector<ImuSample> imu;
  std::vector<WheelSample> wheel;
};
Recording recording(double duration, double move_from, double move_to, bool smooth_motion = false) {
  Recording r;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (int i = 0; i * 0.005 < duration; ++i) {
    ImuSample s;
    s.t = 100.0 + i * 0.005;
    s.accel = Eigen::Vector3d(noise(rng), noise(rng), 9.81 + noise(rng));
    const double tr = i * 0.005;
    if (tr >= move_from && tr < move_to && !smooth_motion) s.accel.z() += 0.5 * std::sin(2.0 * M_PI * 3.0 * tr);
    r.imu.push_back(s);
  }
  for (int i = 0; i * 0.02 < duration; ++i) {
    WheelSample w;
    w.t = 100.0 + i * 0.02;
    const double tr = i * 0.02;
    w.v_W.x() = (tr >= move_from && tr < move_to) ? 0.4 : 0.0;
    r.wheel.push_back(w);
  }
  return r;
}

TEST(RestCheck, TheInitialisersTestAtOneStart) {
  const Recording r = recording(12.0, 5.0, 10.0);
  RestTest test;  // 1 s, 0.2 m/s^2, 0.05 m/s
  const RestVerdict rest = test_rest(r.imu, r.wheel, 101.0, test);
  EXPECT_TRUE(rest.at_rest) << rest.reason;
  // 1 s at 200 Hz: the first sample 1 s after the start ends it (201 samples, 50 or 51 wheel samples, as rounding
  // puts the stamps at exactly 1 s on either side).
  EXPECT_NEAR(static_cast<double>(rest.imu_samples), 201.0, 1.0);
  EXPECT_LT(rest.accel_std, 0.02);
  EXPECT_NEAR(static_cast<double>(rest.wheel_samples), 50.5, 0.5);
  const RestVerdict moving = test_rest(r.imu, r.wheel, 6.0 + 100.0, test);
  EXPECT_FALSE(moving.at_rest);
  EXPECT_NEAR(moving.accel_std, 0.5 / std::sqrt(2.0), 0.03);  // a sine's std
  EXPECT_NE(moving.reason.find("init.max_accel_std"), std::string::npos) << moving.reason;
  const RestVerdict late = test_rest(r.imu, r.wheel, 111.5, test);
  EXPECT_FALSE(late.at_rest);
  EXPECT_NE(late.reason.find("ends"), std::string::npos) << late.reason;
}

TEST(RestCheck, CruisingSmoothlyIsCaughtByTheWheel) {
  // Constant speed on a smooth floor: the accel norm does not vary, only the wheel tells.
  const Recording r = recording(12.0, 5.0, 10.0, /*smooth_motion=*/true);
  const RestVerdict v = test_rest(r.imu, r.wheel, 106.0, RestTest{});
  EXPECT_FALSE(v.at_rest);
  EXPECT_NEAR(v.wheel_speed_max, 0.4, 1e-12);
  EXPECT_NE(v.reason.find("wheel speed"), std::string::npos) << v.reason;
  EXPECT_TRUE(test_rest(r.imu, {}, 106.0, RestTest{}).at_rest);  // without wheel data the IMU test alone
}

TEST(RestCheck, IntervalsAgreeWithTheTestAtEverySampleAndNameTheNearestRest) {
  const Recording r = recording(14.0, 5.0, 10.0);
  const RestTest test;
  const std::vector<RestInterval> rests = rest_intervals(r.imu, r.wheel, test);
  // Brute force: the direct test at every IMU stamp.
  std::vector<RestInterval> brute;
  bool open = false;
  for (const ImuSample& s : r.imu) {
    const bool rest = test_rest(r.imu, r.wheel, s.t, test).at_rest;
    if (rest && !open) brute.push_back({s.t, s.t});
    if (rest) brute.back().last_start = s.t;
    open = rest;
  }
  ASSERT_EQ(rests.size(), brute.size());
  for (size_t i = 0; i < rests.size(); ++i) {
    EXPECT_DOUBLE_EQ(rests[i].first_start, brute[i].first_start) << i;
    EXPECT_DOUBLE_EQ(rests[i].last_start, brute[i].last_start) << i;
  }
  // Two rests: from the start until 1 s before the motion at 5 s, and from the motion's end (10 s) until 1 s
  // before the data ends (14 s). The wheel turns at 5.0 s exactly: a window must end before it.
  ASSERT_EQ(rests.size(), 2u);
  EXPECT_DOUBLE_EQ(rests[0].first_start, 100.0);
  EXPECT_NEAR(rests[0].last_start, 104.0, 0.03);
  EXPECT_NEAR(rests[1].first_start, 110.0, 0.03);
  EXPECT_NEAR(rests[1].last_start, 113.0, 0.01);
  EXPECT_NEAR(*nearest_rest_start(rests, 106.0), rests[0].last_start, 1e-12);
  EXPECT_NEAR(*nearest_rest_start(rests, 108.0), rests[1].first_start, 1e-12);
  EXPECT_DOUBLE_EQ(*nearest_rest_start(rests, 102.5), 102.5);
  EXPECT_FALSE(nearest_rest_start({}, 1.0).has_value());
}

// ---- the output folder ----

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("liuw_app_support_" + std::to_string(getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

EpochResult epoch(double t, Mode mode, double x) {
  EpochResult r;
  r.t = t;
  r.mode = mode;
  r.p_G_I = Eigen::Vector3d(x, 2.0, 3.0);
  r.ms_total = 1.0 + x;
  return r;
}

TEST(RunOutput, WritesTheSameFilesAsLiuwRunWithRelativeTimes) {
  TempDir tmp;
  const fs::path dir = tmp.path / "nested" / "out";
  RunDescription d;
  d.label = "live";
  d.source = "ros";
  d.t0 = 1700000000.123456789;
  RunOutput out(dir.string(), d, 0.5, true);
  EXPECT_TRUE(fs::exists(dir / "trajectory.tum"));
  EXPECT_TRUE(fs::exists(dir / "scans.csv"));
  // Three epochs: the second changes the mode; the third has no LiDAR (no map points, no timing).
  const std::vector<Eigen::Vector3f> scan = {{0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}, {1.1f, 0.1f, 0.1f}};
  EXPECT_TRUE(out.add(epoch(1700000001.2, Mode::kLIU, 1.0), scan));
  EXPECT_TRUE(out.add(epoch(1700000001.3, Mode::kLIO, 2.0), {{5.f, 5.f, 5.f}}));
  EpochResult blackout = epoch(1700000001.4, Mode::kLIO, 3.0);
  blackout.has_lidar = false;
  EXPECT_FALSE(out.add(blackout, {{9.f, 9.f, 9.f}}));
  EXPECT_EQ(out.epochs(), 3u);
  EXPECT_EQ(out.scans(), 2u);
  EXPECT_EQ(out.map_points(), 3u);  // 0.1 and 0.2 share a 0.5 m cell
  ASSERT_EQ(out.mode_changes().size(), 2u);
  EXPECT_EQ(out.mode_changes()[1].mode, Mode::kLIO);
  EXPECT_EQ(rel_time(1700000001.3, d.t0), "1.18");
  EXPECT_EQ(rel_time(1700000001.3, std::nan("")), "1700000001.300000");

  // Rows are on disk before any save(): trajectory.tum and scans.csv are flushed per epoch.
  EXPECT_EQ(io::read_tum((dir / "trajectory.tum").string()).size(), 3u);
  std::ifstream csv(dir / "scans.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(header.rfind("t,t_rel,mode,x,y,z,", 0), 0u) << header;
  EXPECT_EQ(row.rfind("1700000001.200000,1.076543,LIU,1,2,3,", 0), 0u) << row;
  EXPECT_FALSE(fs::exists(dir / "map.pcd"));

  out.save(2.0, 1.4, false);
  EXPECT_EQ(io::read_pcd((dir / "map.pcd").string()).size(), 3u);
  auto info = eval::read_flat_json((dir / "run_info.json").string());
  EXPECT_EQ(info["label"].text, "live");
  EXPECT_EQ(info["source"].text, "ros");
  EXPECT_NEAR(info["t0"].number, 1700000000.123456789, 1e-6);
  EXPECT_NEAR(info["t_last"].number, 1700000001.4, 1e-6);
  EXPECT_EQ(info["epochs"].number, 3.0);
  EXPECT_EQ(info["scans"].number, 2.0);
  EXPECT_EQ(info["map_points"].number, 3.0);
  EXPECT_NEAR(info["median_ms"].number, 2.0, 1e-12);  // ms_total 2 and 3: nearest-rank median 2
  EXPECT_NEAR(info["realtime_factor"].number, 0.7, 1e-12);
  EXPECT_FALSE(info["completed"].boolean);
  out.add(epoch(1700000001.5, Mode::kLIO, 4.0), {{7.f, 7.f, 7.f}});
  out.save(3.0, 1.5, true);
  EXPECT_EQ(io::read_pcd((dir / "map.pcd").string()).size(), 4u);
  info = eval::read_flat_json((dir / "run_info.json").string());
  EXPECT_TRUE(info["completed"].boolean);
  EXPECT_EQ(info["epochs"].number, 4.0);
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  }
}

TEST(RunOutput, AFolderThatCannotBeCreatedIsAnErrorNamingIt) {
  TempDir tmp;
  std::ofstream(tmp.path / "file") << "x";
  try {
    RunOutput out((tmp.path / "file" / "sub").string(), RunDescription{}, 0.2, true);
    ADD_FAILURE() << "no error";
  } catch (const io::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("file/sub"), std::string::npos) << e.what();
  }
}

TEST(GlobalMap, OnePointPerCellInInsertionOrder) {
  TempDir tmp;
  const std::string path = (tmp.path / "map.pcd").string();
  GlobalMap map(1.0, path);
  map.add({{0.5f, 0.5f, 0.5f}, {0.6f, 0.6f, 0.6f}, {-0.5f, 0.5f, 0.5f}});
  map.save();
  const auto first = io::read_pcd(path);
  ASSERT_EQ(first.size(), 2u);
  map.add({{0.9f, 0.9f, 0.9f}, {10.5f, 0.5f, 0.5f}, {-0.1f, 0.5f, 0.5f}});
  EXPECT_EQ(map.size(), 3u);
  map.save();
  const auto points = io::read_pcd(path);
  ASSERT_EQ(points.size(), 3u);  // the first of each of the cells (0,0,0), (-1,0,0), (10,0,0)
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(points[i], first[i]);  // a prefix stays a prefix
  EXPECT_EQ(points[2], Eigen::Vector3f(10.5f, 0.5f, 0.5f));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

}  // namespace
}  // namespace liuw::apps
