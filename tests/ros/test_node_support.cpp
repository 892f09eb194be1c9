// The node's ROS-free parts: the input queue's order and drop policy, and the EpochResult -> message builders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <thread>

#include "input_queue.hpp"
#include "messages.hpp"

namespace liuw::ros_node {
namespace {

QueueItem imu(double t) {
  ImuSample s;
  s.t = t;
  return {s, t};
}

QueueItem cloud(double t_start) {
  PendingScan pending;
  pending.stamp = t_start;
  pending.decode = [t_start] {
    LidarScan scan;
    scan.t_start = t_start;
    scan.t_end = t_start + 0.1;
    scan.points.resize(3);
    return scan;
  };
  return {pending, t_start};
}

// Time stamp of whatever the item holds (the decoded t_start for clouds).
double stamp(const QueueItem& item) {
  if (const auto* pending = std::get_if<PendingScan>(&item.measurement)) return pending->decode().t_start;
  return std::get<ImuSample>(item.measurement).t;
}

TEST(RosInputQueue, KeepsArrivalOrderAcrossTypes) {
  InputQueue queue(10);
  queue.push(imu(1.0));
  queue.push(cloud(0.5));  // earlier stamp, later arrival: stays behind the IMU sample
  queue.push(imu(1.1));
  EXPECT_EQ(queue.size(), 3u);
  EXPECT_EQ(queue.clouds_waiting(), 1u);
  EXPECT_DOUBLE_EQ(stamp(*queue.pop()), 1.0);
  EXPECT_DOUBLE_EQ(stamp(*queue.pop()), 0.5);
  EXPECT_DOUBLE_EQ(stamp(*queue.pop()), 1.1);
  EXPECT_EQ(queue.clouds_waiting(), 0u);
}

TEST(RosInputQueue, DropsTheOldestCloudOnlyAndNeverImu) {
  InputQueue queue(2);
  EXPECT_FALSE(queue.push(cloud(0.0)).dropped_cloud);
  for (int i = 0; i < 5000; ++i) queue.push(imu(0.001 * i));
  EXPECT_FALSE(queue.push(cloud(0.1)).dropped_cloud);
  const PushResult third = queue.push(cloud(0.2));
  EXPECT_TRUE(third.dropped_cloud);
  EXPECT_EQ(third.size, 5002u);
  EXPECT_EQ(queue.clouds_dropped(), 1u);
  EXPECT_EQ(queue.clouds_waiting(), 2u);

  size_t imu_count = 0;
  std::vector<double> clouds;
  queue.close();
  while (auto item = queue.pop()) {
    if (std::holds_alternative<PendingScan>(item->measurement)) {
      clouds.push_back(stamp(*item));
    } else {
      ++imu_count;
    }
  }
  EXPECT_EQ(imu_count, 5000u);
  ASSERT_EQ(clouds.size(), 2u);
  EXPECT_DOUBLE_EQ(clouds[0], 0.1);  // 0.0, the oldest, was dropped
  EXPECT_DOUBLE_EQ(clouds[1], 0.2);
}

TEST(RosInputQueue, CloseDrainsThenEndsAndRejectsNewItems) {
  InputQueue queue(1);
  queue.push(imu(1.0));
  queue.close();
  EXPECT_EQ(queue.push(imu(2.0)).size, 0u);
  ASSERT_TRUE(queue.pop().has_value());
  EXPECT_FALSE(queue.pop().has_value());
}

TEST(RosInputQueue, ConsumerThreadSeesEveryItemInOrder) {
  InputQueue queue(1000000);
  constexpr int kItems = 20000;
  std::vector<double> seen;
  std::thread consumer([&] {
    while (auto item = queue.pop()) seen.push_back(stamp(*item));
  });
  for (int i = 0; i < kItems; ++i) queue.push(i % 10 == 0 ? cloud(i) : imu(i));
  queue.close();
  consumer.join();
  ASSERT_EQ(seen.size(), static_cast<size_t>(kItems));
  for (int i = 0; i < kItems; ++i) ASSERT_DOUBLE_EQ(seen[static_cast<size_t>(i)], i);
}

EpochResult example_result() {
  EpochResult r;
  r.t = 12.5;
  r.mode = Mode::kLIW;
  r.p_G_I = Eigen::Vector3d(1.0, 2.0, 3.0);
  r.q_G_I = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // yaw 90 deg
  r.v_G_I = Eigen::Vector3d(0.0, 2.0, 0.0);  // moving along +y of G = forward (+x) of the body
  r.pose_cov.diagonal() << 0.1, 0.2, 0.3, 1.0, 2.0, 3.0;  // [rot(3), pos(3)]
  r.sigma_p_max = 0.07;
  r.degenerate = true;
  r.matched = 321;
  r.uwb_ranges_rejected = 4;
  return r;
}

TEST(RosMessages, OdometryFramesPoseTwistAndCovarianceInRosOrder) {
  const Frames frames;
  const nav_msgs::Odometry odom = to_odometry(example_result(), frames);
  EXPECT_EQ(odom.header.frame_id, "map");
  EXPECT_EQ(odom.child_frame_id, "body");
  EXPECT_DOUBLE_EQ(odom.header.stamp.toSec(), 12.5);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.x, 1.0);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.z, 3.0);
  EXPECT_NEAR(odom.pose.pose.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(odom.pose.pose.orientation.w, std::sqrt(0.5), 1e-12);
  // Twist in the child frame (body).
  EXPECT_NEAR(odom.twist.twist.linear.x, 2.0, 1e-12);
  EXPECT_NEAR(odom.twist.twist.linear.y, 0.0, 1e-12);
  // [x y z roll pitch yaw] on the diagonal, zeros elsewhere.
  const double expected[6] = {1.0, 2.0, 3.0, 0.1, 0.2, 0.3};
  for (size_t i = 0; i < 6; ++i) {
    for (size_t j = 0; j < 6; ++j) {
      EXPECT_DOUBLE_EQ(odom.pose.covariance[i * 6 + j], i == j ? expected[i] : 0.0) << i << "," << j;
    }
  }
}

TEST(RosMessages, TransformAndPoseMatchOdometry) {
  Frames frames;
  frames.map = "world";
  frames.body = "imu";
  const EpochResult r = example_result();
  const geometry_msgs::TransformStamped tf = to_transform(r, frames);
  EXPECT_EQ(tf.header.frame_id, "world");
  EXPECT_EQ(tf.child_frame_id, "imu");
  EXPECT_DOUBLE_EQ(tf.transform.translation.y, 2.0);
  EXPECT_NEAR(tf.transform.rotation.z, std::sqrt(0.5), 1e-12);
  const geometry_msgs::PoseStamped pose = to_pose_stamped(r, frames);
  EXPECT_EQ(pose.header.frame_id, "world");
  EXPECT_DOUBLE_EQ(pose.pose.position.x, 1.0);
}

TEST(RosMessages, CloudIsXyzFloat32WithTheGivenPoints) {
  const std::vector<Eigen::Vector3f> points = {{1.f, 2.f, 3.f}, {-4.5f, 0.f, 7.25f}};
  const sensor_msgs::PointCloud2 cloud = to_cloud(points, 3.0, "map");
  EXPECT_EQ(cloud.header.frame_id, "map");
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_EQ(cloud.width, 2u);
  EXPECT_EQ(cloud.point_step, 12u);
  EXPECT_EQ(cloud.row_step, 24u);
  ASSERT_EQ(cloud.fields.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(cloud.fields[i].name, std::string(1, "xyz"[i]));
    EXPECT_EQ(cloud.fields[i].offset, 4 * i);
    EXPECT_EQ(cloud.fields[i].datatype, sensor_msgs::PointField::FLOAT32);
  }
  ASSERT_EQ(cloud.data.size(), 24u);
  float z1 = 0.f;
  std::memcpy(&z1, &cloud.data[12 + 8], 4);
  EXPECT_FLOAT_EQ(z1, 7.25f);
  EXPECT_EQ(to_cloud({}, 3.0, "map").data.size(), 0u);
}

TEST(RosMessages, StatusCarriesModeDegeneracyAndCounts) {
  NodeStats stats;
  stats.clouds_dropped = 2;
  stats.clock_jumps = 1;
  const diagnostic_msgs::DiagnosticArray array = to_status(example_result(), stats);
  ASSERT_EQ(array.status.size(), 1u);
  const diagnostic_msgs::DiagnosticStatus& status = array.status[0];
  EXPECT_EQ(status.level, diagnostic_msgs::DiagnosticStatus::WARN);  // degenerate
  std::map<std::string, std::string> values;
  for (const auto& kv : status.values) values[kv.key] = kv.value;
  EXPECT_EQ(values["mode"], to_string(Mode::kLIW));
  EXPECT_EQ(values["degenerate"], "true");
  EXPECT_EQ(values["matched"], "321");
  EXPECT_EQ(values["uwb_ranges_rejected"], "4");
  EXPECT_EQ(values["clouds_dropped"], "2");
  EXPECT_EQ(values["clock_jumps"], "1");
  EXPECT_DOUBLE_EQ(std::stod(values["sigma_p_max"]), 0.07);
  for (const char* key : {"sigma_r_max", "ms_total", "uwb_positions_rejected"}) EXPECT_EQ(values.count(key), 1u);

  EpochResult healthy = example_result();
  healthy.degenerate = false;
  healthy.mode = Mode::kLIU;
  EXPECT_EQ(to_status(healthy, stats).status[0].level, diagnostic_msgs::DiagnosticStatus::OK);
}

TEST(RosMessages, ModeMarkerNamesTheModeAboveTheRobot) {
  const visualization_msgs::Marker marker = to_mode_marker(example_result(), Frames());
  EXPECT_EQ(marker.header.frame_id, "map");
  EXPECT_EQ(marker.type, visualization_msgs::Marker::TEXT_VIEW_FACING);
  EXPECT_NE(marker.text.find(to_string(Mode::kLIW)), std::string::npos);
  EXPECT_DOUBLE_EQ(marker.pose.position.z, 5.0);
}

}  // namespace
}  // namespace liuw::ros_node
