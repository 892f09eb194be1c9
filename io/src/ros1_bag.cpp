#include "ros1_bag.hpp"

#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace liuw::io::detail {

Ros1Bag::Ros1Bag(const std::string& p, bool may_stream) : path(p) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail("no such file");
  if (std::filesystem::is_directory(path, ec)) fail("is a directory, not a bag file");
  if (std::filesystem::file_size(path, ec) == 0 && !ec) fail("empty file (0 bytes), not a bag");
  info.path = path;
  info.format = "ROS1 bag";
  if (may_stream) stream = BagIndexStream::open(path);
  if (stream) {
    describe_chunks();
    list_streamed_topics();
  } else {
    open_rosbag();
  }
}

void Ros1Bag::fail(const std::string& why) const {
  throw BagError(path + ": " + why);
}

void Ros1Bag::describe_chunks() {
  std::string chunks;
  for (const auto& kv : ros1_chunk_compressions(path)) {
    chunks += (chunks.empty() ? "" : ", ") + (kv.first == "none" ? std::string("uncompressed") : kv.first) + " x " +
              std::to_string(kv.second);
  }
  info.details = "version 2.0; chunks: " + (chunks.empty() ? std::string("none") : chunks);
}

void Ros1Bag::use_rosbag() {
  if (!stream) return;
  stream.reset();
  info.topics.clear();
  info.t_begin = info.t_end = 0.0;
  open_rosbag();
}

void Ros1Bag::list_streamed_topics() {
  // As rosbag lists them: the connections with messages, by (topic, type), the definition of the first
  // connection (in id order) that has one.
  std::map<std::pair<std::string, std::string>, TopicInfo> topics;
  for (const auto& kv : stream->connections()) {
    const BagIndexStream::Connection& c = kv.second;
    if (!c.has_messages) continue;
    TopicInfo& t = topics[{c.topic, c.type}];
    const bool first = t.name.empty();
    t.name = c.topic;
    t.type = c.type;
    t.encoding = "ros1";
    if (t.definition.empty()) t.definition = c.definition;
    t.count += c.count;
    t.t_begin = first ? c.first.to_sec() : std::min(t.t_begin, c.first.to_sec());
    t.t_end = first ? c.last.to_sec() : std::max(t.t_end, c.last.to_sec());
  }
  info.t_begin = stream->t_begin();
  info.t_end = stream->t_end();
  for (auto& kv : topics) info.topics.push_back(kv.second);
}

void Ros1Bag::open_rosbag() {
  std::string what;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    what = e.what();
  }
  if (what.find("version line") != std::string::npos) fail("not a ROS1 bag (" + what + ")");
  describe_chunks();
  std::map<std::pair<std::string, std::string>, TopicInfo> topics;
  if (!what.empty()) {
    // No usable index: a bag cut short. Its complete chunks are read; read() reports the truncation.
    salvage = std::make_unique<BagSalvage>(path);
    if (salvage->topic_types().empty()) {
      fail("not a readable ROS1 bag: truncated or corrupt (" + what + "; no complete chunk: " + salvage->stop_reason() +
           ")");
    }
    info.indexed = false;
    info.truncated = true;
    info.truncation = salvage->stop_reason().empty() ? "no index (the bag was not closed)" : salvage->stop_reason();
    info.notes.push_back("the bag has no index (truncated or not closed properly); reading its " +
                         std::to_string(salvage->topic_types().size()) + " topics from the complete chunks");
    info.t_begin = salvage->t_begin();
    info.t_end = salvage->t_end();
    for (const auto& kv : salvage->topic_types()) {
      TopicInfo& t = topics[{kv.first, kv.second}];
      t.name = kv.first;
      t.type = kv.second;
      t.encoding = "ros1";
      t.count = salvage->count(kv.first);
      t.definition = salvage->topic_definitions().at(kv.first);
    }
  } else {
    try {
      rosbag::View all(bag);
      if (all.size() > 0) {
        info.t_begin = all.getBeginTime().toSec();
        info.t_end = all.getEndTime().toSec();
      }
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        TopicInfo& t = topics[{c->topic, c->datatype}];
        t.name = c->topic;
        t.type = c->datatype;
        t.encoding = "ros1";
        if (t.definition.empty()) t.definition = c->msg_def;
      }
      for (auto& kv : topics) {
        rosbag::View v(bag, [&](const rosbag::ConnectionInfo* c) {
          return c->topic == kv.first.first && c->datatype == kv.first.second;
        });
        kv.second.count = v.size();
        if (v.size() > 0) {
          kv.second.t_begin = v.getBeginTime().toSec();
          kv.second.t_end = v.getEndTime().toSec();
        }
      }
    } catch (const rosbag::BagException& e) {
      fail(std::string("corrupt bag (") + e.what() + ")");
    }
  }
  for (auto& kv : topics) info.topics.push_back(kv.second);
}

std::pair<ros::Time, ros::Time> ros1_bounds(const TimeWindow& window, const SourceInfo& info) {
  if (!window.bounded()) return {ros::TIME_MIN, ros::TIME_MAX};
  return {ros::Time(std::max(0.0, std::max(window.from, info.t_begin) - kSeekMargin)),
          ros::Time(std::max(0.0, std::min(window.to, info.t_end) + kSeekMargin))};
}

std::unique_ptr<rosbag::View> ros1_view(rosbag::Bag& bag, const std::vector<std::string>& topics,
                                        const TimeWindow& window, const SourceInfo& info) {
  if (!window.bounded()) {
    return topics.empty() ? std::make_unique<rosbag::View>(bag)
                          : std::make_unique<rosbag::View>(bag, rosbag::TopicQuery(topics));
  }
  const auto [from, to] = ros1_bounds(window, info);
  return topics.empty() ? std::make_unique<rosbag::View>(bag, from, to)
                        : std::make_unique<rosbag::View>(bag, rosbag::TopicQuery(topics), from, to);
}

void ros1_stream(BagIndexStream& stream, const std::vector<std::string>& topics, const TimeWindow& window,
                 const SourceInfo& info, const std::function<void(const BagIndexStream::Message&)>& fn) {
  const auto [from, to] = ros1_bounds(window, info);
  stream.for_each(topics, {from.sec, from.nsec}, {to.sec, to.nsec}, fn);
}

}  // namespace liuw::io::detail
