// Reads an indexed ROS1 bag (format 2.0) in rosbag::View's message order without loading its whole index:
// rosbag::Bag::open keeps an index entry for every message (a std::multiset node, ~85 bytes each: 20 MB for the
// 230k messages of a 1 km drive), which made `liuw run`'s memory grow with the bag. Here only the bag's index
// section is read at open (connections and one record per chunk), and each connection's index entries are read
// chunk by chunk as the merge reaches them, so memory is O(chunks + one chunk's data).
//
// The order is View's exactly (the same merge: a vector of one cursor per connection, std::sort by time
// descending after every step, the back one next), which holds when every connection's index entries are in time
// order across chunks; that is guaranteed when the chunks' time ranges do not overlap (rosbag record, liuw sim).
// open() returns nullptr for anything else (overlapping chunks, compressed or encrypted chunks, no index, any
// parse problem), and BagReader then uses rosbag::View. Internal to io/ (used by BagReader).
#pragma once

#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "bag_salvage.hpp"

namespace liuw::io::detail {

class BagIndexStream {
 public:
  /// nullptr when the bag cannot be read this way (see the file comment); never throws.
  static std::unique_ptr<BagIndexStream> open(const std::string& path);

  struct Connection {
    uint32_t id = 0;
    std::string topic, type, md5sum;
  };
  /// By connection id.
  const std::map<uint32_t, Connection>& connections() const { return connections_; }
  /// Messages of a topic (all its connections), from the chunk records.
  size_t count(const std::string& topic) const;
  /// Earliest and latest message time [s] (0 for a bag without messages).
  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }
  bool empty() const { return chunks_.empty(); }

  /// Calls fn for every message on `topics`, in rosbag::View's order; the message's bytes are valid during the
  /// call. Throws BagError when the file turns out to be truncated or corrupt while reading.
  void for_each(const std::set<std::string>& topics, const std::function<void(const SalvagedMessage&)>& fn);

 private:
  struct Time {
    uint32_t sec = 0, nsec = 0;
    bool operator>(const Time& o) const { return sec > o.sec || (sec == o.sec && nsec > o.nsec); }
    double to_sec() const;
  };
  struct Chunk {
    uint64_t pos = 0;  ///< the chunk record's position
    Time start, end;
    std::map<uint32_t, uint32_t> counts;  ///< connection -> messages
    // Filled when the chunk is first visited.
    bool located = false;
    uint64_t data_pos = 0, index_pos = 0;
    uint32_t data_size = 0;
  };
  struct Entry {
    Time time;
    uint32_t offset = 0;
  };
  /// One connection's place in the merge: its entries in the current chunk.
  struct Cursor {
    uint32_t conn = 0;
    const std::string* topic = nullptr;
    std::vector<size_t> chunks;  ///< chunks holding messages of the connection, in file order
    size_t chunk_ordinal = 0;    ///< index into chunks
    std::vector<Entry> entries;  ///< of chunks[chunk_ordinal]
    size_t pos = 0;
    const Entry& current() const { return entries[pos]; }
  };

  explicit BagIndexStream(const std::string& path) : path_(path) {}
  bool read_index();
  void locate(Chunk& c);
  void load_entries(Cursor& cur);
  /// Advances to the next entry; false at the connection's end.
  bool advance(Cursor& cur);
  /// Puts the cursor on its first entry; false when the connection has none.
  bool start(Cursor& cur);
  const std::vector<uint8_t>& chunk_data(size_t chunk);
  [[noreturn]] void fail(const std::string& why) const;

  std::string path_;
  std::ifstream in_;
  uint64_t file_size_ = 0;
  std::map<uint32_t, Connection> connections_;
  std::vector<Chunk> chunks_;
  double t_begin_ = 0.0, t_end_ = 0.0;
  // The data of the two chunks read last (the merge crosses chunk boundaries with equal times).
  size_t cached_chunk_[2] = {SIZE_MAX, SIZE_MAX};
  std::vector<uint8_t> cached_data_[2];
  int cache_next_ = 0;
};

}  // namespace liuw::io::detail
