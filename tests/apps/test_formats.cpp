// One simulated drive (8 s of scenarios/test_short.yaml) in every container `liuw sim` writes (ROS1, MCAP with
// zstd, lz4 and uncompressed chunks, rosbag2 db3; PointCloud2 and Livox CustomMsg) through `liuw run`: the
// trajectories are byte-identical, because every container carries the same message bytes and every decoder
// gives the same structs; `liuw run --start S --duration D` on every container gives the trajectory of a run on a
// copy of the bag cut to that window. Then `liuw inspect --write-config` on a copy whose topics are renamed, completed
// with what the hand-written config knows and the bag cannot tell, gives the same trajectory again; and bad bags fail
// cleanly through `liuw run` and `liuw inspect`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "container.hpp"
#include "liuw/io/config_yaml.hpp"
#include "liuw/io/source.hpp"
#include "liuw/io/writers.hpp"
#include "shell.hpp"
#include "message_sink.hpp"

namespace fs = std::filesystem;

namespace {

using namespace liuw::test;  // NOLINT(google-build-using-namespace): kLiuw, sh, Result, read_file (shell.hpp)

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class Formats : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("liuw_formats_test_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  /// Simulates 8 s of test_short into dir/name with extra `liuw sim` flags (once per name); returns the bag path.
  static std::string sim(const std::string& name, const std::string& flags, const std::string& bag) {
    const fs::path out = *dir_ / name;
    if (fs::exists(out / bag)) return (out / bag).string();
    const Result r = sh(kLiuw + " sim test_short --duration 8 --quiet --out " + out.string() + " " + flags);
    EXPECT_EQ(r.code, 0) << r.output;
    return (out / bag).string();
  }
  /// `liuw run BAG [-c CFG]` into dir/out; returns the trajectory text.
  static std::string run(const std::string& bag, const std::string& out, const std::string& config = "") {
    const fs::path o = *dir_ / out;
    const Result r =
        sh(kLiuw + " run " + bag + " -q --no-map -o " + o.string() + (config.empty() ? "" : " -c " + config));
    EXPECT_EQ(r.code, 0) << r.output;
    return read_file(o / "trajectory.tum");
  }
  static fs::path* dir_;
};
fs::path* Formats::dir_ = nullptr;

TEST_F(Formats, TheSameDriveGivesTheSameTrajectoryFromEveryContainer) {
  struct Case {
    std::string name, flags, bag;
  };
  std::vector<Case> cases = {{"mcap_zstd", "--format mcap --compression zstd", "data.mcap"},
                             {"mcap_lz4", "--format mcap --compression lz4", "data.mcap"},
                             {"mcap_none", "--format mcap --compression none", "data.mcap"},
                             {"db3", "--format db3", "data"},
                             {"livox_mcap", "--format mcap --lidar-msg livox", "data.mcap"},
                             {"livox_db3", "--format db3 --lidar-msg livox", "data"}};
  if (liuw::io::ros1_supported()) {
    cases.insert(cases.begin(), {"ros1", "--format ros1", "data.bag"});
    cases.push_back({"livox_ros1", "--format ros1 --lidar-msg livox", "data.bag"});
  }
  std::string reference;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string traj = run(sim(c.name, c.flags, c.bag), c.name + "_out");
    ASSERT_GT(std::count(traj.begin(), traj.end(), '\n'), 40) << traj.substr(0, 500);
    if (reference.empty()) {
      reference = traj;
      continue;
    }
    // Livox CustomMsg carries point times as integer ns offsets: the simulator's float offsets round-trip exactly.
    EXPECT_EQ(traj, reference) << "trajectory of " << c.name << " differs from " << cases.front().name;
  }
}

/// Copies every message of `in` whose bag time lies in [from, to] into the MCAP `out` unchanged, under new topic
/// names. The container is read whole and filtered here, independently of the readers' time windows.
void copy_bag(const std::string& in, const std::string& out, const std::map<std::string, std::string>& names,
              double from = -1e300, double to = 1e300) {
  using namespace liuw::io;
  auto c = detail::open_container(in);
  auto sink = detail::open_mcap_sink(out, McapCompression::kLz4, 1u << 20);
  std::map<std::string, int> ids;
  c->read({}, detail::TimeWindow{}, [&](const detail::RawMessage& m) {
    auto it = ids.find(m.topic->name);
    if (it == ids.end()) {
      const std::string name = names.count(m.topic->name) ? names.at(m.topic->name) : m.topic->name;
      it = ids.emplace(m.topic->name, sink->add_topic(name, m.topic->type, m.topic->definition)).first;
    }
    if (m.t >= from && m.t <= to)
      sink->write(it->second, static_cast<uint64_t>(std::llround(m.t * 1e9)), m.data, m.size);
  });
  sink->close();
}

// The window of main's RunShort test (tests/apps/test_run.cpp) on every container, on the 8 s drive (still for
// 3 s, then driving): S and D lie between message stamps (IMU 200 Hz, wheel 50 Hz, LiDAR 10 Hz).
TEST_F(Formats, TheSameWindowGivesTheSameTrajectoryFromEveryContainer) {
  using namespace liuw;
  struct Case {
    std::string name, flags, bag;
  };
  std::vector<Case> cases = {{"mcap_zstd", "--format mcap --compression zstd", "data.mcap"},
                             {"mcap_none", "--format mcap --compression none", "data.mcap"},
                             {"db3", "--format db3", "data"},
                             {"db3", "--format db3", "data/data_0.db3"}};
  if (io::ros1_supported()) cases.insert(cases.begin(), {"ros1", "--format ros1", "data.bag"});
  const std::string start = "1.0013", duration = "5.0017";
  // The reference: a run on a copy of the MCAP (CDR) bag cut to the window, with what --start > 0 turns off (the
  // surveyed start pose, the UWB) turned off in its config.
  const std::string full = sim("mcap_zstd", "--format mcap --compression zstd", "data.mcap");
  const double t0 = io::detail::open_container(full)->info().t_begin;
  const std::string cut = (*dir_ / "window_cut.mcap").string();
  copy_bag(full, cut, {}, t0 + std::stod(start), t0 + std::stod(start) + std::stod(duration));
  Config cfg = io::load_config((*dir_ / "mcap_zstd/config.yaml").string());
  ASSERT_TRUE(cfg.init.p_G_I.has_value());
  cfg.init.p_G_I.reset();
  cfg.init.yaw_deg.reset();
  cfg.uwb.enabled = false;
  const fs::path cut_cfg = *dir_ / "window_cut.yaml";
  io::save_config(cfg, cut_cfg.string());
  const std::string reference = run(cut, "window_cut_out", cut_cfg.string());
  ASSERT_GT(std::count(reference.begin(), reference.end(), '\n'), 25) << reference.substr(0, 500);
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.bag + " of " + c.name);
    const std::string bag = sim(c.name, c.flags, c.bag);
    const fs::path out = *dir_ / ("window_" + std::to_string(i));
    const Result r = sh(kLiuw + " run " + bag + " -c " + (*dir_ / c.name / "config.yaml").string() + " --no-map -o " +
                        out.string() + " --start " + start + " --duration " + duration);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(has(r.output, "window 1.001 .. 6.003 s")) << r.output;
    EXPECT_TRUE(has(r.output, "UWB not used")) << r.output;
    EXPECT_EQ(read_file(out / "trajectory.tum"), reference);
    // The sequential read (no read-ahead thread) keeps the same window.
    const fs::path seq = *dir_ / ("window_seq_" + std::to_string(i));
    const Result rs = sh(kLiuw + " run " + bag + " -c " + (*dir_ / c.name / "config.yaml").string() + " -q -o " +
                         seq.string() + " --start " + start + " --duration " + duration + " --no-read-ahead");
    ASSERT_EQ(rs.code, 0) << rs.output;
    EXPECT_EQ(read_file(seq / "trajectory.tum"), reference);
    EXPECT_GT(liuw::io::read_pcd((seq / "map.pcd").string()).size(), 1000u);  // streamed, then saved whole
    EXPECT_FALSE(fs::exists(seq / "map.pcd.part"));
    // scans.csv counts t_rel from the full bag's first message.
    std::ifstream csv(out / "scans.csv");
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(line.rfind("t,t_rel,mode,", 0), 0u) << line;
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_NEAR(std::stod(line.substr(line.find(',') + 1)), std::stod(line) - t0, 2e-6) << line;
  }
  // A window that does not begin at rest is refused on these containers too (the rest check reads them).
  const Result moving = sh(kLiuw + " run " + full + " -o " + (*dir_ / "window_moving").string() + " --start 5");
  EXPECT_EQ(moving.code, 1) << moving.output;
  EXPECT_TRUE(has(moving.output, "the robot is not at rest there")) << moving.output;
  EXPECT_TRUE(has(moving.output, "The nearest rest is 0.00 .. ")) << moving.output;
}

TEST_F(Formats, StarterConfigOfARenamedBagCompletedByHandGivesTheHandWrittenTrajectory) {
  using namespace liuw;
  const std::string bag = sim("named", "--format mcap", "data.mcap");
  const fs::path hand_cfg = *dir_ / "named/config.yaml";
  const std::string renamed = (*dir_ / "renamed.mcap").string();
  copy_bag(bag, renamed,
           {{"/imu/data", "/robot/imu"},
            {"/rslidar_points", "/robot/lidar/points"},
            {"/odom", "/robot/wheel_odom"},
            {"/uwb/range", "/robot/uwb/ranges"},
            {"/uwb/position", "/robot/uwb/fix"}});
  const fs::path starter = *dir_ / "starter.yaml";
  const Result ins = sh(kLiuw + " inspect " + renamed + " --write-config " + starter.string());
  ASSERT_EQ(ins.code, 0) << ins.output;
  EXPECT_TRUE(has(ins.output, "lidar: /robot/lidar/points")) << ins.output;
  // The simulated IMU's white noise is what the report measures at rest (scenario: 1.75e-4 rad/s/sqrt(Hz) and
  // 5.9e-4 m/s^2/sqrt(Hz); one second of 200 Hz samples estimates a standard deviation to about 5 %).
  const size_t g = ins.output.find("white noise ~");
  ASSERT_NE(g, std::string::npos) << ins.output;
  EXPECT_NEAR(std::stod(ins.output.substr(g + 13)), 1.75e-4, 0.3 * 1.75e-4) << ins.output;
  const size_t a = ins.output.find("m/s^2 (~");
  ASSERT_NE(a, std::string::npos) << ins.output;
  EXPECT_NEAR(std::stod(ins.output.substr(a + 8)), 5.9e-4, 0.3 * 5.9e-4) << ins.output;
  EXPECT_TRUE(has(ins.output, "|accel| = 9.8")) << ins.output;
  EXPECT_TRUE(has(ins.output, "from 4 anchors: 100 (")) << ins.output;

  const std::string text = read_file(starter);
  for (const char* give :
       {"GIVE: T_I_L", "GIVE: p_G_I", "GIVE: pos_std", "GIVE: anchors", "GIVE: gyro_noise", "GIVE: noise_std"}) {
    EXPECT_TRUE(has(text, give)) << give << "\n" << text;
  }
  EXPECT_TRUE(has(text, "#   - {id: 103, position: [x, y, z]}")) << text;
  Config completed = io::parse_config(text, starter.string());
  const Config hand = io::load_config(hand_cfg.string());
  // Measured noise is a comment, not a setting: the starter config keeps liuw's defaults.
  EXPECT_EQ(completed.imu.gyro_noise, Config{}.imu.gyro_noise);
  EXPECT_EQ(completed.topics.imu, "/robot/imu");
  EXPECT_EQ(completed.topics.lidar, "/robot/lidar/points");
  EXPECT_EQ(completed.topics.wheel, "/robot/wheel_odom");
  EXPECT_EQ(completed.topics.uwb_range, "/robot/uwb/ranges");
  EXPECT_EQ(completed.topics.uwb_position, "/robot/uwb/fix");
  // What the "GIVE:" comments ask for, from the hand-written config.
  completed.T_I_L = hand.T_I_L;
  completed.T_I_U = hand.T_I_U;
  completed.T_I_W = hand.T_I_W;
  completed.init.p_G_I = hand.init.p_G_I;
  completed.init.yaw_deg = hand.init.yaw_deg;
  completed.init.pos_std = hand.init.pos_std;
  completed.init.yaw_std = hand.init.yaw_std;
  completed.init.rot_std = hand.init.rot_std;
  completed.init.gyro_bias_std = hand.init.gyro_bias_std;
  completed.init.accel_bias_std = hand.init.accel_bias_std;
  completed.uwb.enabled = hand.uwb.enabled;
  completed.uwb.anchors = hand.uwb.anchors;
  completed.uwb.range_std = hand.uwb.range_std;
  completed.uwb.range_bias = hand.uwb.range_bias;
  completed.uwb.sphere_center = hand.uwb.sphere_center;
  completed.uwb.sphere_radius = hand.uwb.sphere_radius;
  completed.imu.gyro_noise = hand.imu.gyro_noise;
  completed.imu.accel_noise = hand.imu.accel_noise;
  completed.imu.gyro_bias_rw = hand.imu.gyro_bias_rw;
  completed.imu.accel_bias_rw = hand.imu.accel_bias_rw;
  completed.wheel.noise_std = hand.wheel.noise_std;
  // Everything else was detected: with the topics named as in the hand-written config the two are the same.
  Config same = completed;
  same.topics = hand.topics;
  EXPECT_EQ(io::to_yaml(same), io::to_yaml(hand));
  const fs::path completed_cfg = *dir_ / "completed.yaml";
  io::save_config(completed, completed_cfg.string());
  const std::string by_hand = run(bag, "hand_out", hand_cfg.string());
  const std::string by_starter = run(renamed, "starter_out", completed_cfg.string());
  EXPECT_GT(std::count(by_hand.begin(), by_hand.end(), '\n'), 40);
  EXPECT_EQ(by_starter, by_hand);
}

TEST_F(Formats, BadBagsFailCleanlyThroughRunAndInspect) {
  const std::string bag = sim("bad", "--format mcap --compression none", "data.mcap");
  const std::string full = read_file(bag);
  const fs::path cut = *dir_ / "bad/cut.mcap";
  std::ofstream(cut, std::ios::binary).write(full.data(), static_cast<std::streamsize>(full.size() / 2));
  const fs::path out = *dir_ / "cut_out";
  const Result r =
      sh(kLiuw + " run " + cut.string() + " -c " + (*dir_ / "bad/config.yaml").string() + " -q -o " + out.string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(has(r.output, "liuw run: error: " + cut.string() + ": truncated MCAP")) << r.output;
  const std::string traj = read_file(out / "trajectory.tum");
  EXPECT_GT(std::count(traj.begin(), traj.end(), '\n'), 5) << "the epochs before the cut are kept";
  EXPECT_TRUE(has(read_file(out / "run_info.json"), "\"completed\": false"));
  const Result i = sh(kLiuw + " inspect " + cut.string());
  EXPECT_EQ(i.code, 1) << i.output;
  EXPECT_TRUE(has(i.output, "truncated: yes")) << i.output;
  EXPECT_TRUE(has(i.output, "liuw inspect: error: " + cut.string())) << i.output;
  // A rosbag2 folder without its metadata.yaml, and a path that is no bag at all.
  fs::create_directories(*dir_ / "no_meta");
  std::ofstream(*dir_ / "no_meta/x_0.db3") << "not sqlite";
  const Result m = sh(kLiuw + " inspect " + (*dir_ / "no_meta").string());
  EXPECT_EQ(m.code, 1);
  EXPECT_TRUE(has(m.output, "without metadata.yaml")) << m.output;
  const Result n = sh(kLiuw + " run " + (*dir_ / "bad/config.yaml").string() + " -c " +
                      (*dir_ / "bad/config.yaml").string() + " -q -o " + (*dir_ / "n_out").string());
  EXPECT_EQ(n.code, 1);
  EXPECT_TRUE(has(n.output, "not a bag")) << n.output;
}

}  // namespace
