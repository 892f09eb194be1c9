// Reads the complete chunks of a ROS1 bag (format 2.0) whose index is missing, e.g. a bag cut short by a crash
// or a full disk, which rosbag::Bag refuses to open. Only uncompressed chunks (rosbag's default) are read.
// Internal to io/ (used by BagReader).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace liuw::io::detail {

struct SalvagedMessage {
  const std::string* topic = nullptr;
  double t = 0.0;  ///< bag (receive) time [s]
  const uint8_t* data = nullptr;
  size_t size = 0;
};

class BagSalvage {
 public:
  /// Scans the file once; throws BagError when it is not a ROS1 bag 2.0 at all.
  explicit BagSalvage(const std::string& path);

  /// Topic -> datatype, and message counts, of the readable part.
  const std::map<std::string, std::string>& topic_types() const { return types_; }
  /// Topic -> message definition from its connection record ("" when the record has none).
  const std::map<std::string, std::string>& topic_definitions() const { return definitions_; }
  size_t count(const std::string& topic) const;
  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }

  /// Calls `fn` for every message of the readable chunks, in time order within each chunk, chunk by chunk.
  void for_each(const std::function<void(const SalvagedMessage&)>& fn) const;

  /// Why reading stopped, e.g. "cut inside a chunk record at byte 123456".
  const std::string& stop_reason() const { return stop_reason_; }

 private:
  struct Chunk {
    uint64_t data_pos;  ///< offset of the chunk's (uncompressed) data in the file
    uint32_t size;
  };
  void scan();
  std::string path_;
  std::vector<uint8_t> bytes_;
  std::vector<Chunk> chunks_;
  std::map<uint32_t, std::string> conn_topic_;
  std::map<std::string, std::string> types_;
  std::map<std::string, std::string> definitions_;
  std::map<std::string, size_t> counts_;
  double t_begin_ = 0.0, t_end_ = 0.0;
  std::string stop_reason_;
};

/// Compression -> count of the chunk records of a ROS1 bag ("none", "lz4", "bz2"), read from the record headers
/// only (the chunk data is skipped); stops quietly at the first malformed record.
std::map<std::string, size_t> ros1_chunk_compressions(const std::string& path);

}  // namespace liuw::io::detail
