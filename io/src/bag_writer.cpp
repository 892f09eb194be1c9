// BagWriter: our plain structs -> the real drivers' ROS1 messages -> rosbag::Bag (uncompressed). Livox CustomMsg
// has no C++ type here: its bytes come from msg_encode.cpp and go in as a message of run-time type (as
// topic_tools::ShapeShifter does), with the drivers' type name, MD5 sum and definition.
#include "liuw/io/bag_writer.hpp"

#include <geometry_msgs/PointStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>
#include <sensor_msgs/Range.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "message_sink.hpp"
#include "msg_encode.hpp"

namespace liuw::io {
namespace {

/// A serialised message of a type known only at run time.
struct RawRosMessage {
  std::string type, md5, definition;
  const std::vector<uint8_t>* bytes = nullptr;
};

}  // namespace
}  // namespace liuw::io

namespace ros {
namespace message_traits {
template <>
struct IsMessage<liuw::io::RawRosMessage> : TrueType {};
template <>
struct MD5Sum<liuw::io::RawRosMessage> {
  static const char* value(const liuw::io::RawRosMessage& m) { return m.md5.c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct DataType<liuw::io::RawRosMessage> {
  static const char* value(const liuw::io::RawRosMessage& m) { return m.type.c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct Definition<liuw::io::RawRosMessage> {
  static const char* value(const liuw::io::RawRosMessage& m) { return m.definition.c_str(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<liuw::io::RawRosMessage> {
  template <typename Stream>
  static void write(Stream& stream, const liuw::io::RawRosMessage& m) {
    std::memcpy(stream.advance(static_cast<uint32_t>(m.bytes->size())), m.bytes->data(), m.bytes->size());
  }
  static uint32_t serializedLength(const liuw::io::RawRosMessage& m) { return static_cast<uint32_t>(m.bytes->size()); }
};
}  // namespace serialization
}  // namespace ros

namespace liuw::io {

namespace {

ros::Time to_ros_time(double t) {
  // Rounded to the nanosecond (ros::Time(double) truncates, which makes round trips off by 1 ns).
  ros::Time stamp;
  stamp.fromNSec(detail::stamp_ns(t));
  return stamp;
}

sensor_msgs::PointField field(const std::string& name, uint32_t offset, uint8_t datatype) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = datatype;
  f.count = 1;
  return f;
}

template <typename T>
void put(uint8_t* dst, T value) {
  std::memcpy(dst, &value, sizeof(T));
}

}  // namespace

struct BagWriter::Impl {
  // Held by pointer: a bag whose close failed (a full disk) is left unclosed, since rosbag::Bag's destructor would
  // close it again and throw out of a destructor (std::terminate: `liuw sim` aborted on a full disk).
  std::unique_ptr<rosbag::Bag> bag_owner = std::make_unique<rosbag::Bag>();
  rosbag::Bag& bag = *bag_owner;
  /// After a failed open or close: the bag is kept for the rest of the process, never destroyed (its destructor
  /// would throw); reachable, so no leak checker counts it.
  void abandon() {
    static auto* const graveyard = new std::vector<std::unique_ptr<rosbag::Bag>>();  // NOLINT: never freed
    graveyard->push_back(std::move(bag_owner));
  }
  BagTopics topics;
  CloudLayout layout = CloudLayout::kRobosense;
  RangeLimits limits;
  std::string path;
  bool open = false;
  uint32_t seq_scan = 0, seq_imu = 0, seq_odom = 0, seq_range = 0, seq_pos = 0;
  sensor_msgs::PointCloud2 cloud;  // reused: its data buffer keeps its capacity
  detail::WireWriter livox{detail::Wire::kRos1};
  RawRosMessage raw;
  std::optional<double> record_time;

  template <typename M>
  void write(const std::string& topic, const ros::Time& stamp, const M& msg) {
    try {
      bag.write(topic, record_time ? to_ros_time(*record_time) : stamp, msg);
    } catch (const std::exception& e) {
      throw BagWriteError("bag_writer: writing " + topic + " to " + path + " failed: " + e.what());
    }
  }
};

void BagWriter::record_at(std::optional<double> t) { impl_->record_time = t; }

BagWriter::BagWriter(const std::string& path, const BagTopics& topics, CloudLayout layout, RangeLimits limits)
    : impl_(std::make_unique<Impl>()) {
  impl_->topics = topics;
  impl_->layout = layout;
  impl_->limits = limits;
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    impl_->bag.setCompression(rosbag::compression::Uncompressed);
  } catch (const std::exception& e) {
    impl_->abandon();
    throw BagWriteError("bag_writer: cannot create " + path + ": " + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): destructors must not throw
  }
}

void BagWriter::close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    impl_->abandon();
    throw BagWriteError("bag_writer: closing " + impl_->path + " failed: " + e.what());
  }
}

void BagWriter::write_scan(const LidarScan& scan) {
  using sensor_msgs::PointField;
  if (impl_->layout == CloudLayout::kLivox) {
    detail::encode_cloud(impl_->livox, scan, CloudLayout::kLivox, impl_->seq_scan++, impl_->topics.lidar_frame);
    RawRosMessage& m = impl_->raw;
    if (m.type.empty()) {
      m.type = detail::cloud_type(CloudLayout::kLivox, detail::Wire::kRos1);
      m.md5 = detail::livox_ros1_md5();
      m.definition = detail::definition_of(m.type, detail::Wire::kRos1);
    }
    m.bytes = &impl_->livox.bytes();
    impl_->write(impl_->topics.lidar, to_ros_time(scan.t_start), m);
    return;
  }
  auto& c = impl_->cloud;
  const bool rs = impl_->layout == CloudLayout::kRobosense;
  c.header.seq = impl_->seq_scan++;
  c.header.stamp = to_ros_time(scan.t_start);
  c.header.frame_id = impl_->topics.lidar_frame;
  c.height = 1;
  c.width = static_cast<uint32_t>(scan.points.size());
  c.is_bigendian = false;
  c.is_dense = true;
  c.point_step = rs ? 26 : 22;
  c.row_step = c.point_step * c.width;
  c.fields = {field("x", 0, PointField::FLOAT32),
              field("y", 4, PointField::FLOAT32),
              field("z", 8, PointField::FLOAT32),
              field("intensity", 12, PointField::FLOAT32),
              field("ring", 16, PointField::UINT16),
              rs ? field("timestamp", 18, PointField::FLOAT64) : field("time", 18, PointField::FLOAT32)};
  c.data.resize(static_cast<size_t>(c.row_step));
  uint8_t* d = c.data.data();
  for (const LidarPoint& p : scan.points) {
    put(d + 0, p.p_L.x());
    put(d + 4, p.p_L.y());
    put(d + 8, p.p_L.z());
    put(d + 12, p.intensity);
    put(d + 16, p.ring);
    if (rs) {
      put(d + 18, scan.t_start + static_cast<double>(p.dt));
    } else {
      put(d + 18, p.dt);
    }
    d += c.point_step;
  }
  impl_->write(impl_->topics.lidar, c.header.stamp, c);
}

void BagWriter::write_imu(const ImuSample& imu) {
  sensor_msgs::Imu m;
  m.header.seq = impl_->seq_imu++;
  m.header.stamp = to_ros_time(imu.t);
  m.header.frame_id = impl_->topics.imu_frame;
  m.orientation.w = 1.0;
  m.orientation_covariance[0] = -1.0;  // orientation not provided
  m.angular_velocity.x = imu.gyro.x();
  m.angular_velocity.y = imu.gyro.y();
  m.angular_velocity.z = imu.gyro.z();
  m.linear_acceleration.x = imu.accel.x();
  m.linear_acceleration.y = imu.accel.y();
  m.linear_acceleration.z = imu.accel.z();
  impl_->write(impl_->topics.imu, m.header.stamp, m);
}

void BagWriter::write_odom(const WheelSample& wheel) {
  nav_msgs::Odometry m;
  m.header.seq = impl_->seq_odom++;
  m.header.stamp = to_ros_time(wheel.t);
  m.header.frame_id = impl_->topics.odom_frame;
  m.child_frame_id = impl_->topics.odom_child_frame;
  m.pose.pose.orientation.w = 1.0;
  m.twist.twist.linear.x = wheel.v_W.x();
  m.twist.twist.angular.z = wheel.yaw_rate;
  impl_->write(impl_->topics.odom, m.header.stamp, m);
}

void BagWriter::write_uwb_range(const UwbRange& range) {
  sensor_msgs::Range m;
  m.header.seq = impl_->seq_range++;
  m.header.stamp = to_ros_time(range.t);
  m.header.frame_id = "anchor_" + std::to_string(range.anchor_id);
  m.radiation_type = sensor_msgs::Range::ULTRASOUND;  // 0: the message has no UWB code (docs/simulator.md)
  m.field_of_view = static_cast<float>(2.0 * M_PI);
  m.min_range = impl_->limits.min_range;
  m.max_range = impl_->limits.max_range;
  m.range = static_cast<float>(range.range);
  impl_->write(impl_->topics.uwb_range, m.header.stamp, m);
}

void BagWriter::write_uwb_position(const UwbPosition& position) {
  geometry_msgs::PointStamped m;
  m.header.seq = impl_->seq_pos++;
  m.header.stamp = to_ros_time(position.t);
  m.header.frame_id = impl_->topics.uwb_position_frame;
  m.point.x = position.p_G_U.x();
  m.point.y = position.p_G_U.y();
  m.point.z = position.p_G_U.z();
  impl_->write(impl_->topics.uwb_position, m.header.stamp, m);
}

namespace detail {
std::unique_ptr<SensorWriter> open_ros1_writer(const std::string& path, const WriterOptions& options) {
  return std::make_unique<BagWriter>(path, options.topics, options.layout, options.limits);
}
}  // namespace detail

}  // namespace liuw::io
