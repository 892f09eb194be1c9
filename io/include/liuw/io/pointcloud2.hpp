// sensor_msgs/PointCloud2 decoding by field name and datatype (never fixed offsets), ROS-free so that the
// fuzzer and the tests can drive it. Supported layouts: RoboSense XYZIRT (timestamp float64 absolute),
// Velodyne (time float32 relative), Ouster (t uint32 ns relative), Hesai (timestamp float64 absolute),
// Livox as PointCloud2 (timestamp float64 absolute or offset_time uint32 ns relative), Luminar (time_sec uint32 +
// time_nsec uint32, absolute). A time field holding one value for the whole cloud is an error under
// time_policy: require (it names the field and suggests time_policy: uniform).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "liuw/core/types.hpp"

namespace liuw::io {

class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One entry of PointCloud2.fields. datatype uses sensor_msgs/PointField's codes (INT8=1 ... FLOAT64=8).
struct PointFieldView {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 1;
};

/// The parts of a PointCloud2 the decoder reads.
struct PointCloud2View {
  double stamp = 0.0;  ///< header.stamp [s]
  uint32_t height = 1, width = 0, point_step = 0, row_step = 0;
  bool is_bigendian = false;
  std::vector<PointFieldView> fields;
  const uint8_t* data = nullptr;
  size_t data_size = 0;
};

struct DecodeOptions {
  bool uniform_time_if_missing = false;  ///< LidarConfig::time_policy == TimePolicy::kUniform
  double scan_period = 0.1;              ///< used with uniform_time_if_missing
  /// false: LidarPoint::intensity and ring are left 0 (the odometry uses neither; a third less decoding work).
  bool intensity_and_ring = true;
};

/// Decodes to a LidarScan: t_start = earliest point time (header stamp for relative layouts), each point's dt
/// relative to it, t_end = t_start + max dt. NaN/Inf points are dropped. Throws DecodeError naming the field
/// (missing x/y/z or time, unknown datatype, point_step/row_step inconsistent with the data length).
LidarScan decode_pointcloud2(const PointCloud2View& cloud, const DecodeOptions& options = {});
/// The same into `scan`, reusing its point buffer (no allocation once it is large enough). On a DecodeError
/// `scan` holds no points.
void decode_pointcloud2(const PointCloud2View& cloud, const DecodeOptions& options, LidarScan& scan);

/// What the decoder takes as the per-point time of a cloud's layout (for `liuw inspect`).
struct TimeFieldInfo {
  bool present = false;
  std::string name;       ///< "t", "timestamp", "time_sec + time_nsec", ...
  std::string datatype;   ///< "uint32", "float64", ...
  std::string reference;  ///< "absolute" or "relative to header.stamp"
  std::string unit;       ///< "s", "ns" or "s + ns"
};
/// Throws DecodeError for a layout without x, y, z or with a bad field; a cloud without time field gives present =
/// false.
TimeFieldInfo describe_time_field(const PointCloud2View& cloud);
/// "float32" for sensor_msgs/PointField::FLOAT32 (7), ...; "unknown" for other codes.
const char* datatype_name(uint8_t datatype);

}  // namespace liuw::io
