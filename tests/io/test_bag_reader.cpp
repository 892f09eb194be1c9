// BagReader on small bags written here with rosbag::Bag: order, values, and every bad-bag case.
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "cloud_builder.hpp"
#include "liuw/io/bag_reader.hpp"
#include "liuw/io/ros_convert.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

using namespace liuw::test;

std_msgs::Header header(double t, const std::string& frame = "") {
  std_msgs::Header h;
  h.stamp = ros::Time(t);
  h.frame_id = frame;
  return h;
}

sensor_msgs::Imu imu_msg(double t, double gz = 0.1) {
  sensor_msgs::Imu m;
  m.header = header(t, "imu");
  m.angular_velocity.z = gz;
  m.linear_acceleration.x = t;  // lets the test check which message arrived
  m.linear_acceleration.z = 9.81;
  return m;
}

/// Velodyne-like cloud of n points with relative times 0, 0.01, ...; `with_time` false drops the time field.
sensor_msgs::PointCloud2 cloud_msg(double t, int n, bool with_time = true) {
  std::vector<PointFieldView> fields = {{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}};
  if (with_time) fields.push_back({"time", 12, FLOAT32, 1});
  CloudBuilder b(fields, 16);
  for (int i = 0; i < n; ++i) b.add({1.0 + i, 2.0, 3.0, 0.01 * i});
  const PointCloud2View v = b.view(t);
  sensor_msgs::PointCloud2 m;
  m.header = header(t, "lidar");
  m.height = v.height;
  m.width = v.width;
  m.point_step = v.point_step;
  m.row_step = v.row_step;
  m.is_bigendian = false;
  m.is_dense = true;
  for (const auto& f : v.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    m.fields.push_back(pf);
  }
  m.data.assign(v.data, v.data + v.data_size);
  return m;
}

nav_msgs::Odometry odom_msg(double t, double vx) {
  nav_msgs::Odometry m;
  m.header = header(t, "odom");
  m.twist.twist.linear.x = vx;
  m.twist.twist.angular.z = 0.2;
  return m;
}

sensor_msgs::Range range_msg(double t, const std::string& frame, float r) {
  sensor_msgs::Range m;
  m.header = header(t, frame);
  m.range = r;
  return m;
}

struct Recorded {
  std::vector<std::pair<char, double>> events;  ///< (kind, time) in delivery order
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  std::vector<WheelSample> wheel;
  std::vector<UwbRange> ranges;
  std::vector<UwbPosition> positions;
  std::vector<std::string> warnings;
};

BagSummary read_all(BagReader& reader, Recorded& rec) {
  reader.on_warning = [&rec](const std::string& w) { rec.warnings.push_back(w); };
  BagVisitor v;
  v.on_imu = [&rec](const ImuSample& s) {
    rec.imu.push_back(s);
    rec.events.push_back({'i', s.t});
  };
  v.on_scan = [&rec](LidarScan&& s) {
    rec.events.push_back({'l', s.t_start});
    rec.scans.push_back(std::move(s));
  };
  v.on_wheel = [&rec](const WheelSample& s) {
    rec.wheel.push_back(s);
    rec.events.push_back({'w', s.t});
  };
  v.on_uwb_range = [&rec](const UwbRange& s) {
    rec.ranges.push_back(s);
    rec.events.push_back({'r', s.t});
  };
  v.on_uwb_position = [&rec](const UwbPosition& s) {
    rec.positions.push_back(s);
    rec.events.push_back({'p', s.t});
  };
  return reader.read(v);
}

/// A bag with every sensor: IMU at 100 Hz over [1, 1.2), 2 scans, 3 odometry, 2 ranges, 1 position.
void write_full_bag(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const TopicsConfig t;
  for (int i = 0; i < 20; ++i) bag.write(t.imu, ros::Time(1.0 + 0.01 * i), imu_msg(1.0 + 0.01 * i));
  bag.write(t.lidar, ros::Time(1.1), cloud_msg(1.0, 5));
  bag.write(t.lidar, ros::Time(1.2), cloud_msg(1.1, 3));
  for (int i = 0; i < 3; ++i) bag.write(t.wheel, ros::Time(1.0 + 0.05 * i), odom_msg(1.0 + 0.05 * i, 1.0 + i));
  bag.write(t.uwb_range, ros::Time(1.03), range_msg(1.03, "anchor_3", 5.5f));
  bag.write(t.uwb_range, ros::Time(1.04), range_msg(1.04, "12", 7.25f));
  geometry_msgs::PointStamped p;
  p.header = header(1.07, "map");
  p.point.x = 1.0;
  p.point.y = -2.0;
  p.point.z = 0.5;
  bag.write(t.uwb_position, ros::Time(1.07), p);
  bag.close();
}

/// Runs `fn`, expecting a BagError whose message contains every part.
template <class Fn>
void expect_bag_error(Fn fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "no BagError";
  } catch (const BagError& e) {
    for (const auto& part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(BagReader, DeliversEverySensorInBagTimeOrder) {
  TempDir dir;
  write_full_bag(dir.file("full.bag"));
  BagReader reader(dir.file("full.bag"), TopicsConfig{}, LidarConfig{});
  EXPECT_NEAR(reader.duration(), 0.2, 1e-9);
  Recorded rec;
  std::vector<double> progress;
  const BagSummary sum = read_all(reader, rec);
  EXPECT_EQ(sum.imu, 20u);
  EXPECT_EQ(sum.scans, 2u);
  EXPECT_EQ(sum.wheel, 3u);
  EXPECT_EQ(sum.uwb_ranges, 2u);
  EXPECT_EQ(sum.uwb_positions, 1u);
  EXPECT_EQ(sum.skipped, 0u);
  EXPECT_TRUE(rec.warnings.empty());
  ASSERT_EQ(rec.events.size(), 28u);
  // Scans carry header stamps 1.0 and 1.1 but bag times 1.1 and 1.2: the first scan arrives after the IMU up to
  // 1.09 (and the one at 1.10, a tie in bag time, on either side), the second after all 20 IMU messages.
  const auto first_scan = std::find_if(rec.events.begin(), rec.events.end(), [](auto& e) { return e.first == 'l'; });
  const auto imu_before = std::count_if(rec.events.begin(), first_scan, [](auto& e) { return e.first == 'i'; });
  EXPECT_TRUE(imu_before == 10 || imu_before == 11) << imu_before;
  EXPECT_EQ(rec.events.back().first, 'l');
  for (size_t i = 1; i < rec.events.size(); ++i) {
    if (rec.events[i].first != 'l' && rec.events[i - 1].first != 'l') {
      EXPECT_GE(rec.events[i].second, rec.events[i - 1].second) << "event " << i;  // header == bag time here
    }
  }
  for (size_t i = 0; i < rec.imu.size(); ++i) {
    EXPECT_NEAR(rec.imu[i].t, 1.0 + 0.01 * i, 1e-9);
    EXPECT_NEAR(rec.imu[i].accel.x(), 1.0 + 0.01 * i, 1e-9);
    EXPECT_DOUBLE_EQ(rec.imu[i].gyro.z(), 0.1);
  }
  ASSERT_EQ(rec.scans[0].points.size(), 5u);
  EXPECT_DOUBLE_EQ(rec.scans[0].t_start, 1.0);
  EXPECT_NEAR(rec.scans[0].t_end, 1.04, 1e-6);
  EXPECT_EQ(rec.scans[1].points.size(), 3u);
  EXPECT_DOUBLE_EQ(rec.wheel[2].v_W.x(), 3.0);
  EXPECT_DOUBLE_EQ(rec.wheel[2].yaw_rate, 0.2);
  EXPECT_EQ(rec.ranges[0].anchor_id, 3);
  EXPECT_FLOAT_EQ(static_cast<float>(rec.ranges[0].range), 5.5f);
  EXPECT_EQ(rec.ranges[1].anchor_id, 12);
  EXPECT_EQ(rec.positions[0].p_G_U, Eigen::Vector3d(1.0, -2.0, 0.5));
}

TEST(BagReader, WheelAsTwistStampedAndProgress) {
  TempDir dir;
  const TopicsConfig t;
  {
    rosbag::Bag bag(dir.file("twist.bag"), rosbag::bagmode::Write);
    for (int i = 0; i < 10; ++i) bag.write(t.imu, ros::Time(2.0 + 0.1 * i), imu_msg(2.0 + 0.1 * i));
    bag.write(t.lidar, ros::Time(2.5), cloud_msg(2.4, 2));
    geometry_msgs::TwistStamped tw;
    tw.header = header(2.3);
    tw.twist.linear.x = 0.7;
    bag.write(t.wheel, ros::Time(2.3), tw);
  }
  BagReader reader(dir.file("twist.bag"), t, LidarConfig{});
  Recorded rec;
  std::vector<double> progress;
  reader.on_warning = [&rec](const std::string& w) { rec.warnings.push_back(w); };
  BagVisitor v;
  v.on_wheel = [&rec](const WheelSample& s) { rec.wheel.push_back(s); };
  v.on_progress = [&progress](double f) { progress.push_back(f); };
  const BagSummary sum = reader.read(v);
  ASSERT_EQ(rec.wheel.size(), 1u);
  EXPECT_DOUBLE_EQ(rec.wheel[0].v_W.x(), 0.7);
  EXPECT_EQ(sum.imu, 10u);  // counted even without an on_imu callback
  ASSERT_FALSE(progress.empty());
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  // UWB topics are absent: a warning each, no error.
  EXPECT_EQ(rec.warnings.size(), 2u);
  for (const auto& w : rec.warnings) EXPECT_NE(w.find("not in the bag"), std::string::npos) << w;
}

// A time window reads exactly the messages whose bag time lies inside it, from an indexed bag (through the
// index) and from a truncated one (by filtering), with the progress counted over the window.
TEST(BagReader, TimeWindowReadsOnlyItsMessages) {
  TempDir dir;
  const TopicsConfig t;
  {
    rosbag::Bag bag(dir.file("long.bag"), rosbag::bagmode::Write);
    bag.setChunkThreshold(4096);
    for (int i = 0; i < 2000; ++i) {
      bag.write(t.imu, ros::Time(1.0 + 0.005 * i), imu_msg(1.0 + 0.005 * i));
      if (i % 20 == 0) bag.write(t.lidar, ros::Time(1.0 + 0.005 * i), cloud_msg(1.0 + 0.005 * i, 5));
    }
  }
  BagReader reader(dir.file("long.bag"), t, LidarConfig{});
  EXPECT_DOUBLE_EQ(reader.t_begin(), 1.0);
  EXPECT_NEAR(reader.t_end(), 1.0 + 0.005 * 1999, 1e-9);
  // Window [3.0025, 6.0025]: IMU 401..1000 (stamps 3.005 .. 6.0), scans at 420, 440, ..., 1000.
  Recorded rec;
  std::vector<double> progress;
  reader.on_warning = [&rec](const std::string& w) { rec.warnings.push_back(w); };
  BagVisitor v;
  v.on_imu = [&rec](const ImuSample& s) { rec.imu.push_back(s); };
  v.on_scan = [&rec](LidarScan&& s) { rec.scans.push_back(std::move(s)); };
  v.on_progress = [&progress](double f) { progress.push_back(f); };
  v.t_from = 3.0025;
  v.t_to = 6.0025;
  const BagSummary sum = reader.read(v);
  ASSERT_EQ(rec.imu.size(), 600u);
  EXPECT_NEAR(rec.imu.front().t, 3.005, 1e-9);
  EXPECT_NEAR(rec.imu.back().t, 6.0, 1e-9);
  EXPECT_EQ(sum.imu, 600u);
  ASSERT_EQ(rec.scans.size(), 30u);
  EXPECT_NEAR(rec.scans.front().t_start, 3.1, 1e-9);
  ASSERT_FALSE(progress.empty());
  EXPECT_LT(progress.front(), 0.01);
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_GT(progress.size(), 50u);  // every 1 % of the window, not of the bag

  // A window after the end delivers nothing; a truncated bag honours the window too.
  BagVisitor after;
  size_t n_after = 0;
  after.on_imu = [&n_after](const ImuSample&) { ++n_after; };
  after.t_from = 100.0;
  reader.read(after);
  EXPECT_EQ(n_after, 0u);
  std::filesystem::copy_file(dir.file("long.bag"), dir.file("cut.bag"));
  std::filesystem::resize_file(dir.file("cut.bag"), std::filesystem::file_size(dir.file("long.bag")) * 6 / 10);
  BagReader cut(dir.file("cut.bag"), t, LidarConfig{});
  std::vector<double> stamps;
  BagVisitor w;
  w.on_imu = [&stamps](const ImuSample& s) { stamps.push_back(s.t); };
  w.t_from = 2.0025;
  w.t_to = 3.0025;
  EXPECT_THROW(cut.read(w), BagError);  // truncated: reported after delivering what was read
  ASSERT_EQ(stamps.size(), 200u);
  EXPECT_NEAR(stamps.front(), 2.005, 1e-9);
  EXPECT_NEAR(stamps.back(), 3.0, 1e-9);
}

TEST(BagReader, BadMessagesAreSkippedWithWarnings) {
  TempDir dir;
  const TopicsConfig t;
  {
    rosbag::Bag bag(dir.file("bad.bag"), rosbag::bagmode::Write);
    bag.write(t.imu, ros::Time(1.0), imu_msg(1.0));
    bag.write(t.imu, ros::Time(1.01), imu_msg(1.01, std::numeric_limits<double>::quiet_NaN()));
    bag.write(t.imu, ros::Time(1.02), imu_msg(1.02));
    bag.write(t.lidar, ros::Time(1.05), cloud_msg(1.0, 4, false));  // no time field, time_policy require
    bag.write(t.lidar, ros::Time(1.06), cloud_msg(1.0, 0));         // an empty sweep is valid
    bag.write(t.uwb_range, ros::Time(1.03), range_msg(1.03, "tag", 1.0f));
    bag.write(t.uwb_range, ros::Time(1.04), range_msg(1.04, "anchor_1", std::numeric_limits<float>::infinity()));
  }
  BagReader reader(dir.file("bad.bag"), t, LidarConfig{});
  Recorded rec;
  const BagSummary sum = read_all(reader, rec);
  EXPECT_EQ(sum.imu, 2u);
  EXPECT_EQ(sum.scans, 1u);
  EXPECT_EQ(sum.uwb_ranges, 0u);
  EXPECT_EQ(sum.skipped, 4u);
  std::string all;
  for (const auto& w : rec.warnings) all += w + "\n";
  EXPECT_NE(all.find("/imu/data at t=1.010000: skipped: sensor_msgs/Imu field 'angular_velocity.z' is not finite"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("no per-point time field"), std::string::npos) << all;
  EXPECT_NE(all.find("frame_id 'tag'"), std::string::npos) << all;
  EXPECT_NE(all.find("field 'range' is not finite"), std::string::npos) << all;

  LidarConfig uniform;
  uniform.time_policy = TimePolicy::kUniform;
  BagReader reader2(dir.file("bad.bag"), t, uniform);
  Recorded rec2;
  EXPECT_EQ(read_all(reader2, rec2).scans, 2u);
}

TEST(BagReader, MissingFileNotABagAndDirectory) {
  TempDir dir;
  expect_bag_error([&] { BagReader r(dir.file("nope.bag"), TopicsConfig{}, LidarConfig{}); },
                   {"nope.bag", "no such file"});
  std::ofstream(dir.file("text.bag")) << "this is not a bag\n";
  expect_bag_error([&] { BagReader r(dir.file("text.bag"), TopicsConfig{}, LidarConfig{}); },
                   {"text.bag", "not a ROS1 bag"});
  std::ofstream(dir.file("empty.bag")).flush();
  expect_bag_error([&] { BagReader r(dir.file("empty.bag"), TopicsConfig{}, LidarConfig{}); },
                   {"empty.bag", "empty file"});
  expect_bag_error([&] { BagReader r(dir.path().string(), TopicsConfig{}, LidarConfig{}); }, {"directory"});
}

TEST(BagReader, TopicAbsentOrOfAnotherType) {
  TempDir dir;
  const TopicsConfig t;
  {
    rosbag::Bag bag(dir.file("imu_only.bag"), rosbag::bagmode::Write);
    bag.write(t.imu, ros::Time(1.0), imu_msg(1.0));
  }
  expect_bag_error([&] { BagReader r(dir.file("imu_only.bag"), t, LidarConfig{}); },
                   {"imu_only.bag", "'/rslidar_points'", "topics.lidar", "not in the bag", "/imu/data"});
  {
    rosbag::Bag bag(dir.file("wrong.bag"), rosbag::bagmode::Write);
    bag.write(t.imu, ros::Time(1.0), range_msg(1.0, "1", 1.0f));
    bag.write(t.lidar, ros::Time(1.0), cloud_msg(1.0, 1));
  }
  expect_bag_error([&] { BagReader r(dir.file("wrong.bag"), t, LidarConfig{}); },
                   {"wrong.bag", "'/imu/data'", "sensor_msgs/Range", "expected sensor_msgs/Imu"});
  {
    rosbag::Bag bag(dir.file("wheel.bag"), rosbag::bagmode::Write);
    bag.write(t.imu, ros::Time(1.0), imu_msg(1.0));
    bag.write(t.lidar, ros::Time(1.0), cloud_msg(1.0, 1));
    bag.write(t.wheel, ros::Time(1.0), imu_msg(1.0));
  }
  expect_bag_error([&] { BagReader r(dir.file("wheel.bag"), t, LidarConfig{}); },
                   {"'/odom'", "nav_msgs/Odometry or geometry_msgs/TwistStamped"});
}

TEST(BagReader, TruncatedBagDeliversItsCompleteChunksThenFails) {
  TempDir dir;
  const TopicsConfig t;
  {
    rosbag::Bag bag(dir.file("long.bag"), rosbag::bagmode::Write);
    bag.setChunkThreshold(4096);  // many chunks, so a cut leaves whole chunks before it
    for (int i = 0; i < 2000; ++i) {
      bag.write(t.imu, ros::Time(1.0 + 0.005 * i), imu_msg(1.0 + 0.005 * i));
      if (i % 200 == 0) bag.write(t.lidar, ros::Time(1.0 + 0.005 * i), cloud_msg(1.0 + 0.005 * i, 50));
    }
  }
  const auto size = std::filesystem::file_size(dir.file("long.bag"));
  size_t previous = 0;
  for (const double keep : {0.3, 0.6, 0.9}) {
    SCOPED_TRACE(keep);
    std::filesystem::copy_file(dir.file("long.bag"), dir.file("cut.bag"),
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(dir.file("cut.bag"), static_cast<uintmax_t>(size * keep));
    Recorded rec;
    expect_bag_error(
        [&] {
          BagReader r(dir.file("cut.bag"), t, LidarConfig{});
          read_all(r, rec);
        },
        {"cut.bag", "truncated"});
    // What was read is a valid prefix: the first n IMU messages, in order, with their contents, and more of
    // them the less was cut.
    ASSERT_GT(rec.imu.size(), 0u);
    EXPECT_LT(rec.imu.size(), 2000u);
    EXPECT_GT(rec.imu.size(), previous);
    previous = rec.imu.size();
    for (size_t i = 0; i < rec.imu.size(); ++i) {
      ASSERT_NEAR(rec.imu[i].t, 1.0 + 0.005 * i, 1e-9) << i;
      ASSERT_NEAR(rec.imu[i].accel.x(), rec.imu[i].t, 1e-9) << i;
    }
    EXPECT_GE(rec.scans.size(), 1u);
    for (const auto& scan : rec.scans) EXPECT_EQ(scan.points.size(), 50u);
    ASSERT_FALSE(rec.warnings.empty());
    EXPECT_NE(rec.warnings[0].find("no index"), std::string::npos) << rec.warnings[0];
  }
}

TEST(RosConvert, AnchorIdForms) {
  EXPECT_EQ(to_uwb_range(range_msg(0, "anchor_0", 1.0f)).anchor_id, 0);
  EXPECT_EQ(to_uwb_range(range_msg(0, "42", 1.0f)).anchor_id, 42);
  for (const char* bad : {"", "anchor_", "anchor_x", "anchor_-1", "a1", "1.5", "anchor_99999999999"}) {
    EXPECT_THROW(to_uwb_range(range_msg(0, bad, 1.0f)), DecodeError) << bad;
  }
  EXPECT_THROW(to_uwb_range(range_msg(0, "1", -1.0f)), DecodeError);
}

TEST(RosConvert, NonFiniteOdometryIsAnError) {
  nav_msgs::Odometry m = odom_msg(1.0, std::numeric_limits<double>::infinity());
  try {
    to_wheel(m);
    ADD_FAILURE();
  } catch (const DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("twist.twist.linear.x"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace liuw::io
