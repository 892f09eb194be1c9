// Bad input end-to-end through `liuw run`: every case must exit non-zero (never by a signal, never hang) with a
// message that names the file / topic / key at fault; a truncated bag must keep what was computed.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>

#include "fault_util.hpp"
#include "liuw/io/bag_reader.hpp"
#include "liuw/io/bag_writer.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::faults {
namespace {

/// One short simulated bag shared by the tests of this binary (8 s of test_short: 3 s still, then driving).
class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    sim_ = dir_->file("sim");
    simulate("test_short", sim_, "--duration 8", dir_->path().string());
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override { ASSERT_TRUE(fs::exists(bag())) << "simulation failed"; }
  static std::string bag() { return sim_ + "/data.bag"; }
  static std::string config() { return sim_ + "/config.yaml"; }
  std::string tmp() const { return dir_->path().string(); }

  /// Runs liuw on `bag_path` with `cfg` and checks the failure contract: exit code 1 (not a crash), a
  /// "liuw run: error:" line, each of `needles` in the message.
  CmdResult expect_fails(const std::string& bag_path, const std::string& cfg,
                         const std::vector<std::string>& needles) {
    const std::string out = tmp() + "/out_" + std::to_string(runs_++);
    const CmdResult r = liuw_run(bag_path, out, cfg.empty() ? "" : "--config '" + cfg + "'", tmp());
    EXPECT_FALSE(r.signaled) << "liuw crashed or hung (signal " << r.signal << "):\n" << r.err;
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("liuw run: error:"), std::string::npos) << r.err;
    for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "message lacks '" << n << "':\n" << r.err;
    std::cout << "[ liuw said ] " << r.err;
    return r;
  }

  /// The simulated config with `from` replaced by `to` (which must occur), written to a new file.
  std::string config_with(const std::string& from, const std::string& to) {
    std::string text = slurp(config());
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "'" << from << "' not in config.yaml";
    if (at != std::string::npos) text.replace(at, from.size(), to);
    const std::string path = tmp() + "/cfg_" + std::to_string(runs_++) + ".yaml";
    write_text(path, text);
    return path;
  }
  /// "FILE:LINE" of the first occurrence of `needle` in a file (1-based line).
  static std::string where(const std::string& path, const std::string& needle) {
    const std::string text = slurp(path);
    const size_t at = text.find(needle);
    if (at == std::string::npos) return "<" + needle + " not found>";
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
    return fs::path(path).filename().string() + ":" + std::to_string(line);
  }

  static std::unique_ptr<TempDir> dir_;
  static std::string sim_;
  static int runs_;
};
std::unique_ptr<TempDir> BadInput::dir_;
std::string BadInput::sim_;
int BadInput::runs_ = 0;

TEST_F(BadInput, TheGoodBagRuns) {
  // Control: the unmodified bag and config run to the end (so the failures below are caused by the mutation).
  const std::string out = tmp() + "/good";
  const CmdResult r = liuw_run(bag(), out, "--config '" + config() + "'", tmp());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto traj = io::read_tum(out + "/trajectory.tum");
  EXPECT_GT(traj.size(), 40u);  // 8 s at 10 Hz minus initialisation
  expect_trajectory_valid(traj);
}

TEST_F(BadInput, MissingBag) {
  expect_fails(tmp() + "/no_such.bag", config(), {"no_such.bag", "does not exist"});
}

TEST_F(BadInput, EmptyFile) {
  const std::string f = tmp() + "/empty.bag";
  write_text(f, "");
  expect_fails(f, config(), {"empty.bag"});
}

TEST_F(BadInput, TextFileRenamedBag) {
  const std::string f = tmp() + "/notes.bag";
  write_text(f, "this is not a bag\njust some text\n");
  expect_fails(f, config(), {"notes.bag"});
}

TEST_F(BadInput, MissingConfig) {
  expect_fails(bag(), tmp() + "/no_such.yaml", {"no_such.yaml"});
}

TEST_F(BadInput, TruncatedBagKeepsWhatWasComputed) {
  // The first half of the bytes: the read ends with an error, but the epochs before the cut are on disk.
  const std::string f = tmp() + "/half.bag";
  {
    const std::string all = slurp(bag());
    write_text(f, all.substr(0, all.size() / 2));
  }
  const std::string out = tmp() + "/out_trunc";
  const CmdResult r = liuw_run(f, out, "--config '" + config() + "'", tmp());
  std::cout << "[ liuw said ] " << r.err;
  EXPECT_FALSE(r.signaled) << r.err;
  EXPECT_NE(r.exit_code, 0) << "a truncated bag must not look like a complete run:\n" << r.err;
  EXPECT_NE(r.err.find("half.bag"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(out + "/trajectory.tum"));
  const auto traj = io::read_tum(out + "/trajectory.tum");  // throws on a malformed row
  // Half of 8 s of data is ~4 s, 1 s of which goes to initialisation: at least 10 epochs must survive.
  EXPECT_GE(traj.size(), 10u);
  expect_trajectory_valid(traj);
  const Table scans = read_table(out + "/scans.csv");
  EXPECT_EQ(scans.rows.size(), traj.size());
  expect_table_finite(scans);
  EXPECT_NE(slurp(out + "/run_info.json").find("\"completed\": false"), std::string::npos);
}

// Config errors are reported as "FILE:LINE: section.key: reason" (the line of the offending key).
TEST_F(BadInput, ConfigUnknownKey) {
  const std::string cfg = config_with("lidar:\n", "lidar:\n  voxel_sise: 0.4\n");
  expect_fails(bag(), cfg, {where(cfg, "voxel_sise"), "lidar.voxel_sise", "unknown key"});
}

TEST_F(BadInput, ConfigWrongType) {
  const std::string cfg = config_with("num_neighbors: 5\n", "num_neighbors: five\n");
  expect_fails(bag(), cfg, {where(cfg, "num_neighbors: five"), "lidar.num_neighbors"});
}

TEST_F(BadInput, ConfigOutOfRange) {
  const std::string cfg = config_with("  voxel_size: 0.4\n", "  voxel_size: -0.4\n");
  expect_fails(bag(), cfg, {where(cfg, "voxel_size: -0.4"), "lidar.voxel_size"});
}

TEST_F(BadInput, ConfigAnchorWithoutPosition) {
  const std::string cfg = config_with("  anchors:\n", "  anchors:\n    - {id: 777}\n");
  expect_fails(bag(), cfg, {where(cfg, "id: 777"), "uwb.anchors[0].position"});
}

TEST_F(BadInput, LidarTopicAbsent) {
  const std::string cfg = config_with("/rslidar_points", "/no_lidar_here");
  expect_fails(bag(), cfg, {"/no_lidar_here"});
}

TEST_F(BadInput, WrongMessageTypeForTopic) {
  const std::string cfg = config_with("/imu/data", "/odom");
  expect_fails(bag(), cfg, {"/odom", "Imu"});
}

TEST_F(BadInput, BagWithOnlyImu) {
  // Copy the IMU messages of the simulated bag into a new bag: there is no LiDAR topic at all.
  const std::string f = tmp() + "/imu_only.bag";
  const Config cfg = io::load_config(config());
  {
    io::BagReader reader(bag(), cfg.topics, cfg.lidar);
    io::BagWriter writer(f, io::BagTopics{}, io::CloudLayout::kRobosense);
    io::BagVisitor vis;
    size_t n = 0;
    vis.on_imu = [&](const ImuSample& s) {
      writer.write_imu(s);
      ++n;
    };
    reader.read(vis);
    ASSERT_GT(n, 1000u);  // 8 s at 200 Hz
  }
  expect_fails(f, config(), {"imu_only.bag", "/rslidar_points"});
}

}  // namespace
}  // namespace liuw::faults

// A disk that fills up while a bag is written (here /dev/full: every write fails with ENOSPC) is a BagWriteError
// naming the bag, not an abort: rosbag::Bag's destructor closed the failed bag again and threw out of a destructor
// (`liuw sim` ended in std::terminate on a full disk).
TEST(BagWriterFull, AFullDiskIsAnErrorNotAnAbort) {
  if (!std::ifstream("/dev/full").good()) GTEST_SKIP() << "no /dev/full";
  std::string message;
  try {
    liuw::io::BagWriter w("/dev/full", liuw::io::BagTopics{}, liuw::io::CloudLayout::kVelodyne);
    liuw::ImuSample s;
    for (int i = 0; i < 200000; ++i) {
      s.t = 1.0 + 0.005 * i;
      w.write_imu(s);
    }
    w.close();
  } catch (const liuw::io::BagWriteError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("/dev/full"), std::string::npos) << "the error names the bag: " << message;
}
