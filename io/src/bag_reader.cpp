// ROS1 bag -> plain structs, in bag-time order: streamed through the bag's index in rosbag::View's order
// (bag_index_stream.hpp), or through rosbag::View (librosbag-storage, no ROS master) for the bags the stream leaves
// to rosbag and when a used topic's MD5 sum is not its type's (rosbag then skips those messages, as ever).
// Standard messages are instantiated by librosbag (ros_convert.cpp); Livox CustomMsg, which has no C++ type here,
// is decoded from its bytes with the definition stored in the bag's connection header (livox.cpp).
#include "liuw/io/bag_reader.hpp"

#include <rosbag/view.h>

#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include "container.hpp"
#include "convert_common.hpp"
#include "liuw/io/ros_convert.hpp"
#include "livox.hpp"
#include "pointcloud2_wire.hpp"
#include "ros1_bag.hpp"
#include "topic_roles.hpp"
#include "warning_limiter.hpp"

namespace liuw::io {
namespace {

using detail::Kind;

/// A message of an indexed bag, read through rosbag.
struct InstanceSource {
  const rosbag::MessageInstance& m;
  template <class Msg>
  boost::shared_ptr<Msg> get() const {
    boost::shared_ptr<Msg> msg = m.instantiate<Msg>();
    if (!msg) throw DecodeError("message is not a " + std::string(ros::message_traits::DataType<Msg>::value()));
    return msg;
  }
  /// The serialised bytes (for types decoded by liuw itself).
  const std::vector<uint8_t>& bytes(std::vector<uint8_t>& buffer) const {
    buffer.resize(m.size());
    ros::serialization::OStream out(buffer.data(), static_cast<uint32_t>(buffer.size()));
    m.write(out);
    return buffer;
  }
};

/// A message from the raw bytes of the bag (salvaged from an unindexed bag, or streamed).
struct BytesSource {
  const detail::SalvagedMessage& m;
  template <class Msg>
  boost::shared_ptr<Msg> get() const {
    auto msg = boost::make_shared<Msg>();
    ros::serialization::IStream stream(const_cast<uint8_t*>(m.data), static_cast<uint32_t>(m.size));
    ros::serialization::deserialize(stream, *msg);
    return msg;
  }
  const std::vector<uint8_t>& bytes(std::vector<uint8_t>& buffer) const {
    buffer.assign(m.data, m.data + m.size);
    return buffer;
  }
};

}  // namespace

struct BagReader::Impl {
  explicit Impl(const std::string& p) : bag(p) {}
  detail::Ros1Bag bag;
  LidarConfig lidar;
  DecodeOptions decode;
  std::map<std::string, Kind> topics;  ///< topic -> how to decode it
  std::map<std::string, std::unique_ptr<detail::LivoxDecoder>> livox;
  std::vector<std::string> pending_warnings;
  std::vector<uint8_t> buffer;
  LidarScan livox_scan;

  const std::string& path() const { return bag.path; }
  [[noreturn]] void fail(const std::string& why) const { throw BagError(path() + ": " + why); }

  void check_topics(const TopicsConfig& t) {
    for (const std::string& n : bag.info.notes) pending_warnings.push_back(path() + ": " + n);
    detail::TopicSelection sel = detail::select_topics(path(), bag.info.topics, t);
    topics = std::move(sel.kinds);
    for (auto& w : sel.warnings) pending_warnings.push_back(std::move(w));
    for (const auto& kv : topics) {
      if (kv.second != Kind::kLivox) continue;
      for (const TopicInfo& ti : bag.info.topics) {
        if (ti.name != kv.first) continue;
        try {
          livox[kv.first] = std::make_unique<detail::LivoxDecoder>(ti.type, ti.definition, detail::Wire::kRos1);
        } catch (const DecodeError& e) {
          fail("topic '" + kv.first + "' (" + ti.type + "): " + e.what());
        }
      }
    }
  }

  /// With the stream: every connection of a used topic has its type's MD5 sum (rosbag's instantiate checks it per
  /// message; the stream's bytes are deserialised without that check). Livox is decoded by its definition.
  bool stream_md5_ok() const {
    for (const auto& [topic, kind] : topics) {
      const char* want = nullptr;
      switch (kind) {
        case Kind::kImu: want = ros::message_traits::MD5Sum<sensor_msgs::Imu>::value(); break;
        case Kind::kCloud: want = ros::message_traits::MD5Sum<detail::PointCloud2Wire>::value(); break;
        case Kind::kLivox: continue;
        case Kind::kWheelOdometry: want = ros::message_traits::MD5Sum<nav_msgs::Odometry>::value(); break;
        case Kind::kWheelTwist: want = ros::message_traits::MD5Sum<geometry_msgs::TwistStamped>::value(); break;
        case Kind::kUwbRange: want = ros::message_traits::MD5Sum<sensor_msgs::Range>::value(); break;
        case Kind::kUwbPosition: want = ros::message_traits::MD5Sum<geometry_msgs::PointStamped>::value(); break;
      }
      for (const auto& kv : bag.stream->connections())
        if (kv.second.topic == topic && kv.second.md5sum != want) return false;
    }
    return true;
  }

  /// Decodes one message and hands it to the visitor; DecodeError when the message is unusable.
  template <class Source>
  void deliver(const Source& m, const std::string& topic, Kind kind, const BagVisitor& v, BagSummary& sum) {
    switch (kind) {
      case Kind::kImu: {
        const ImuSample s = to_imu(*m.template get<sensor_msgs::Imu>());
        ++sum.imu;
        if (v.on_imu) v.on_imu(s);
        break;
      }
      case Kind::kCloud: {
        // Decoded in place from the bag's buffer (pointcloud2_wire.hpp): no copy of the cloud's data first.
        LidarScan scan = to_scan(m.template get<detail::PointCloud2Wire>()->view, lidar);
        ++sum.scans;
        if (v.on_scan) v.on_scan(std::move(scan));
        break;
      }
      case Kind::kLivox: {
        const std::vector<uint8_t>& b = m.bytes(buffer);
        LidarScan scan;
        livox.at(topic)->decode(b.data(), b.size(), decode, scan);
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

BagReader::BagReader(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar)
    : impl_(new Impl(path)) {
  std::unique_ptr<Impl> guard(impl_);
  impl_->lidar = lidar;
  impl_->decode = detail::decode_options_of(lidar);
  impl_->check_topics(topics);
  if (impl_->bag.stream && !impl_->stream_md5_ok()) {  // let rosbag report the mismatching messages, as ever
    impl_->bag.use_rosbag();
    impl_->topics.clear();
    impl_->livox.clear();
    impl_->pending_warnings.clear();
    impl_->check_topics(topics);
  }
  guard.release();
}

BagReader::~BagReader() {
  delete impl_;
}

const SourceInfo& BagReader::info() const {
  return impl_->bag.info;
}

BagSummary BagReader::read(const BagVisitor& visitor) {
  Impl& im = *impl_;
  detail::WarningLimiter warn(on_warning);
  for (const auto& w : im.pending_warnings) warn.always(w);
  BagSummary sum;
  sum.t_begin = im.bag.info.t_begin;
  sum.t_end = im.bag.info.t_end;
  const detail::TimeWindow window{visitor.t_from, visitor.t_to};
  detail::ReadProgress progress(visitor, im.bag.info);
  double t_last = std::max(visitor.t_from, sum.t_begin);
  // One message: decode and deliver, or skip it with a warning.
  auto step = [&](const auto& source, const std::string& topic, double t) {
    if (!window.contains(t)) return;  // outside the window (the index's margin, or an unindexed bag)
    t_last = t;
    const auto it = im.topics.find(topic);
    if (it == im.topics.end()) return;
    try {
      im.deliver(source, topic, it->second, visitor, sum);
    } catch (const DecodeError& e) {
      ++sum.skipped;
      warn.skipped(topic, im.path() + ": " + topic + " at t=" + detail::fmt_time(t) + ": skipped: ", e.what());
    } catch (const ros::serialization::StreamOverrunException& e) {
      ++sum.skipped;
      warn.skipped(topic,
                   im.path() + ": " + topic + " at t=" + detail::fmt_time(t) + ": skipped, malformed: ", e.what());
    }
    progress.at(t);
  };
  if (im.bag.salvage) {
    im.bag.salvage->for_each([&](const detail::SalvagedMessage& m) { step(BytesSource{m}, *m.topic, m.t); });
    warn.finish();
    const std::string reason = im.bag.salvage->stop_reason().empty() ? "" : "; " + im.bag.salvage->stop_reason();
    throw BagError(im.path() + ": truncated bag (no index): read " +
                   std::to_string(sum.imu + sum.scans + sum.wheel + sum.uwb_ranges + sum.uwb_positions + sum.skipped) +
                   " messages up to t=" + detail::fmt_time(t_last) + reason);
  }
  if (progress.empty()) {  // the window lies outside the bag
    progress.done();
    return sum;
  }
  std::vector<std::string> names;
  for (const auto& kv : im.topics) names.push_back(kv.first);
  auto failed = [&](const std::exception& e) {
    warn.finish();
    return BagError(im.path() + ": read failed after t=" + detail::fmt_time(t_last) + " (truncated or corrupt bag: " +
                    e.what() + ")");
  };
  try {
    if (im.bag.stream) {
      detail::ros1_stream(*im.bag.stream, names, window, im.bag.info, [&](const detail::BagIndexStream::Message& m) {
        step(BytesSource{{&m.connection->topic, m.t, m.data, m.size}}, m.connection->topic, m.t);
      });
    } else {
      const auto view = detail::ros1_view(im.bag.bag, names, window, im.bag.info);
      for (const rosbag::MessageInstance& m : *view) step(InstanceSource{m}, m.getTopic(), m.getTime().toSec());
    }
  } catch (const ros::Exception& e) {  // rosbag::BagException and serialisation errors of the container
    throw failed(e);
  } catch (const detail::BagStreamError& e) {
    throw failed(e);
  }
  warn.finish();
  progress.done();
  return sum;
}

}  // namespace liuw::io
