// open_writer: the ROS1 BagWriter, or the ROS 2 writer below over an MCAP file or a rosbag2 folder.
#include "liuw/io/sensor_writer.hpp"

#include <stdexcept>

#include "message_sink.hpp"
#include "msg_encode.hpp"

namespace liuw::io {
namespace detail {
namespace {

/// Encodes each struct as CDR and hands it to the sink; topics are declared when first written.
class Ros2Writer : public SensorWriter {
 public:
  Ros2Writer(std::unique_ptr<MessageSink> sink, const WriterOptions& o) : sink_(std::move(sink)), o_(o) {}
  ~Ros2Writer() override {
    try {
      close();
    } catch (...) {  // NOLINT(bugprone-empty-catch): destructors must not throw
    }
  }

  void write_scan(const LidarScan& scan) override {
    encode_cloud(w_, scan, o_.layout, seq_[0]++, o_.topics.lidar_frame);
    put(0, o_.topics.lidar, cloud_type(o_.layout, Wire::kCdr), scan.t_start);
  }
  void write_imu(const ImuSample& imu) override {
    encode_imu(w_, imu, seq_[1]++, o_.topics.imu_frame);
    put(1, o_.topics.imu, type_name("sensor_msgs/Imu", Wire::kCdr), imu.t);
  }
  void write_odom(const WheelSample& wheel) override {
    encode_odometry(w_, wheel, seq_[2]++, o_.topics.odom_frame, o_.topics.odom_child_frame);
    put(2, o_.topics.odom, type_name("nav_msgs/Odometry", Wire::kCdr), wheel.t);
  }
  void write_uwb_range(const UwbRange& range) override {
    encode_range(w_, range, seq_[3]++, o_.limits);
    put(3, o_.topics.uwb_range, type_name("sensor_msgs/Range", Wire::kCdr), range.t);
  }
  void write_uwb_position(const UwbPosition& position) override {
    encode_point_stamped(w_, position, seq_[4]++, o_.topics.uwb_position_frame);
    put(4, o_.topics.uwb_position, type_name("geometry_msgs/PointStamped", Wire::kCdr), position.t);
  }
  void close() override {
    if (closed_) return;
    closed_ = true;
    sink_->close();
  }

 private:
  void put(int role, const std::string& topic, const std::string& type, double t) {
    if (closed_) throw BagWriteError("bag writer: write after close");
    if (ids_[role] == 0) ids_[role] = sink_->add_topic(topic, type, definition_of(type, Wire::kCdr));
    sink_->write(ids_[role], stamp_ns(t), w_.bytes().data(), w_.size());
  }

  std::unique_ptr<MessageSink> sink_;
  WriterOptions o_;
  WireWriter w_{Wire::kCdr};
  uint32_t seq_[5] = {0, 0, 0, 0, 0};
  int ids_[5] = {0, 0, 0, 0, 0};
  bool closed_ = false;
};

}  // namespace
}  // namespace detail

std::unique_ptr<SensorWriter> open_writer(const std::string& path, const WriterOptions& options) {
  switch (options.format) {
    case BagFormat::kRos1:
      return detail::open_ros1_writer(path, options);
    case BagFormat::kMcap:
      return std::make_unique<detail::Ros2Writer>(
          detail::open_mcap_sink(path, options.compression, options.chunk_bytes), options);
    default:
      return std::make_unique<detail::Ros2Writer>(detail::open_db3_sink(path), options);
  }
}

std::string default_bag_name(BagFormat format) {
  switch (format) {
    case BagFormat::kRos1:
      return "data.bag";
    case BagFormat::kMcap:
      return "data.mcap";
    default:
      return "data";
  }
}

BagFormat parse_bag_format(const std::string& text) {
  if (text == "ros1") return BagFormat::kRos1;
  if (text == "mcap") return BagFormat::kMcap;
  if (text == "db3") return BagFormat::kDb3;
  throw std::invalid_argument("bag format '" + text + "' is not one of ros1, mcap, db3");
}

McapCompression parse_mcap_compression(const std::string& text) {
  if (text == "zstd") return McapCompression::kZstd;
  if (text == "lz4") return McapCompression::kLz4;
  if (text == "none") return McapCompression::kNone;
  throw std::invalid_argument("MCAP compression '" + text + "' is not one of zstd, lz4, none");
}

}  // namespace liuw::io
