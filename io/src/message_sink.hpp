// Where the ROS 2 writers put serialised messages: an MCAP file or a rosbag2 sqlite3 folder. Internal to io/.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "liuw/io/sensor_writer.hpp"

namespace liuw::io::detail {

class MessageSink {
 public:
  virtual ~MessageSink() = default;
  /// Declares a topic (one type per topic); returns its id for write().
  virtual int add_topic(const std::string& topic, const std::string& type, const std::string& definition) = 0;
  /// One CDR message at bag time `ns` (messages come in time order).
  virtual void write(int topic, uint64_t ns, const uint8_t* data, size_t size) = 0;
  /// Writes what closes the container (summary / metadata.yaml); BagWriteError on failure.
  virtual void close() = 0;
};

std::unique_ptr<MessageSink> open_mcap_sink(const std::string& path, McapCompression compression, size_t chunk_bytes);
std::unique_ptr<MessageSink> open_db3_sink(const std::string& folder);

/// ROS1: in builds with ROS1 the BagWriter, else a BagWriteError (ros1_stub.cpp).
std::unique_ptr<SensorWriter> open_ros1_writer(const std::string& path, const WriterOptions& options);

}  // namespace liuw::io::detail
