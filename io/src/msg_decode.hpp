// The message types liuw reads, decoded from their ROS1 or CDR bytes into the core's plain structs, with the same
// checks and the same arithmetic as the librosbag path (ros_convert.cpp), so that a drive gives bit-identical
// structs from a ROS1 bag, an MCAP file or a rosbag2 database. Internal to io/.
#pragma once

#include "liuw/core/types.hpp"
#include "liuw/io/pointcloud2.hpp"
#include "wire.hpp"

namespace liuw::io::detail {

ImuSample decode_imu(WireReader& r);              ///< sensor_msgs/Imu
WheelSample decode_odometry(WireReader& r);       ///< nav_msgs/Odometry (twist in child_frame_id = W)
WheelSample decode_twist_stamped(WireReader& r);  ///< geometry_msgs/TwistStamped
UwbRange decode_range(WireReader& r);             ///< sensor_msgs/Range, frame_id "anchor_<id>"
UwbPosition decode_point_stamped(WireReader& r);  ///< geometry_msgs/PointStamped
/// sensor_msgs/PointCloud2 up to its data, which `view` points to inside the reader's buffer (no copy);
/// `frame_id` receives header.frame_id when not null.
void decode_pointcloud2_view(WireReader& r, PointCloud2View& view, std::string* frame_id = nullptr);

}  // namespace liuw::io::detail
