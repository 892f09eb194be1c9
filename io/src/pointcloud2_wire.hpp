// A sensor_msgs/PointCloud2 read in place from its serialised bytes (rosbag's chunk buffer): the header fields
// and the field list are parsed, the point data is not copied; `view.data` points into the buffer the message was
// deserialised from, so it is only valid until the bag reads its next message. Lets the bag reader decode a
// cloud straight into a LidarScan without the 26 B x 28,800 copy (and zero fill) of sensor_msgs::PointCloud2's
// data vector. Same MD5 sum and type name as sensor_msgs/PointCloud2, so rosbag's instantiate<> accepts it.
#pragma once

#include <ros/serialization.h>
#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>

#include "liuw/io/pointcloud2.hpp"

namespace liuw::io::detail {

struct PointCloud2Wire {
  PointCloud2View view;
};

}  // namespace liuw::io::detail

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<liuw::io::detail::PointCloud2Wire> {
  static const char* value() { return MD5Sum<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const liuw::io::detail::PointCloud2Wire&) { return value(); }
};
template <>
struct DataType<liuw::io::detail::PointCloud2Wire> {
  static const char* value() { return DataType<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const liuw::io::detail::PointCloud2Wire&) { return value(); }
};
template <>
struct Definition<liuw::io::detail::PointCloud2Wire> {
  static const char* value() { return Definition<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const liuw::io::detail::PointCloud2Wire&) { return value(); }
};
}  // namespace message_traits

namespace serialization {
/// Reading only (the wire layout of sensor_msgs/PointCloud2; a short buffer throws StreamOverrunException, as
/// the generated deserialiser does).
template <>
struct Serializer<liuw::io::detail::PointCloud2Wire> {
  template <typename Stream>
  static void read(Stream& s, liuw::io::detail::PointCloud2Wire& m) {
    liuw::io::PointCloud2View& v = m.view;
    uint32_t seq = 0, sec = 0, nsec = 0, n_fields = 0, data_size = 0;
    std::string frame_id;
    s.next(seq);
    s.next(sec);
    s.next(nsec);
    s.next(frame_id);
    v.stamp = ros::Time(sec, nsec).toSec();
    s.next(v.height);
    s.next(v.width);
    s.next(n_fields);
    v.fields.clear();
    for (uint32_t i = 0; i < n_fields; ++i) {
      liuw::io::PointFieldView f;
      s.next(f.name);
      s.next(f.offset);
      s.next(f.datatype);
      s.next(f.count);
      v.fields.push_back(std::move(f));
    }
    uint8_t big_endian = 0, dense = 0;
    s.next(big_endian);
    v.is_bigendian = big_endian != 0;
    s.next(v.point_step);
    s.next(v.row_step);
    s.next(data_size);
    v.data = s.advance(data_size);
    v.data_size = data_size;
    s.next(dense);
  }
};
}  // namespace serialization
}  // namespace ros
