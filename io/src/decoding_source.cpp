// A Source over any Container whose messages liuw decodes itself (MCAP, rosbag2; ROS1 or CDR serialisation):
// the same topic checks as the ROS1 reader, then one decoder per message kind (msg_decode.cpp, livox.cpp).
#include <map>
#include <memory>

#include "container.hpp"
#include "convert_common.hpp"
#include "livox.hpp"
#include "msg_decode.hpp"
#include "topic_roles.hpp"
#include "warning_limiter.hpp"

namespace liuw::io::detail {
namespace {

class DecodingSource : public Source {
 public:
  DecodingSource(std::unique_ptr<Container> c, const TopicsConfig& topics, const LidarConfig& lidar)
      : c_(std::move(c)), decode_(decode_options_of(lidar)) {
    const SourceInfo& in = c_->info();
    TopicSelection sel = select_topics(in.path, in.topics, topics);
    kinds_ = std::move(sel.kinds);
    for (const std::string& n : in.notes) pending_.push_back(in.path + ": " + n);
    for (auto& w : sel.warnings) pending_.push_back(std::move(w));
    for (const auto& kv : kinds_) {
      for (const TopicInfo& t : in.topics) {
        if (t.name != kv.first) continue;
        if (t.encoding != "cdr" && t.encoding != "ros1") {
          throw BagError(in.path + ": topic '" + t.name + "' is serialised as '" + t.encoding +
                         "'; liuw decodes cdr (ROS 2) and ros1");
        }
        if (kv.second != Kind::kLivox) continue;
        try {
          livox_[t.name] =
              std::make_unique<LivoxDecoder>(t.type, t.definition, t.encoding == "ros1" ? Wire::kRos1 : Wire::kCdr);
        } catch (const DecodeError& e) {
          throw BagError(in.path + ": topic '" + t.name + "' (" + t.type + "): " + e.what());
        }
      }
    }
  }

  const SourceInfo& info() const override { return c_->info(); }

  BagSummary read(const BagVisitor& v) override {
    WarningLimiter warn(on_warning);
    for (const std::string& w : pending_) warn.always(w);
    c_->on_warning = [&warn](const std::string& w) { warn.always(w); };
    BagSummary sum;
    const SourceInfo& in = info();
    sum.t_begin = in.t_begin;
    sum.t_end = in.t_end;
    ReadProgress progress(v, in);
    std::vector<std::string> names;
    for (const auto& kv : kinds_) names.push_back(kv.first);
    try {
      c_->read(names, TimeWindow{v.t_from, v.t_to}, [&](const RawMessage& m) {
        const auto it = kinds_.find(m.topic->name);
        if (it == kinds_.end()) return;
        try {
          deliver(m, it->second, v, sum);
        } catch (const DecodeError& e) {
          ++sum.skipped;
          warn.skipped(
              m.topic->name,
              in.path + ": " + m.topic->name + " at t=" + fmt_time(m.t) + " (" + c_->describe(m) + "): skipped: ",
              e.what());
        }
        progress.at(m.t);
      });
    } catch (...) {
      warn.finish();
      c_->on_warning = nullptr;
      throw;
    }
    warn.finish();
    c_->on_warning = nullptr;
    progress.done();
    return sum;
  }

 private:
  void deliver(const RawMessage& m, Kind kind, const BagVisitor& v, BagSummary& sum) {
    if (kind == Kind::kLivox) {
      LidarScan scan;
      livox_.at(m.topic->name)->decode(m.data, m.size, decode_, scan);
      ++sum.scans;
      if (v.on_scan) v.on_scan(std::move(scan));
      return;
    }
    WireReader r = WireReader::make(m.wire, m.data, m.size);
    switch (kind) {
      case Kind::kImu: {
        const ImuSample s = decode_imu(r);
        ++sum.imu;
        if (v.on_imu) v.on_imu(s);
        break;
      }
      case Kind::kCloud: {
        decode_pointcloud2_view(r, view_);
        LidarScan scan;
        decode_pointcloud2(view_, decode_, scan);
        ++sum.scans;
        if (v.on_scan) v.on_scan(std::move(scan));
        break;
      }
      case Kind::kWheelOdometry:
      case Kind::kWheelTwist: {
        const WheelSample s = kind == Kind::kWheelOdometry ? decode_odometry(r) : decode_twist_stamped(r);
        ++sum.wheel;
        if (v.on_wheel) v.on_wheel(s);
        break;
      }
      case Kind::kUwbRange: {
        const UwbRange u = decode_range(r);
        ++sum.uwb_ranges;
        if (v.on_uwb_range) v.on_uwb_range(u);
        break;
      }
      case Kind::kUwbPosition: {
        const UwbPosition p = decode_point_stamped(r);
        ++sum.uwb_positions;
        if (v.on_uwb_position) v.on_uwb_position(p);
        break;
      }
      default:
        break;
    }
  }

  std::unique_ptr<Container> c_;
  DecodeOptions decode_;
  std::map<std::string, Kind> kinds_;
  std::map<std::string, std::unique_ptr<LivoxDecoder>> livox_;
  std::vector<std::string> pending_;
  PointCloud2View view_;  ///< reused: its fields keep their capacity
};

}  // namespace

std::unique_ptr<Source> make_decoding_source(std::unique_ptr<Container> container, const TopicsConfig& topics,
                                             const LidarConfig& lidar) {
  return std::make_unique<DecodingSource>(std::move(container), topics, lidar);
}

}  // namespace liuw::io::detail
