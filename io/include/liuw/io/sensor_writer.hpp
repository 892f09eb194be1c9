// Writes the core's sensor structs into a bag in the layouts real drivers publish, as a ROS1 bag
// (librosbag-storage; builds with ROS1 only), an MCAP file (ROS 2 profile: CDR messages, ros2msg schemas, zstd,
// lz4 or uncompressed chunks, message indexes, summary with statistics and chunk index) or a rosbag2 folder
// (sqlite3 .db3 + metadata.yaml), so that one simulated drive exists in every container liuw reads.
// Clouds: RoboSense XYZIRT or Velodyne PointCloud2, or Livox CustomMsg (livox_ros_driver/CustomMsg in ROS1,
// livox_ros_driver2/msg/CustomMsg in ROS 2); sensor_msgs/Imu, nav_msgs/Odometry, sensor_msgs/Range (frame
// "anchor_<id>" per anchor) and geometry_msgs/PointStamped. The bag time of every message is its header stamp;
// the caller writes messages in time order.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "liuw/core/types.hpp"

namespace liuw::io {

class BagWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// LiDAR message layouts that the writers can produce.
enum class CloudLayout {
  kRobosense,  ///< rslidar_sdk XYZIRT: x,y,z,intensity f32 @0/4/8/12, ring u16 @16, timestamp f64 @18 (absolute s);
               ///< point_step 26 (packed)
  kVelodyne,   ///< velodyne_pointcloud packed: x,y,z,intensity f32, ring u16 @16, time f32 @18 (relative to the
               ///< header stamp); point_step 22
  kLivox,      ///< Livox CustomMsg: timebase = header stamp [ns], per point offset_time [ns], x, y, z, reflectivity
               ///< (the intensity, clamped to 0-255), tag 0, line (the ring)
};

/// Topic and frame names used by the writer (defaults: the drivers' own).
struct BagTopics {
  std::string lidar = "/rslidar_points";
  std::string lidar_frame = "rslidar";
  std::string imu = "/imu/data";
  std::string imu_frame = "imu_link";
  std::string odom = "/odom";
  std::string odom_frame = "odom";
  std::string odom_child_frame = "base_link";
  std::string uwb_range = "/uwb/range";
  std::string uwb_position = "/uwb/position";
  std::string uwb_position_frame = "map";
};

/// Range limits written into each sensor_msgs/Range.
struct RangeLimits {
  float min_range = 0.1f;
  float max_range = 25.0f;
};

enum class BagFormat { kRos1, kMcap, kDb3 };
enum class McapCompression { kZstd, kLz4, kNone };

struct WriterOptions {
  BagFormat format = BagFormat::kRos1;
  McapCompression compression = McapCompression::kZstd;  ///< MCAP chunks
  CloudLayout layout = CloudLayout::kRobosense;
  BagTopics topics;
  RangeLimits limits;
  size_t chunk_bytes = 1u << 20;  ///< MCAP: a chunk is closed once its records reach this size
};

class SensorWriter {
 public:
  virtual ~SensorWriter() = default;
  /// header.stamp = scan.t_start; point times are scan.t_start + dt (absolute for kRobosense, dt for kVelodyne,
  /// offset_time = round(dt * 1e9) ns from timebase = t_start for kLivox).
  virtual void write_scan(const LidarScan& scan) = 0;
  virtual void write_imu(const ImuSample& imu) = 0;
  /// twist.linear.x = wheel.v_W.x(), twist.angular.z = wheel.yaw_rate; pose left at identity.
  virtual void write_odom(const WheelSample& wheel) = 0;
  virtual void write_uwb_range(const UwbRange& range) = 0;
  virtual void write_uwb_position(const UwbPosition& position) = 0;
  /// Flushes and closes (writes the index / summary); also done by the destructor, which swallows errors.
  virtual void close() = 0;
};

/// Creates (overwrites) `path`: the .bag or .mcap file, or the rosbag2 folder for kDb3 (it then holds
/// metadata.yaml and <folder name>_0.db3). An unwritable path, or kRos1 in a build without ROS1, is a
/// BagWriteError naming it.
std::unique_ptr<SensorWriter> open_writer(const std::string& path, const WriterOptions& options);

/// The name `liuw sim` gives the bag in its output folder: data.bag, data.mcap or data (a rosbag2 folder).
std::string default_bag_name(BagFormat format);

/// "ros1" / "mcap" / "db3" and "zstd" / "lz4" / "none"; parse_* throw std::invalid_argument naming the choices.
BagFormat parse_bag_format(const std::string& text);
McapCompression parse_mcap_compression(const std::string& text);

}  // namespace liuw::io
