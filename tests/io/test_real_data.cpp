// `liuw inspect` and the readers on real recorded bags (tests/data/, licences and sources in its README). The
// expected figures come from the data itself, read independently with Debian's python3-rosbag and sqlite3:
// embag's 5 Luminar clouds hold 35707, 36055, 36267, 36457 and 36336 points (median 36267), each spreading over
// 0.0877 s and ending at its header stamp, with 416..518 points earlier than the one before.
#include <gtest/gtest.h>

#include <string>

#include "liuw/io/inspect.hpp"
#include "liuw/io/source.hpp"

namespace liuw::io {
namespace {

const std::string kData = std::string(LIUW_SOURCE_DIR) + "/tests/data/";

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string run_error(const std::string& path, const TopicsConfig& topics) {
  try {
    open_source(path, topics, LidarConfig{});
  } catch (const BagError& e) {
    return e.what();
  }
  return "";
}

TEST(RealData, NebulaVlp32Rosbag2OfVelodynePackets) {
  const std::string folder = kData + "nebula/vlp32";
  const Inspection ins = inspect_bag(folder);
  EXPECT_EQ(ins.source.format, "rosbag2 sqlite3");
  EXPECT_TRUE(has(ins.source.details, "schema version 3, ros_distro humble")) << ins.source.details;
  EXPECT_TRUE(has(ins.source.details, "no message definitions stored")) << ins.source.details;
  ASSERT_EQ(ins.topics.size(), 1u);
  EXPECT_EQ(ins.topics[0].info.name, "/sensing/lidar/front/velodyne_packets");
  EXPECT_EQ(ins.topics[0].info.type, "velodyne_msgs/msg/VelodyneScan");
  EXPECT_EQ(ins.topics[0].info.count, 5u);
  EXPECT_EQ(ins.topics[0].seen, 5u);
  EXPECT_NEAR(ins.source.t_end - ins.source.t_begin, 0.376987098, 1e-6);  // metadata.yaml's duration
  EXPECT_TRUE(ins.clouds.empty());
  const std::string text = format_inspection(ins);
  EXPECT_TRUE(has(text, "velodyne_msgs/msg/VelodyneScan): raw Velodyne packets, not points")) << text;

  TopicsConfig t;
  t.lidar = "/sensing/lidar/front/velodyne_packets";
  const std::string err = run_error(folder, t);
  EXPECT_TRUE(has(err, "(topics.lidar) has type velodyne_msgs/msg/VelodyneScan: raw Velodyne packets, not points"))
      << err;
  EXPECT_TRUE(has(err, "velodyne_pointcloud")) << err;
  // With the default topics, the packets are named as what the bag holds instead of a cloud.
  const std::string err2 = run_error(folder, TopicsConfig{});
  EXPECT_TRUE(has(err2, "'/rslidar_points' (topics.lidar) is not in the bag")) << err2;
  EXPECT_TRUE(has(err2, "raw Velodyne packets, not points")) << err2;
}

TEST(RealData, EmbagLuminarCloudsWithSplitTimeInLz4Chunks) {
  const std::string path = kData + "embag/test.bag";
  Inspection ins;
  try {
    ins = inspect_bag(path);
  } catch (const BagError& e) {
    if (!ros1_supported()) GTEST_SKIP() << "ROS1 bags need a build with ROS1: " << e.what();
    throw;
  }
  EXPECT_EQ(ins.source.format, "ROS1 bag");
  EXPECT_TRUE(has(ins.source.details, "chunks: lz4 x 6")) << ins.source.details;
  EXPECT_TRUE(ins.source.indexed);
  EXPECT_FALSE(ins.source.truncated);
  ASSERT_EQ(ins.clouds.size(), 1u);
  const CloudStats& c = ins.clouds[0];
  EXPECT_EQ(c.topic, "/luminar_pointcloud");
  EXPECT_EQ(c.decoded, 5u);
  EXPECT_EQ(c.failed, 0u);
  EXPECT_EQ(c.time.name, "time_sec + time_nsec");
  EXPECT_EQ(c.time.unit, "s + ns");
  EXPECT_EQ(c.frame_id, "luminar_lidar");
  EXPECT_EQ(c.point_step, 32u);
  EXPECT_EQ(c.points_median, 36267.0);
  EXPECT_EQ(c.points_min, 35707.0);
  EXPECT_EQ(c.points_max, 36457.0);
  EXPECT_NEAR(c.sweep_median, 0.0877, 1e-4);
  EXPECT_EQ(c.stamp_at, "end");
  EXPECT_EQ(c.ordered, 0u);
  EXPECT_EQ(c.backward_median, 485.0);
  const std::string text = format_inspection(ins);
  EXPECT_TRUE(has(text, "time field: time_sec + time_nsec (uint32 + uint32, absolute, s + ns)")) << text;
  EXPECT_TRUE(has(text, "points per scan: 36267 median (min 35707, max 36457)")) << text;
  EXPECT_TRUE(has(text, "/base_scan (sensor_msgs/LaserScan): a 2D laser scan, not a 3D point cloud")) << text;
  // No IMU: the run names the missing topic; the starter config says what is missing.
  TopicsConfig t;
  t.lidar = "/luminar_pointcloud";
  EXPECT_TRUE(has(run_error(path, t), "'/imu/data' (topics.imu) is not in the bag"));
  const std::string cfg = starter_config(ins);
  EXPECT_TRUE(has(cfg, "lidar: \"/luminar_pointcloud\"")) << cfg;
  EXPECT_TRUE(has(cfg, "time_policy: require")) << cfg;
  EXPECT_TRUE(has(cfg, "GIVE: no sensor_msgs/Imu topic in the bag")) << cfg;
}

TEST(RealData, OusterPacketsSayWhichDriverConvertsThem) {
  const std::string path = kData + "ouster/512x10_raw.bag";
  if (!ros1_supported()) {
    EXPECT_TRUE(has(run_error(path, TopicsConfig{}), "built without ROS1"));
    return;
  }
  const Inspection ins = inspect_bag(path);
  ASSERT_EQ(ins.topics.size(), 3u);
  EXPECT_EQ(ins.topics[1].info.name, "/os_node0/lidar_packets");
  EXPECT_EQ(ins.topics[1].info.count, 32u);
  EXPECT_EQ(ins.topics[0].info.count, 10u);
  EXPECT_TRUE(has(ins.topics[1].note, "raw Ouster packets, not points")) << ins.topics[1].note;
  TopicsConfig t;
  t.lidar = "/os_node0/lidar_packets";
  t.imu = "/os_node0/imu_packets";
  const std::string err = run_error(path, t);
  EXPECT_TRUE(has(err, "(topics.lidar) has type ouster_ros/PacketMsg: raw Ouster packets, not points")) << err;
  EXPECT_TRUE(has(err, "os_cloud")) << err;
}

}  // namespace
}  // namespace liuw::io
