// Livox CustomMsg (livox_ros_driver/CustomMsg, livox_ros_driver2/CustomMsg and ROS 2's .../msg/CustomMsg) ->
// LidarScan. The layout is taken from the bag's own message definition (a built-in one, the drivers' field list,
// when the bag carries none): header, timebase (uint64 ns, the time of the first point), point_num, lidar_id,
// rsvd, then points[] of {offset_time (uint32 ns from timebase), x, y, z (float32 m), reflectivity, tag, line}.
// Point times are timebase + offset_time when timebase is on the header's clock (within 1 s of header.stamp),
// else header.stamp + offset_time (a LiDAR that is not time-synchronised). reflectivity -> intensity,
// line -> ring; every return is kept (the tag is not used). Internal to io/.
#pragma once

#include <string>
#include <vector>

#include "liuw/core/types.hpp"
#include "liuw/io/pointcloud2.hpp"
#include "msg_schema.hpp"

namespace liuw::io::detail {

/// True for the Livox CustomMsg type names (ROS1 "pkg/CustomMsg" or ROS 2 "pkg/msg/CustomMsg").
bool is_livox_type(const std::string& type);
/// The drivers' CustomMsg definition (field lines only), in `wire`'s ROS version.
std::string livox_builtin_definition(const std::string& type, Wire wire);

struct LivoxFrameInfo {
  double header_stamp = 0.0;
  double timebase = 0.0;  ///< [s]
  bool timebase_on_header_clock = true;
  uint32_t point_num = 0;  ///< the message's own count (the points[] length is what is decoded)
  size_t points = 0;
  uint32_t lidar_id = 0;
};

class LivoxDecoder {
 public:
  /// `definition` empty: the built-in one. Throws DecodeError when the definition lacks a field liuw needs.
  LivoxDecoder(const std::string& type, const std::string& definition, Wire wire);

  bool definition_from_bag() const { return from_bag_; }
  Wire wire() const { return wire_; }
  /// "offset_time:uint32 x:float32 ..." of the point type, for `liuw inspect`.
  std::string point_fields() const;

  /// Decodes one message into `scan` (its point buffer is reused). A constant offset_time over 10 or more points
  /// is a DecodeError under time_policy require; with uniform_time_if_missing the points get times uniform in
  /// their order over scan_period (Livox scans are not rotations: points arrive in time order).
  void decode(const uint8_t* data, size_t size, const DecodeOptions& options, LidarScan& scan,
              LivoxFrameInfo* info = nullptr) const;

 private:
  MsgSchema schema_;
  Wire wire_;
  bool from_bag_ = false;
  int point_type_ = -1;
  // Indices of the needed fields in the point type (-1 when absent: reflectivity, tag and line are optional).
  int f_offset_ = -1, f_x_ = -1, f_y_ = -1, f_z_ = -1, f_reflectivity_ = -1, f_line_ = -1;
};

}  // namespace liuw::io::detail
