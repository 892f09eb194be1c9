// Two faults real robots bring, in bags written by the test from a short simulated drive (io::BagWriter), each run
// through `liuw run`: an IMU that reports its acceleration in g, and a sensor clock that jumps back (every stamp
// after t = 6 s moved 3 s back, as a resync does; the recorder's bag time stays monotonic). Each must give a clear
// message and, where liuw can go on, an error within 2x of the clean run; an implausible accelerometer must stop.
#include <gtest/gtest.h>

#include <functional>
#include <memory>

#include "fault_util.hpp"
#include "liuw/io/bag_reader.hpp"
#include "liuw/io/bag_writer.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::faults {
namespace {

/// The stamp of a message as the faulty sensor gives it, from its true stamp.
using StampFn = std::function<double(double)>;

class UnitsAndClock : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    simulate("test_short", dir_->file("sim"), "--duration 16", dir_->path().string());
    clean_rmse_ = run_rmse(dir_->file("sim/data.bag"), "clean");
  }
  static void TearDownTestSuite() { dir_.reset(); }

  static std::string config() { return dir_->file("sim/config.yaml"); }
  static GroundTruth gt() { return GroundTruth(dir_->file("sim/groundtruth.tum")); }

  /// Copies the simulated bag into `name` with every accelerometer sample multiplied by `accel_factor` and every
  /// stamp mapped by `stamp`; the bag time of each message stays its true stamp.
  static std::string write_faulty(const std::string& name, double accel_factor, const StampFn& stamp) {
    const std::string f = dir_->file(name);
    const Config cfg = io::load_config(config());
    io::BagReader reader(dir_->file("sim/data.bag"), cfg.topics, cfg.lidar);
    io::BagWriter writer(f, io::BagTopics{}, io::CloudLayout::kRobosense);
    io::BagVisitor vis;
    vis.on_imu = [&](ImuSample s) {
      writer.record_at(s.t);
      s.accel *= accel_factor;
      s.t = stamp(s.t);
      writer.write_imu(s);
    };
    vis.on_scan = [&](LidarScan&& s) {
      writer.record_at(s.t_start);
      const double d = stamp(s.t_start) - s.t_start;
      s.t_start += d;
      s.t_end += d;
      writer.write_scan(s);
    };
    vis.on_wheel = [&](WheelSample s) {
      writer.record_at(s.t);
      s.t = stamp(s.t);
      writer.write_odom(s);
    };
    vis.on_uwb_range = [&](UwbRange r) {
      writer.record_at(r.t);
      r.t = stamp(r.t);
      writer.write_uwb_range(r);
    };
    vis.on_uwb_position = [&](UwbPosition p) {
      writer.record_at(p.t);
      p.t = stamp(p.t);
      writer.write_uwb_position(p);
    };
    reader.read(vis);
    writer.close();
    return f;
  }

  /// Runs liuw on `bag`; returns the position RMSE against the ground truth (times as liuw reports them).
  static double run_rmse(const std::string& bag, const std::string& tag, CmdResult* result = nullptr) {
    const std::string out = dir_->file("out_" + tag);
    const CmdResult r = liuw_run(bag, out, "-c '" + config() + "'", dir_->path().string());
    if (result) *result = r;
    std::cout << "[ liuw said ] " << r.err;
    EXPECT_FALSE(r.signaled) << r.err;
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) return std::nan("");
    const std::vector<io::TumPose> traj = io::read_tum(out + "/trajectory.tum");
    expect_trajectory_valid(traj);
    const ErrorSeries e = position_errors(traj, gt());
    double s = 0;
    for (double x : e.err) s += x * x;
    std::cout << "[ " << tag << " ] " << traj.size() << " epochs, RMSE " << std::sqrt(s / e.err.size()) << " m\n";
    return e.err.empty() ? std::nan("") : std::sqrt(s / static_cast<double>(e.err.size()));
  }

  static inline std::unique_ptr<TempDir> dir_;
  static inline double clean_rmse_ = 0.0;
};

// Every acceleration divided by 9.81 (the IMU reports in g): recognised at rest, said once, scaled.
TEST_F(UnitsAndClock, ImuInGIsRecognisedAndScaled) {
  const std::string bag = write_faulty("in_g.bag", 1.0 / 9.81, [](double t) { return t; });
  CmdResult r;
  const double rmse = run_rmse(bag, "in_g", &r);
  EXPECT_NE(r.err.find("the accelerometer reports in g"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("imu.accel_scale: 9.80665"), std::string::npos) << r.err;
  EXPECT_LE(rmse, 2.0 * clean_rmse_) << "clean RMSE " << clean_rmse_;
}

// Half of gravity is neither m/s^2 nor g: a clear error naming the keys, exit 1, never a trajectory from it.
TEST_F(UnitsAndClock, ImplausibleAccelerometerStops) {
  const std::string bag = write_faulty("half_g.bag", 0.5, [](double t) { return t; });
  const CmdResult r = liuw_run(bag, dir_->file("out_half"), "-c '" + config() + "'", dir_->path().string());
  EXPECT_FALSE(r.signaled) << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  for (const char* s : {"liuw run: error:", "|accel| =", "imu.accel_scale", "imu.gravity", "/imu/data"})
    EXPECT_NE(r.err.find(s), std::string::npos) << "missing '" << s << "' in:\n" << r.err;
}

// Every stamp after t = 6 s moved 3 s back: reported with its size, the later stamps re-based, nothing dropped
// for it, and the trajectory as good as the clean run's.
TEST_F(UnitsAndClock, ClockJumpBackIsReportedAndReBased) {
  const double t_jump = gt().t0() + 6.0;
  const std::string bag = write_faulty("jump.bag", 1.0, [t_jump](double t) { return t >= t_jump ? t - 3.0 : t; });
  CmdResult r;
  const double rmse = run_rmse(bag, "jump", &r);
  EXPECT_NE(r.err.find("clock jumped back 3.000 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 clock jump(s) back found and re-based"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dropped imu 0 "), std::string::npos) << r.err;
  const Table scans = read_table(dir_->file("out_jump/scans.csv"));
  size_t events = 0;
  for (size_t i = 0; i < scans.rows.size(); ++i) events += scans.text(i, "event").find("clock_jump") != std::string::npos;
  EXPECT_EQ(events, 1u);
  EXPECT_LE(rmse, 2.0 * clean_rmse_) << "clean RMSE " << clean_rmse_;
}

}  // namespace
}  // namespace liuw::faults
