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

#include "bag_index_stream.hpp"
#include "bag_salvage.hpp"
#include "pointcloud2_wire.hpp"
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
  static const std::map<std::string, Kind> kinds = {{"sensor_msgs/Imu", Kind::kImu},
                                                    {"sensor_msgs/PointCloud2", Kind::kLidar},
                                                    {"nav_msgs/Odometry", Kind::kWheelOdometry},
                                                    {"geometry_msgs/TwistStamped", Kind::kWheelTwist},
                                                    {"sensor_msgs/Range", Kind::kUwbRange},
                                                    {"geometry_msgs/PointStamped", Kind::kUwbPosition}};
  return kinds.at(type);
}

/// A message of an indexed bag, read through rosbag.
struct InstanceSource {
  const rosbag::MessageInstance& m;
  template <class Msg>
  boost::shared_ptr<Msg> get() const {
    boost::shared_ptr<Msg> msg = m.instantiate<Msg>();
    if (!msg) throw DecodeError("message is not a " + std::string(ros::message_traits::DataType<Msg>::value()));
    return msg;
  }
};

/// A message salvaged from the raw bytes of an unindexed bag.
struct BytesSource {
  const detail::SalvagedMessage& m;
  template <class Msg>
  boost::shared_ptr<Msg> get() const {
    auto msg = boost::make_shared<Msg>();
    ros::serialization::IStream stream(const_cast<uint8_t*>(m.data), static_cast<uint32_t>(m.size));
    ros::serialization::deserialize(stream, *msg);
    return msg;
  }
};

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
  std::unique_ptr<detail::BagSalvage> salvage;  ///< set when the bag has no index (cut short)
  /// Set for an indexed bag read chunk by chunk in View's order without rosbag's in-memory index (whose size grows
  /// with the messages); otherwise `bag` (rosbag::Bag) is open.
  std::unique_ptr<detail::BagIndexStream> stream;
  std::map<std::string, Kind> topics;           ///< topic -> how to decode it
  std::vector<std::string> pending_warnings;
  double t_begin = 0.0, t_end = 0.0;

  [[noreturn]] void fail(const std::string& why) const { throw BagError(path + ": " + why); }

  void open() {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail("no such file");
    if (std::filesystem::is_directory(path, ec)) fail("is a directory, not a bag file");
    if (std::filesystem::file_size(path, ec) == 0 && !ec) fail("empty file (0 bytes), not a bag");
    stream = detail::BagIndexStream::open(path);
    if (stream) return;
    open_rosbag();
  }

  void open_rosbag() {
    std::string what;
    try {
      bag.open(path, rosbag::bagmode::Read);
      return;
    } catch (const std::exception& e) {
      what = e.what();
    }
    if (what.find("version line") != std::string::npos) fail("not a ROS1 bag (" + what + ")");
    // No usable index: a bag cut short. Read its complete chunks, then report the truncation in read().
    salvage = std::make_unique<detail::BagSalvage>(path);
    if (salvage->topic_types().empty()) {
      fail("not a readable ROS1 bag: truncated or corrupt (" + what + "; no complete chunk: " + salvage->stop_reason() +
           ")");
    }
    pending_warnings.push_back(path + ": the bag has no index (truncated or not closed properly); reading its " +
                               std::to_string(salvage->topic_types().size()) + " topics from the complete chunks");
  }

  size_t message_count(const std::string& topic) {
    if (salvage) return salvage->count(topic);
    if (stream) return stream->count(topic);
    rosbag::View count(bag, rosbag::TopicQuery(topic));
    return count.size();
  }

  void check_topic(const TopicSpec& spec, const std::map<std::string, std::set<std::string>>& in_bag) {
    if (spec.topic.empty()) return;  // sensor disabled in the config
    const auto it = in_bag.find(spec.topic);
    if (it == in_bag.end()) {
      std::string list;
      for (const auto& kv : in_bag) list += (list.empty() ? "" : ", ") + kv.first;
      const std::string why = "topic '" + spec.topic + "' (topics." + spec.role +
                              ") is not in the bag (topics: " + (list.empty() ? "none" : list) + ")";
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
    if (spec.required && message_count(spec.topic) == 0) {
      fail("topic '" + spec.topic + "' (topics." + spec.role + ") has no messages");
    }
    topics[spec.topic] = kind_of(*it->second.begin());
  }

  void check_topics(const TopicsConfig& t) {
    std::map<std::string, std::set<std::string>> in_bag;
    if (salvage) {
      for (const auto& kv : salvage->topic_types()) in_bag[kv.first].insert(kv.second);
      t_begin = salvage->t_begin();
      t_end = salvage->t_end();
    } else if (stream) {
      for (const auto& kv : stream->connections()) in_bag[kv.second.topic].insert(kv.second.type);
      t_begin = stream->t_begin();
      t_end = stream->t_end();
    } else {
      rosbag::View all(bag);
      for (const rosbag::ConnectionInfo* c : all.getConnections()) in_bag[c->topic].insert(c->datatype);
      if (all.size() > 0) {
        t_begin = all.getBeginTime().toSec();
        t_end = all.getEndTime().toSec();
      }
    }
    const TopicSpec specs[] = {{"imu", t.imu, {"sensor_msgs/Imu"}, true},
                               {"lidar", t.lidar, {"sensor_msgs/PointCloud2"}, true},
                               {"wheel", t.wheel, {"nav_msgs/Odometry", "geometry_msgs/TwistStamped"}, false},
                               {"uwb_range", t.uwb_range, {"sensor_msgs/Range"}, false},
                               {"uwb_position", t.uwb_position, {"geometry_msgs/PointStamped"}, false}};
    for (const TopicSpec& spec : specs) check_topic(spec, in_bag);
  }

  /// With the stream: every connection of a used topic has its type's MD5 sum (rosbag's instantiate checks it per
  /// message; the stream's bytes are deserialised without that check).
  bool stream_md5_ok() const {
    for (const auto& [topic, kind] : topics) {
      const char* want = nullptr;
      switch (kind) {
        case Kind::kImu: want = ros::message_traits::MD5Sum<sensor_msgs::Imu>::value(); break;
        case Kind::kLidar: want = ros::message_traits::MD5Sum<sensor_msgs::PointCloud2>::value(); break;
        case Kind::kWheelOdometry: want = ros::message_traits::MD5Sum<nav_msgs::Odometry>::value(); break;
        case Kind::kWheelTwist: want = ros::message_traits::MD5Sum<geometry_msgs::TwistStamped>::value(); break;
        case Kind::kUwbRange: want = ros::message_traits::MD5Sum<sensor_msgs::Range>::value(); break;
        case Kind::kUwbPosition: want = ros::message_traits::MD5Sum<geometry_msgs::PointStamped>::value(); break;
      }
      for (const auto& kv : stream->connections())
        if (kv.second.topic == topic && kv.second.md5sum != want) return false;
    }
    return true;
  }

  /// Decodes one message and hands it to the visitor; DecodeError when the message is unusable.
  template <class Source>
  void deliver(const Source& m, Kind kind, const BagVisitor& v, BagSummary& sum) const {
    switch (kind) {
      case Kind::kImu: {
        const ImuSample s = to_imu(*m.template get<sensor_msgs::Imu>());
        ++sum.imu;
        if (v.on_imu) v.on_imu(s);
        break;
      }
      case Kind::kLidar: {
        // Decoded in place from the bag's buffer (pointcloud2_wire.hpp): no copy of the cloud's data first.
        LidarScan scan = to_scan(m.template get<detail::PointCloud2Wire>()->view, lidar);
        ++sum.scans;
        if (v.on_scan) v.on_scan(std::move(scan));
        break;
      }
      case Kind::kWheelOdometry:
      case Kind::kWheelTwist: {
        const WheelSample s = kind == Kind::kWheelOdometry ? to_wheel(*m.template get<nav_msgs::Odometry>())
                                                           : to_wheel(*m.template get<geometry_msgs::TwistStamped>());
        ++sum.wheel;
        if (v.on_wheel) v.on_wheel(s);
        break;
      }
      case Kind::kUwbRange: {
        const UwbRange r = to_uwb_range(*m.template get<sensor_msgs::Range>());
        ++sum.uwb_ranges;
        if (v.on_uwb_range) v.on_uwb_range(r);
        break;
      }
      case Kind::kUwbPosition: {
        const UwbPosition p = to_uwb_position(*m.template get<geometry_msgs::PointStamped>());
        ++sum.uwb_positions;
        if (v.on_uwb_position) v.on_uwb_position(p);
        break;
      }
    }
  }
};

BagReader::BagReader(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar) : impl_(new Impl) {
  std::unique_ptr<Impl> guard(impl_);
  impl_->path = path;
  impl_->lidar = lidar;
  impl_->open();
  try {
    impl_->check_topics(topics);
    if (impl_->stream && !impl_->stream_md5_ok()) {  // let rosbag report the mismatching messages, as ever
      impl_->stream.reset();
      impl_->topics.clear();
      impl_->pending_warnings.clear();
      impl_->open_rosbag();
      impl_->check_topics(topics);
    }
  } catch (const rosbag::BagException& e) {
    impl_->fail(std::string("corrupt bag (") + e.what() + ")");
  }
  guard.release();
}

BagReader::~BagReader() { delete impl_; }

double BagReader::duration() const { return impl_->t_end - impl_->t_begin; }

BagSummary BagReader::read(const BagVisitor& visitor) {
  Impl& im = *impl_;
  auto warn = [this](const std::string& w) {
    if (on_warning) on_warning(w);
  };
  for (const auto& w : im.pending_warnings) warn(w);
  BagSummary sum;
  sum.t_begin = im.t_begin;
  sum.t_end = im.t_end;
  const double span = im.t_end - im.t_begin;
  double next_progress = 0.0;
  double t_last = im.t_begin;
  // One message: decode and deliver, or skip it with a warning.
  auto step = [&](const auto& source, const std::string& topic, double t) {
    t_last = t;
    const auto it = im.topics.find(topic);
    if (it == im.topics.end()) return;
    try {
      im.deliver(source, it->second, visitor, sum);
    } catch (const DecodeError& e) {
      ++sum.skipped;
      warn(im.path + ": " + topic + " at t=" + fmt_time(t) + ": skipped: " + e.what());
    } catch (const ros::serialization::StreamOverrunException& e) {
      ++sum.skipped;
      warn(im.path + ": " + topic + " at t=" + fmt_time(t) + ": skipped, malformed: " + e.what());
    }
    const double fraction = span > 0.0 ? (t - im.t_begin) / span : 1.0;
    if (visitor.on_progress && fraction >= next_progress) {
      visitor.on_progress(fraction);
      next_progress = fraction + 0.01;
    }
  };
  if (im.salvage) {
    im.salvage->for_each([&](const detail::SalvagedMessage& m) { step(BytesSource{m}, *m.topic, m.t); });
    const std::string reason = im.salvage->stop_reason().empty() ? "" : "; " + im.salvage->stop_reason();
    throw BagError(im.path + ": truncated bag (no index): read " +
                   std::to_string(sum.imu + sum.scans + sum.wheel + sum.uwb_ranges + sum.uwb_positions + sum.skipped) +
                   " messages up to t=" + fmt_time(t_last) + reason);
  }
  std::vector<std::string> names;
  for (const auto& kv : im.topics) names.push_back(kv.first);
  if (im.stream) {
    try {
      im.stream->for_each(std::set<std::string>(names.begin(), names.end()),
                          [&](const detail::SalvagedMessage& m) { step(BytesSource{m}, *m.topic, m.t); });
    } catch (const BagError& e) {  // the stream's own errors (the visitor's pass through)
      throw BagError(im.path + ": read failed after t=" + fmt_time(t_last) + " (truncated or corrupt bag: " +
                     e.what() + ")");
    }
    if (visitor.on_progress) visitor.on_progress(1.0);
    return sum;
  }
  try {
    rosbag::View view(im.bag, rosbag::TopicQuery(names));
    for (const rosbag::MessageInstance& m : view) step(InstanceSource{m}, m.getTopic(), m.getTime().toSec());
  } catch (const ros::Exception& e) {  // rosbag::BagException and serialisation errors of the container
    throw BagError(im.path + ": read failed after t=" + fmt_time(t_last) + " (truncated or corrupt bag: " + e.what() +
                   ")");
  }
  if (visitor.on_progress) visitor.on_progress(1.0);
  return sum;
}

}  // namespace liuw::io
