// Encoders and definitions of the messages liuw writes. The field lines follow the .msg files of ROS 2 Humble
// (and ROS1 for the Livox type); only field lines are given, without the original comments.
#include "msg_encode.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <vector>

namespace liuw::io::detail {
namespace {

struct Def {
  const char* fields;
  std::vector<std::string> deps;  ///< nested types, ROS1 spelling
};

/// ROS 2 field lines (ROS1 differs only in std_msgs/Header and the Livox package name).
const std::map<std::string, Def>& defs() {
  static const std::map<std::string, Def> d = {
      {"builtin_interfaces/Time", {"int32 sec\nuint32 nanosec\n", {}}},
      {"std_msgs/Header", {"builtin_interfaces/Time stamp\nstring frame_id\n", {"builtin_interfaces/Time"}}},
      {"sensor_msgs/PointField",
       {"uint8 INT8 = 1\nuint8 UINT8 = 2\nuint8 INT16 = 3\nuint8 UINT16 = 4\nuint8 INT32 = 5\nuint8 UINT32 = 6\n"
        "uint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n",
        {}}},
      {"sensor_msgs/PointCloud2",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
        "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
        {"std_msgs/Header", "sensor_msgs/PointField"}}},
      {"geometry_msgs/Quaternion", {"float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", {}}},
      {"geometry_msgs/Vector3", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Point", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Pose",
       {"Point position\nQuaternion orientation\n", {"geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/PoseWithCovariance", {"Pose pose\nfloat64[36] covariance\n", {"geometry_msgs/Pose"}}},
      {"geometry_msgs/Twist", {"Vector3 linear\nVector3 angular\n", {"geometry_msgs/Vector3"}}},
      {"geometry_msgs/TwistWithCovariance", {"Twist twist\nfloat64[36] covariance\n", {"geometry_msgs/Twist"}}},
      {"sensor_msgs/Imu",
       {"std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
        "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
        "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
        {"std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"}}},
      {"nav_msgs/Odometry",
       {"std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        {"std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance"}}},
      {"sensor_msgs/Range",
       {"uint8 ULTRASOUND=0\nuint8 INFRARED=1\nstd_msgs/Header header\nuint8 radiation_type\nfloat32 field_of_view\n"
        "float32 min_range\nfloat32 max_range\nfloat32 range\n",
        {"std_msgs/Header"}}},
      {"geometry_msgs/PointStamped",
       {"std_msgs/Header header\nPoint point\n", {"std_msgs/Header", "geometry_msgs/Point"}}},
      {"livox_ros_driver2/CustomPoint",
       {"uint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\nuint8 line\n", {}}},
      {"livox_ros_driver2/CustomMsg",
       {"std_msgs/Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\nCustomPoint[] "
        "points\n",
        {"std_msgs/Header", "livox_ros_driver2/CustomPoint"}}},
      // ROS1 (only the Livox message is written as bytes by liuw; roscpp writes the others).
      {"ros1:std_msgs/Header", {"uint32 seq\ntime stamp\nstring frame_id\n", {}}},
      {"ros1:livox_ros_driver/CustomPoint",
       {"uint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\nuint8 line\n", {}}},
      {"ros1:livox_ros_driver/CustomMsg",
       {"Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\nCustomPoint[] points\n",
        {"std_msgs/Header", "livox_ros_driver/CustomPoint"}}},
  };
  return d;
}

const Def& def(const std::string& name, Wire wire) {
  const auto& d = defs();
  if (wire == Wire::kRos1) {
    const auto it = d.find("ros1:" + name);
    if (it != d.end()) return it->second;
  }
  const auto it = d.find(name);
  if (it == d.end()) throw BagWriteError("no message definition for " + name);
  return it->second;
}

void append_deps(const std::string& name, Wire wire, std::vector<std::string>& order) {
  for (const std::string& dep : def(name, wire).deps) {
    if (std::find(order.begin(), order.end(), dep) != order.end()) continue;
    order.push_back(dep);
    append_deps(dep, wire, order);
  }
}

std::string full_text(const std::string& name, Wire wire) {
  std::string text = def(name, wire).fields;
  std::vector<std::string> order;
  append_deps(name, wire, order);
  for (const std::string& dep : order) {
    text += std::string(80, '=') + "\nMSG: " + dep + "\n" + def(dep, wire).fields;
  }
  return text;
}

void put_field(WireWriter& w, const char* name, uint32_t offset, uint8_t datatype) {
  w.put_string(name);
  w.put<uint32_t>(offset);
  w.put<uint8_t>(datatype);
  w.put<uint32_t>(1);
}

void put_vec3(WireWriter& w, double x, double y, double z) {
  w.put<double>(x);
  w.put<double>(y);
  w.put<double>(z);
}

void put_zeros(WireWriter& w, size_t n) {
  for (size_t i = 0; i < n; ++i) w.put<double>(0.0);
}

template <typename T>
void put_raw(uint8_t* dst, T value) {
  std::memcpy(dst, &value, sizeof(T));
}

}  // namespace

uint64_t stamp_ns(double t) {
  if (!(t >= 0.0) || !std::isfinite(t)) throw BagWriteError("bag writer: invalid message time " + std::to_string(t));
  return static_cast<uint64_t>(std::llround(t * 1e9));
}

std::string type_name(const std::string& ros1_name, Wire wire) {
  if (wire == Wire::kRos1) return ros1_name;
  const size_t s = ros1_name.find('/');
  return ros1_name.substr(0, s) + "/msg" + ros1_name.substr(s);
}

const std::string& definition_of(const std::string& type, Wire wire) {
  const size_t m = type.find("/msg/");
  const std::string ros1_name = m == std::string::npos ? type : type.substr(0, m) + type.substr(m + 4);
  static std::mutex mu;
  static std::map<std::pair<std::string, Wire>, std::string> cache;  // node-based: references stay valid
  std::lock_guard<std::mutex> lock(mu);
  auto& text = cache[{ros1_name, wire}];
  if (text.empty()) text = full_text(ros1_name, wire);
  return text;
}

const char* livox_ros1_md5() {
  return "e4d6829bdfe657cb6c21a746c86b21a6";
}

std::string cloud_type(CloudLayout layout, Wire wire) {
  if (layout != CloudLayout::kLivox) return type_name("sensor_msgs/PointCloud2", wire);
  return wire == Wire::kRos1 ? "livox_ros_driver/CustomMsg" : type_name("livox_ros_driver2/CustomMsg", wire);
}

void encode_cloud(WireWriter& w, const LidarScan& scan, CloudLayout layout, uint32_t seq, const std::string& frame) {
  w.reset();
  const uint64_t t0 = stamp_ns(scan.t_start);
  w.put_header(seq, t0, frame);
  const auto n = static_cast<uint32_t>(scan.points.size());
  if (layout == CloudLayout::kLivox) {
    w.put<uint64_t>(t0);  // timebase: the time of the sweep start
    w.put<uint32_t>(n);
    w.put<uint8_t>(0);  // lidar_id
    for (int i = 0; i < 3; ++i) w.put<uint8_t>(0);
    w.put<uint32_t>(n);
    for (const LidarPoint& p : scan.points) {
      w.put<uint32_t>(static_cast<uint32_t>(std::llround(static_cast<double>(p.dt) * 1e9)));
      w.put<float>(p.p_L.x());
      w.put<float>(p.p_L.y());
      w.put<float>(p.p_L.z());
      w.put<uint8_t>(static_cast<uint8_t>(std::clamp(std::lround(p.intensity), 0L, 255L)));
      w.put<uint8_t>(0);  // tag
      w.put<uint8_t>(static_cast<uint8_t>(std::min<uint16_t>(p.ring, 255)));
    }
    return;
  }
  const bool rs = layout == CloudLayout::kRobosense;
  const uint32_t step = rs ? 26 : 22;
  w.put<uint32_t>(1);  // height
  w.put<uint32_t>(n);  // width
  w.put<uint32_t>(6);  // fields
  put_field(w, "x", 0, 7);
  put_field(w, "y", 4, 7);
  put_field(w, "z", 8, 7);
  put_field(w, "intensity", 12, 7);
  put_field(w, "ring", 16, 4);
  if (rs) {
    put_field(w, "timestamp", 18, 8);
  } else {
    put_field(w, "time", 18, 7);
  }
  w.put<uint8_t>(0);  // is_bigendian
  w.put<uint32_t>(step);
  w.put<uint32_t>(step * n);
  w.put<uint32_t>(step * n);
  uint8_t* d = w.grow(size_t{step} * n);
  for (const LidarPoint& p : scan.points) {
    put_raw(d + 0, p.p_L.x());
    put_raw(d + 4, p.p_L.y());
    put_raw(d + 8, p.p_L.z());
    put_raw(d + 12, p.intensity);
    put_raw(d + 16, p.ring);
    if (rs) {
      put_raw(d + 18, scan.t_start + static_cast<double>(p.dt));
    } else {
      put_raw(d + 18, p.dt);
    }
    d += step;
  }
  w.put<uint8_t>(1);  // is_dense
}

void encode_imu(WireWriter& w, const ImuSample& imu, uint32_t seq, const std::string& frame) {
  w.reset();
  w.put_header(seq, stamp_ns(imu.t), frame);
  put_vec3(w, 0.0, 0.0, 0.0);
  w.put<double>(1.0);   // orientation w
  w.put<double>(-1.0);  // orientation_covariance[0] = -1: no orientation
  put_zeros(w, 8);
  put_vec3(w, imu.gyro.x(), imu.gyro.y(), imu.gyro.z());
  put_zeros(w, 9);
  put_vec3(w, imu.accel.x(), imu.accel.y(), imu.accel.z());
  put_zeros(w, 9);
}

void encode_odometry(WireWriter& w, const WheelSample& wheel, uint32_t seq, const std::string& frame,
                     const std::string& child_frame) {
  w.reset();
  w.put_header(seq, stamp_ns(wheel.t), frame);
  w.put_string(child_frame);
  put_vec3(w, 0.0, 0.0, 0.0);  // pose.pose.position
  put_vec3(w, 0.0, 0.0, 0.0);  // orientation x y z
  w.put<double>(1.0);          // orientation w
  put_zeros(w, 36);
  put_vec3(w, wheel.v_W.x(), 0.0, 0.0);
  put_vec3(w, 0.0, 0.0, wheel.yaw_rate);
  put_zeros(w, 36);
}

void encode_range(WireWriter& w, const UwbRange& range, uint32_t seq, const RangeLimits& limits) {
  w.reset();
  w.put_header(seq, stamp_ns(range.t), "anchor_" + std::to_string(range.anchor_id));
  w.put<uint8_t>(0);  // ULTRASOUND: the message has no UWB code (docs/simulator.md)
  w.put<float>(static_cast<float>(2.0 * M_PI));
  w.put<float>(limits.min_range);
  w.put<float>(limits.max_range);
  w.put<float>(static_cast<float>(range.range));
}

void encode_point_stamped(WireWriter& w, const UwbPosition& position, uint32_t seq, const std::string& frame) {
  w.reset();
  w.put_header(seq, stamp_ns(position.t), frame);
  put_vec3(w, position.p_G_U.x(), position.p_G_U.y(), position.p_G_U.z());
}

}  // namespace liuw::io::detail
