// ROS1 bags for `liuw inspect` (raw messages through librosbag-storage) and the ROS1 Source (BagReader).
#include <rosbag/view.h>

#include <algorithm>
#include <map>

#include "container.hpp"
#include "liuw/io/bag_reader.hpp"
#include "ros1_bag.hpp"

namespace liuw::io::detail {
namespace {

class Ros1Container : public Container {
 public:
  explicit Ros1Container(const std::string& path) : bag_(path) { info_ = bag_.info; }

  void read(const std::vector<std::string>& topics, const TimeWindow& window,
            const std::function<void(const RawMessage&)>& fn) override {
    std::map<std::string, const TopicInfo*> by_topic;  // salvaged bags have one type per topic
    std::map<std::pair<std::string, std::string>, const TopicInfo*> by_pair;
    for (const TopicInfo& t : info_.topics) {
      by_topic[t.name] = &t;
      by_pair[{t.name, t.type}] = &t;
    }
    uint64_t index = 0;
    double t_last = info_.t_begin;
    if (bag_.salvage) {
      bag_.salvage->for_each([&](const SalvagedMessage& m) {
        ++index;
        t_last = m.t;
        if (!window.contains(m.t)) return;
        if (!topics.empty() && std::find(topics.begin(), topics.end(), *m.topic) == topics.end()) return;
        RawMessage r;
        r.topic = by_topic.at(*m.topic);
        r.t = m.t;
        r.data = m.data;
        r.size = m.size;
        r.wire = Wire::kRos1;
        r.where_a = index;
        fn(r);
      });
      throw BagError(info_.path + ": truncated bag (no index): read " + std::to_string(index) +
                     " messages up to t=" + fmt_time(t_last) +
                     (bag_.salvage->stop_reason().empty() ? "" : "; " + bag_.salvage->stop_reason()));
    }
    try {
      if (window.from > info_.t_end || window.to < info_.t_begin) return;  // the window lies outside the bag
      auto deliver = [&](const TopicInfo* topic, double t, const uint8_t* data, size_t size) {
        RawMessage r;
        r.topic = topic;
        r.t = t;
        r.data = data;
        r.size = size;
        r.wire = Wire::kRos1;
        r.where_a = index;
        fn(r);
      };
      if (bag_.stream) {
        ros1_stream(*bag_.stream, topics, window, info_, [&](const BagIndexStream::Message& m) {
          ++index;
          t_last = m.t;
          if (!window.contains(t_last)) return;
          const auto it = by_pair.find({m.connection->topic, m.connection->type});
          if (it != by_pair.end()) deliver(it->second, t_last, m.data, m.size);
        });
        return;
      }
      const std::unique_ptr<rosbag::View> view = ros1_view(bag_.bag, topics, window, info_);
      for (const rosbag::MessageInstance& m : *view) {
        ++index;
        t_last = m.getTime().toSec();
        if (!window.contains(t_last)) continue;
        buffer_.resize(m.size());
        ros::serialization::OStream out(buffer_.data(), static_cast<uint32_t>(buffer_.size()));
        m.write(out);
        const auto it = by_pair.find({m.getTopic(), m.getDataType()});
        if (it != by_pair.end()) deliver(it->second, t_last, buffer_.data(), buffer_.size());
      }
    } catch (const ros::Exception& e) {
      throw read_failed(t_last, e);
    } catch (const BagStreamError& e) {
      throw read_failed(t_last, e);
    }
  }

  BagError read_failed(double t_last, const std::exception& e) const {
    return BagError(info_.path + ": read failed after t=" + fmt_time(t_last) + " (truncated or corrupt bag: " +
                    e.what() + ")");
  }

  std::string describe(const RawMessage& m) const override {
    // A read of a window counts from the window's first message.
    return "message " + std::to_string(m.where_a) + " of the bag";
  }

 private:
  Ros1Bag bag_;
  std::vector<uint8_t> buffer_;
};

}  // namespace

bool ros1_built_in() {
  return true;
}
std::unique_ptr<Container> open_ros1(const std::string& path) {
  return std::make_unique<Ros1Container>(path);
}
std::unique_ptr<Source> open_ros1_source(const std::string& path, const TopicsConfig& topics,
                                         const LidarConfig& lidar) {
  return std::make_unique<BagReader>(path, topics, lidar);
}

}  // namespace liuw::io::detail
