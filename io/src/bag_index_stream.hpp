// Reads an indexed ROS1 bag (format 2.0) in rosbag::View's message order without loading its whole index:
// rosbag::Bag::open keeps an index entry for every message (a std::multiset node, ~85 bytes each: 20 MB for the
// 230k messages of a 1 km drive), which made `liuw run`'s memory grow with the bag. Here only the bag's index
// section is read at open (connections and one record per chunk, plus the index records of each connection's
// first and last chunk for its time span), and each connection's index entries are read chunk by chunk as the
// merge reaches them, and each message is read from the file alone (as rosbag reads an uncompressed chunk), so
// memory is O(chunks + one chunk's index + one message).
//
// The order is View's exactly (the same merge: a vector of one cursor per connection in id order, std::sort by
// time descending after every step, the back one next), which holds when every connection's index entries are in
// time order across chunks; that is guaranteed when the chunks' time ranges do not overlap (rosbag record,
// liuw sim). open() returns nullptr for anything else (overlapping chunks, compressed or encrypted chunks, no
// index, any parse problem at open), and Ros1Bag then opens the bag through rosbag. A time window skips the
// chunks outside it by their chunk-info records and keeps the entries in it, as View's lower/upper bounds do.
// Pure C++ (no ROS); internal to io/ (used by Ros1Bag).
#pragma once

#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace liuw::io::detail {

/// A truncated or corrupt bag found while streaming; the caller adds the path and where reading stopped.
class BagStreamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class BagIndexStream {
 public:
  /// A bag time as stored (ros::Time's fields).
  struct Time {
    uint32_t sec = 0, nsec = 0;
    bool operator>(const Time& o) const { return sec > o.sec || (sec == o.sec && nsec > o.nsec); }
    double to_sec() const;  ///< as ros::Time::toSec
  };
  /// rosbag's TIME_MIN and TIME_MAX: index entries outside are dropped, as rosbag drops them.
  static constexpr Time kTimeMin{0, 1}, kTimeMax{UINT32_MAX, 999999999u};

  /// nullptr when the bag cannot be read this way (see the file comment); never throws.
  static std::unique_ptr<BagIndexStream> open(const std::string& path);

  struct Connection {
    uint32_t id = 0;
    std::string topic, type, md5sum, definition;
    size_t count = 0;         ///< messages, from the chunk-info records
    bool has_messages = false;  ///< at least one index entry (View lists only such connections)
    Time first, last;         ///< of its index entries (when has_messages)
  };
  /// By connection id.
  const std::map<uint32_t, Connection>& connections() const { return connections_; }
  /// Earliest and latest message time [s] (0 for a bag without messages).
  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }

  struct Message {
    const Connection* connection = nullptr;
    double t = 0.0;  ///< bag (receive) time [s]
    const uint8_t* data = nullptr;
    size_t size = 0;
  };
  /// Calls fn for every message on `topics` (every topic when empty) with a time in [from, to], in the order of
  /// rosbag::View(bag, TopicQuery(topics), from, to); the message's bytes are valid during the call. Throws
  /// BagStreamError when the file turns out to be truncated or corrupt while reading.
  void for_each(const std::vector<std::string>& topics, Time from, Time to,
                const std::function<void(const Message&)>& fn);

 private:
  struct Chunk {
    uint64_t pos = 0;  ///< the chunk record's position
    Time start, end;
    /// (connection, messages), by connection: a sorted vector, as a bag of a long drive has thousands of chunks.
    std::vector<std::pair<uint32_t, uint32_t>> counts;
    /// Messages of a connection in the chunk (0 when it has none).
    uint32_t messages(uint32_t conn) const;
    uint64_t data_pos = 0, index_pos = 0;
    uint32_t data_size = 0;
  };
  struct Entry {
    Time time;
    uint32_t offset = 0;
  };
  /// One connection's place in the merge: its entries in the current chunk.
  struct Cursor {
    const Connection* conn = nullptr;
    std::vector<size_t> chunks;  ///< chunks holding messages of the connection in the window, in file order
    size_t chunk_ordinal = 0;    ///< index into chunks
    std::vector<Entry> entries;  ///< of chunks[chunk_ordinal], in the window
    size_t pos = 0;
    const Entry& current() const { return entries[pos]; }
  };

  explicit BagIndexStream(const std::string& path) : path_(path) {}
  bool read_index();
  bool read_connections(uint64_t& pos, uint32_t count);
  bool read_chunk_infos(uint64_t pos, uint32_t count, uint64_t index_pos);
  void locate(Chunk& c);
  void span_of(Connection& conn);
  /// The connection's index entries in chunk `chunk` with times in [from, to], in rosbag's multiset order.
  void load_entries(uint32_t conn, size_t chunk, Time from, Time to, std::vector<Entry>& out);
  /// Advances to the next entry; false at the connection's end.
  bool advance(Cursor& cur, Time from, Time to);
  /// The message data record at `offset` in a chunk's data, read into message_ (connection records before it are
  /// skipped as rosbag skips them).
  Message message_at(size_t chunk, uint32_t offset);
  [[noreturn]] void fail(const std::string& why) const;

  std::string path_;
  std::ifstream in_;
  uint64_t file_size_ = 0;
  std::map<uint32_t, Connection> connections_;
  std::vector<Chunk> chunks_;
  double t_begin_ = 0.0, t_end_ = 0.0;
  std::vector<uint8_t> message_;  ///< the bytes of the message being delivered
};

}  // namespace liuw::io::detail
