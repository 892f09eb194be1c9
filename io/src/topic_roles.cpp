// Message types per sensor role, the notes for sensor types liuw does not read, and the topic check.
#include "topic_roles.hpp"

#include <set>

namespace liuw::io::detail {
namespace {

struct Role {
  const char* key;  ///< config key under topics:
  const std::string* topic;
  std::vector<std::string> types;  ///< accepted, ROS1 spelling
  bool required;
};

bool ros2_style(const std::vector<TopicInfo>& topics) {
  for (const TopicInfo& t : topics) {
    if (t.type.find("/msg/") != std::string::npos) return true;
  }
  return false;
}

/// "pkg/Type" in the bag's style ("pkg/msg/Type" for ROS 2 bags).
std::string styled(const std::string& ros1_type, bool ros2) {
  if (!ros2) return ros1_type;
  const size_t s = ros1_type.find('/');
  return ros1_type.substr(0, s) + "/msg" + ros1_type.substr(s);
}

}  // namespace

std::string ros1_type_name(const std::string& type) {
  const size_t a = type.find("/msg/");
  if (a != std::string::npos && type.find('/', a + 5) == std::string::npos)
    return type.substr(0, a) + type.substr(a + 4);
  return type;
}

std::optional<Kind> kind_of_type(const std::string& type) {
  static const std::map<std::string, Kind> kinds = {{"sensor_msgs/Imu", Kind::kImu},
                                                    {"sensor_msgs/PointCloud2", Kind::kCloud},
                                                    {"livox_ros_driver/CustomMsg", Kind::kLivox},
                                                    {"livox_ros_driver2/CustomMsg", Kind::kLivox},
                                                    {"nav_msgs/Odometry", Kind::kWheelOdometry},
                                                    {"geometry_msgs/TwistStamped", Kind::kWheelTwist},
                                                    {"sensor_msgs/Range", Kind::kUwbRange},
                                                    {"geometry_msgs/PointStamped", Kind::kUwbPosition}};
  const auto it = kinds.find(ros1_type_name(type));
  if (it == kinds.end()) return std::nullopt;
  return it->second;
}

std::string unsupported_type_note(const std::string& type) {
  static const std::map<std::string, std::string> notes = {
      {"velodyne_msgs/VelodyneScan",
       "raw Velodyne packets, not points: convert them to sensor_msgs/PointCloud2 with velodyne_pointcloud's "
       "transform node (ROS1 and ROS 2) or tier4/nebula's Velodyne driver while replaying the bag, and record "
       "the cloud topic"},
      {"ouster_ros/PacketMsg",
       "raw Ouster packets, not points: convert them with ouster-ros's os_cloud node (replay the bag with the "
       "driver's replay launch file and the sensor metadata), which publishes sensor_msgs/PointCloud2 and "
       "sensor_msgs/Imu; record those topics"},
      {"ouster_sensor_msgs/PacketMsg",
       "raw Ouster packets, not points: convert them with ouster-ros's os_cloud node (replay the bag with the "
       "driver's replay launch file and the sensor metadata), which publishes sensor_msgs/PointCloud2 and "
       "sensor_msgs/Imu; record those topics"},
      {"pandar_msgs/PandarScan",
       "raw Hesai packets, not points: convert them with Hesai's ROS driver (HesaiLidar_General_ROS or "
       "HesaiLidar_ROS_2.0) while replaying the bag, and record its sensor_msgs/PointCloud2 topic"},
      {"rslidar_msgs/rslidarScan",
       "raw RoboSense packets, not points: convert them with rslidar_sdk (msg_source: packets from a bag) and "
       "record its sensor_msgs/PointCloud2 topic"},
      {"rslidar_msg/RslidarPacket",
       "raw RoboSense packets, not points: convert them with rslidar_sdk (msg_source: packets from a bag) and "
       "record its sensor_msgs/PointCloud2 topic"},
      {"nebula_msgs/NebulaPackets",
       "raw LiDAR packets (tier4/nebula), not points: convert them with the nebula driver of the sensor while "
       "replaying the bag, and record its sensor_msgs/PointCloud2 topic"},
      {"sensor_msgs/LaserScan",
       "a 2D laser scan, not a 3D point cloud: liuw needs sensor_msgs/PointCloud2 (or Livox CustomMsg) from a 3D "
       "LiDAR"},
      {"sensor_msgs/PointCloud",
       "the old sensor_msgs/PointCloud format: convert it to sensor_msgs/PointCloud2 (point_cloud_converter)"},
  };
  const auto it = notes.find(ros1_type_name(type));
  return it == notes.end() ? std::string() : it->second;
}

TopicSelection select_topics(const std::string& path, const std::vector<TopicInfo>& topics, const TopicsConfig& t) {
  TopicSelection sel;
  const bool ros2 = ros2_style(topics);
  std::map<std::string, std::vector<const TopicInfo*>> by_name;
  for (const TopicInfo& ti : topics) by_name[ti.name].push_back(&ti);
  auto fail = [&](const std::string& why) -> void { throw BagError(path + ": " + why); };
  // The LiDAR first: a bag of raw packets is then named as such before anything else.
  const Role roles[] = {{"lidar",
                         &t.lidar,
                         {"sensor_msgs/PointCloud2", "livox_ros_driver/CustomMsg", "livox_ros_driver2/CustomMsg"},
                         true},
                        {"imu", &t.imu, {"sensor_msgs/Imu"}, true},
                        {"wheel", &t.wheel, {"nav_msgs/Odometry", "geometry_msgs/TwistStamped"}, false},
                        {"uwb_range", &t.uwb_range, {"sensor_msgs/Range"}, false},
                        {"uwb_position", &t.uwb_position, {"geometry_msgs/PointStamped"}, false}};
  for (const Role& role : roles) {
    const std::string& topic = *role.topic;
    if (topic.empty()) continue;  // sensor disabled in the config
    const auto it = by_name.find(topic);
    if (it == by_name.end()) {
      std::string list, hints;
      for (const auto& kv : by_name) {
        list += (list.empty() ? "" : ", ") + kv.first;
        for (const TopicInfo* ti : kv.second) {
          const std::string note = unsupported_type_note(ti->type);
          if (!note.empty() && std::string(role.key) == "lidar")
            hints += "; " + kv.first + " has type " + ti->type + ": " + note;
        }
      }
      const std::string why = "topic '" + topic + "' (topics." + role.key +
                              ") is not in the bag (topics: " + (list.empty() ? "none" : list) + ")" + hints;
      if (role.required) fail(why);
      sel.warnings.push_back(path + ": " + why + "; that sensor is not used");
      continue;
    }
    for (const TopicInfo* ti : it->second) {
      const std::string type = ros1_type_name(ti->type);
      bool ok = false;
      for (const auto& accepted : role.types) ok = ok || type == accepted;
      if (ok) continue;
      const std::string note = unsupported_type_note(ti->type);
      if (!note.empty()) {
        fail("topic '" + topic + "' (topics." + role.key + ") has type " + ti->type + ": " + note);
      }
      std::string expected;
      for (const auto& accepted : role.types) expected += (expected.empty() ? "" : " or ") + styled(accepted, ros2);
      fail("topic '" + topic + "' (topics." + role.key + ") has type " + ti->type + ", expected " + expected);
    }
    if (it->second.size() != 1) fail("topic '" + topic + "' has several message types");
    if (role.required && it->second.front()->count == 0) {
      fail("topic '" + topic + "' (topics." + role.key + ") has no messages");
    }
    sel.kinds[topic] = *kind_of_type(it->second.front()->type);
  }
  return sel;
}

}  // namespace liuw::io::detail
