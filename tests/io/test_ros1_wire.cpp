// liuw's own ROS1-wire decoders and encoders against roscpp's serialisation of the same messages (independent
// truth: the generated code of Debian's ROS packages). Built with ROS1 only.
#include <gtest/gtest.h>
#include <ros/serialization.h>

#include <random>
#include <vector>

#include "liuw/io/ros_convert.hpp"
#include "msg_decode.hpp"
#include "msg_encode.hpp"

namespace liuw::io::detail {
namespace {

template <class M>
std::vector<uint8_t> serialize(const M& m) {
  std::vector<uint8_t> b(ros::serialization::serializationLength(m));
  ros::serialization::OStream s(b.data(), static_cast<uint32_t>(b.size()));
  ros::serialization::serialize(s, m);
  return b;
}

std_msgs::Header header(uint32_t seq, uint64_t ns, const std::string& frame) {
  std_msgs::Header h;
  h.seq = seq;
  h.stamp.fromNSec(ns);
  h.frame_id = frame;
  return h;
}

TEST(Ros1Wire, DecodersGiveWhatRosConvertGives) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 20; ++k) {
    sensor_msgs::Imu imu;
    imu.header = header(k, 1700000000123456789ull + 4999999ull * k, "imu");
    imu.angular_velocity.x = u(rng), imu.angular_velocity.y = u(rng), imu.angular_velocity.z = u(rng);
    imu.linear_acceleration.x = u(rng), imu.linear_acceleration.y = u(rng), imu.linear_acceleration.z = u(rng);
    imu.orientation_covariance[3] = u(rng);
    const auto b = serialize(imu);
    WireReader r = WireReader::ros1(b.data(), b.size());
    const ImuSample mine = decode_imu(r), theirs = to_imu(imu);
    EXPECT_EQ(mine.t, theirs.t);
    EXPECT_EQ(mine.gyro, theirs.gyro);
    EXPECT_EQ(mine.accel, theirs.accel);
    EXPECT_EQ(r.remaining(), 0u);

    nav_msgs::Odometry odom;
    odom.header = header(k, 1700000000000000000ull + 20000000ull * k, "odom");
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = u(rng);
    odom.twist.twist.linear.x = u(rng), odom.twist.twist.linear.y = u(rng), odom.twist.twist.angular.z = u(rng);
    const auto bo = serialize(odom);
    r = WireReader::ros1(bo.data(), bo.size());
    const WheelSample wm = decode_odometry(r), wt = to_wheel(odom);
    EXPECT_EQ(wm.t, wt.t);
    EXPECT_EQ(wm.v_W, wt.v_W);
    EXPECT_EQ(wm.yaw_rate, wt.yaw_rate);

    geometry_msgs::TwistStamped tw;
    tw.header = odom.header;
    tw.twist = odom.twist.twist;
    const auto bt = serialize(tw);
    r = WireReader::ros1(bt.data(), bt.size());
    EXPECT_EQ(decode_twist_stamped(r).v_W, to_wheel(tw).v_W);

    sensor_msgs::Range range;
    range.header = header(k, 1700000000000000000ull + 100000000ull * k, "anchor_" + std::to_string(100 + k));
    range.range = static_cast<float>(std::abs(u(rng)));
    const auto br = serialize(range);
    r = WireReader::ros1(br.data(), br.size());
    const UwbRange rm = decode_range(r), rt = to_uwb_range(range);
    EXPECT_EQ(rm.anchor_id, rt.anchor_id);
    EXPECT_EQ(rm.range, rt.range);
    EXPECT_EQ(rm.t, rt.t);

    geometry_msgs::PointStamped ps;
    ps.header = header(k, 1700000000000000000ull + 100000000ull * k, "map");
    ps.point.x = u(rng), ps.point.y = u(rng), ps.point.z = u(rng);
    const auto bp = serialize(ps);
    r = WireReader::ros1(bp.data(), bp.size());
    EXPECT_EQ(decode_point_stamped(r).p_G_U, to_uwb_position(ps).p_G_U);
  }
}

TEST(Ros1Wire, PointCloud2ViewAndScanEqualRosConvert) {
  sensor_msgs::PointCloud2 c;
  c.header = header(3, 1700000000100000000ull, "rslidar");
  c.height = 1;
  c.width = 50;
  c.point_step = 26;
  c.row_step = 26 * 50;
  const char* names[] = {"x", "y", "z", "intensity", "ring", "timestamp"};
  const uint32_t offsets[] = {0, 4, 8, 12, 16, 18};
  const uint8_t types[] = {7, 7, 7, 7, 4, 8};
  for (int i = 0; i < 6; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i], f.offset = offsets[i], f.datatype = types[i], f.count = 1;
    c.fields.push_back(f);
  }
  c.data.resize(c.row_step);
  for (uint32_t i = 0; i < 50; ++i) {
    const float xyz[3] = {1.0f + i, -2.0f, 0.5f * i};
    std::memcpy(&c.data[i * 26], xyz, 12);
    const double t = 1700000000.1 + 0.001 * i;
    std::memcpy(&c.data[i * 26 + 18], &t, 8);
  }
  const auto b = serialize(c);
  WireReader r = WireReader::ros1(b.data(), b.size());
  PointCloud2View v;
  std::string frame;
  decode_pointcloud2_view(r, v, &frame);
  EXPECT_EQ(frame, "rslidar");
  EXPECT_EQ(r.remaining(), 0u);
  const LidarScan mine = decode_pointcloud2(v), theirs = to_scan(c, LidarConfig{});
  ASSERT_EQ(mine.points.size(), theirs.points.size());
  EXPECT_EQ(mine.t_start, theirs.t_start);
  for (size_t i = 0; i < mine.points.size(); ++i) {
    EXPECT_EQ(mine.points[i].p_L, theirs.points[i].p_L);
    EXPECT_EQ(mine.points[i].dt, theirs.points[i].dt);
  }
}

TEST(Ros1Wire, EncodersWriteWhatTheRos1BagWriterWrites) {
  // The ROS1 encoding of msg_encode.cpp, byte for byte against roscpp's serialisation of the messages BagWriter
  // builds (bag_writer.cpp): the CDR writers share this code, so the field order and values are those of ROS1.
  ImuSample imu;
  imu.t = 1700000000.005;
  imu.gyro = {0.1, 0.2, 0.3};
  imu.accel = {0.0, 0.1, 9.8};
  sensor_msgs::Imu m;
  m.header = header(4, stamp_ns(imu.t), "imu_link");
  m.orientation.w = 1.0;
  m.orientation_covariance[0] = -1.0;
  m.angular_velocity.x = 0.1, m.angular_velocity.y = 0.2, m.angular_velocity.z = 0.3;
  m.linear_acceleration.y = 0.1, m.linear_acceleration.z = 9.8;
  WireWriter w(Wire::kRos1);
  encode_imu(w, imu, 4, "imu_link");
  EXPECT_EQ(w.bytes(), serialize(m));

  WheelSample wheel;
  wheel.t = 1700000000.02;
  wheel.v_W = {0.6, 0.0, 0.0};
  wheel.yaw_rate = 0.05;
  nav_msgs::Odometry o;
  o.header = header(2, stamp_ns(wheel.t), "odom");
  o.child_frame_id = "base_link";
  o.pose.pose.orientation.w = 1.0;
  o.twist.twist.linear.x = 0.6;
  o.twist.twist.angular.z = 0.05;
  encode_odometry(w, wheel, 2, "odom", "base_link");
  EXPECT_EQ(w.bytes(), serialize(o));

  UwbRange range;
  range.t = 1700000000.1;
  range.anchor_id = 103;
  range.range = 4.5;
  RangeLimits limits;
  limits.max_range = 31.0f;
  sensor_msgs::Range r;
  r.header = header(9, stamp_ns(range.t), "anchor_103");
  r.radiation_type = 0;
  r.field_of_view = static_cast<float>(2.0 * M_PI);
  r.min_range = limits.min_range;
  r.max_range = limits.max_range;
  r.range = 4.5f;
  encode_range(w, range, 9, limits);
  EXPECT_EQ(w.bytes(), serialize(r));

  LidarScan scan;
  scan.t_start = 1700000000.1;
  for (int i = 0; i < 4; ++i) {
    LidarPoint p;
    p.p_L = Eigen::Vector3f(1.0f * i, 2.0f, 3.0f);
    p.dt = 0.01f * i;
    p.intensity = 12.0f;
    p.ring = static_cast<uint16_t>(i);
    scan.points.push_back(p);
  }
  encode_cloud(w, scan, CloudLayout::kVelodyne, 5, "velodyne");
  WireReader back = WireReader::ros1(w.bytes().data(), w.size());
  PointCloud2View v;
  decode_pointcloud2_view(back, v);
  const LidarScan s2 = decode_pointcloud2(v);
  ASSERT_EQ(s2.points.size(), 4u);
  EXPECT_EQ(s2.points[3].dt, scan.points[3].dt);
  EXPECT_EQ(back.remaining(), 0u);
}

}  // namespace
}  // namespace liuw::io::detail
