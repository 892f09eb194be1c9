// ROS1 bag -> plain structs, in bag-time order, through rosbag::View (librosbag-storage, no ROS master).
#include "liuw/io/bag_reader.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "liuw/io/ros_convert.hpp"

namespace liuw::io {
namespace {

enum class Kind { kImu, kLidar, kWheelOdometry, kWheelTwist, kUwbRange, kUwbPosition };

struct TopicSpec {
  const char* role;  ///< the config key, for messages
  std::string topic;
  std::vector<std::string> types;
  bool required;
};

Kind kind_of(const std::string& type) {
  static const std::map<std::string, Kind> kinds = {
      {"sensor_msgs/Imu", Kind::kImu},           {"sensor_msgs/PointCloud2", Kind::kLidar},
      {"nav_msgs/Odometry", Kind::kWheelOdometry}, {"geometry_msgs/TwistStamped", Kind::kWheelTwist},
      {"sensor_msgs/Range", Kind::kUwbRange},    {"geometry_msgs/PointStamped", Kind::kUwbPosition}};
  return kinds.at(type);
}

template <class Msg>
boost::shared_ptr<Msg> instantiate(const rosbag::MessageInstance& m) {
  boost::shared_ptr<Msg> msg = m.instantiate<Msg>();
  if (!msg) throw DecodeError("message is not a " + std::string(ros::message_traits::DataType<Msg>::value()));
  return msg;
}

std::string fmt_time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  return buf;
}

}  // namespace

struct BagReader::Impl {
  std::string path;
  LidarConfig lidar;
  rosbag::Bag bag;
  std::map<std::string, Kind> topics;  ///< topic -> how to decode it
  std::vector<std::string> pending_warnings;
  double t_begin = 0.0, t_end = 0.0;

  [[noreturn]] void fail(const std::string& why) const { throw BagError(path + ": " + why); }

  void open() {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail("no such file");
    if (std::filesystem::is_directory(path, ec)) fail("is a directory, not a bag file");
    try {
      bag.open(path, rosbag::bagmode::Read);
    } catch (const rosbag::BagUnindexedException&) {
      fail("the bag has no index (truncated or not closed properly); run `rosbag reindex` on it");
    } catch (const std::exception& e) {
      const std::string what = e.what();
      if (what.find("version line") != std::string::npos) fail("not a ROS1 bag (" + what + ")");
      fail("not a readable ROS1 bag: truncated or corrupt (" + what +
           "); `rosbag reindex` recovers the complete chunks of a truncated bag");
    }
  }

  void check_topic(const TopicSpec& spec, const std::map<std::string, std::set<std::string>>& in_bag) {
    if (spec.topic.empty()) return;  // sensor disabled in the config
    const auto it = in_bag.find(spec.topic);
    if (it == in_bag.end()) {
      std::string list;
      for (const auto& kv : in_bag) list += (list.empty() ? "" : ", ") + kv.first;
      const std::string why = "topic '" + spec.topic + "' (topics." + spec.role + ") is not in the bag (topics: " +
                              (list.empty() ? "none" : list) + ")";
      if (spec.required) fail(why);
      pending_warnings.push_back(path + ": " + why + "; that sensor is not used");
      return;
    }
    for (const std::string& type : it->second) {
      bool ok = false;
      for (const auto& accepted : spec.types) ok = ok || type == accepted;
      if (!ok) {
        std::string expected;
        for (const auto& accepted : spec.types) expected += (expected.empty() ? "" : " or ") + accepted;
        fail("topic '" + spec.topic + "' (topics." + spec.role + ") has type " + type + ", expected " + expected);
      }
    }
    if (it->second.size() != 1) fail("topic '" + spec.topic + "' has several message types");
    if (spec.required) {
      rosbag::View count(bag, rosbag::TopicQuery(spec.topic));
      if (count.size() == 0) fail("topic '" + spec.topic + "' (topics." + spec.role + ") has no messages");
    }
    topics[spec.topic] = kind_of(*it->second.begin());
  }

  void check_topics(const TopicsConfig& t) {
    std::map<std::string, std::set<std::string>> in_bag;
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) in_bag[c->topic].insert(c->datatype);
    if (all.size() > 0) {
      t_begin = all.getBeginTime().toSec();
      t_end = all.getEndTime().toSec();
    }
    const TopicSpec specs[] = {
        {"imu", t.imu, {"sensor_msgs/Imu"}, true},
        {"lidar", t.lidar, {"sensor_msgs/PointCloud2"}, true},
        {"wheel", t.wheel, {"nav_msgs/Odometry", "geometry_msgs/TwistStamped"}, false},
        {"uwb_range", t.uwb_range, {"sensor_msgs/Range"}, false},
        {"uwb_position", t.uwb_position, {"geometry_msgs/PointStamped"}, false}};
    for (const TopicSpec& spec : specs) check_topic(spec, in_bag);
  }

  /// Decodes one message and hands it to the visitor; DecodeError when the message is unusable.
  void deliver(const rosbag::MessageInstance& m, Kind kind, const BagVisitor& v, BagSummary& sum) const {
    switch (kind) {
      case Kind::kImu: {
        const ImuSample s = to_imu(*instantiate<sensor_msgs::Imu>(m));
        ++sum.imu;
        if (v.on_imu) v.on_imu(s);
        break;
      }
      case Kind::kLidar: {
        LidarScan scan = to_scan(*instantiate<sensor_msgs::PointCloud2>(m), lidar);
        ++sum.scans;
        if (v.on_scan) v.on_scan(std::move(scan));
        break;
      }
      case Kind::kWheelOdometry:
      case Kind::kWheelTwist: {
        const WheelSample s = kind == Kind::kWheelOdometry ? to_wheel(*instantiate<nav_msgs::Odometry>(m))
                                                           : to_wheel(*instantiate<geometry_msgs::TwistStamped>(m));
        ++sum.wheel;
        if (v.on_wheel) v.on_wheel(s);
        break;
      }
      case Kind::kUwbRange: {
        const UwbRange r = to_uwb_range(*instantiate<sensor_msgs::Range>(m));
        ++sum.uwb_ranges;
        if (v.on_uwb_range) v.on_uwb_range(r);
        break;
      }
      case Kind::kUwbPosition: {
        const UwbPosition p = to_uwb_position(*instantiate<geometry_msgs::PointStamped>(m));
        ++sum.uwb_positions;
        if (v.on_uwb_position) v.on_uwb_position(p);
        break;
      }
    }
  }
};

BagReader::BagReader(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar)
    : impl_(new Impl) {
  std::unique_ptr<Impl> guard(impl_);
  impl_->path = path;
  impl_->lidar = lidar;
  impl_->open();
  try {
    impl_->check_topics(topics);
  } catch (const rosbag::BagException& e) {
    impl_->fail(std::string("corrupt bag (") + e.what() + ")");
  }
  guard.release();
}

BagReader::~BagReader() { delete impl_; }

double BagReader::duration() const { return impl_->t_end - impl_->t_begin; }

BagSummary BagReader::read(const BagVisitor& visitor) {
  auto warn = [this](const std::string& w) {
    if (on_warning) on_warning(w);
  };
  for (const auto& w : impl_->pending_warnings) warn(w);
  BagSummary sum;
  sum.t_begin = impl_->t_begin;
  sum.t_end = impl_->t_end;
  std::vector<std::string> names;
  for (const auto& kv : impl_->topics) names.push_back(kv.first);
  const double span = impl_->t_end - impl_->t_begin;
  double next_progress = 0.0;
  double t_last = impl_->t_begin;
  try {
    rosbag::View view(impl_->bag, rosbag::TopicQuery(names));
    for (const rosbag::MessageInstance& m : view) {
      t_last = m.getTime().toSec();
      const Kind kind = impl_->topics.at(m.getTopic());
      try {
        impl_->deliver(m, kind, visitor, sum);
      } catch (const DecodeError& e) {
        ++sum.skipped;
        warn(impl_->path + ": " + m.getTopic() + " at t=" + fmt_time(t_last) + ": skipped: " + e.what());
      } catch (const ros::serialization::StreamOverrunException& e) {
        ++sum.skipped;
        warn(impl_->path + ": " + m.getTopic() + " at t=" + fmt_time(t_last) + ": skipped, malformed: " + e.what());
      }
      const double fraction = span > 0.0 ? (t_last - impl_->t_begin) / span : 1.0;
      if (visitor.on_progress && fraction >= next_progress) {
        visitor.on_progress(fraction);
        next_progress = fraction + 0.01;
      }
    }
  } catch (const ros::Exception& e) {  // rosbag::BagException and serialisation errors of the container
    throw BagError(impl_->path + ": read failed after t=" + fmt_time(t_last) + " (truncated or corrupt bag: " +
                   e.what() + ")");
  }
  if (visitor.on_progress) visitor.on_progress(1.0);
  return sum;
}

}  // namespace liuw::io
