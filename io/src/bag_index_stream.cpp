#include "bag_index_stream.hpp"

#include <algorithm>
#include <cstring>

#include "bag_records.hpp"
#include "liuw/io/bag_reader.hpp"

namespace liuw::io::detail {
namespace {

/// One record read from the file: its header fields and where its data lies.
struct FileRecord {
  Fields fields;
  uint64_t data_pos = 0;
  uint32_t data_size = 0;
};

/// Reads the record at `pos`; false when it does not fit in the file or is malformed.
bool read_record(std::ifstream& in, uint64_t pos, uint64_t file_size, FileRecord& r) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(pos));
  uint32_t hlen = 0;
  if (!read_u32(in, hlen) || hlen > kMaxHeader || uint64_t{hlen} + 8 > file_size - pos) return false;
  std::vector<uint8_t> header(hlen);
  if (!in.read(reinterpret_cast<char*>(header.data()), hlen)) return false;
  r.fields.clear();
  if (!parse_fields(header.data(), hlen, r.fields) || !read_u32(in, r.data_size)) return false;
  r.data_pos = pos + 8 + hlen;
  return uint64_t{r.data_size} <= file_size - r.data_pos;
}

bool read_bytes(std::ifstream& in, uint64_t pos, uint32_t n, std::vector<uint8_t>& out) {
  out.resize(n);
  in.clear();
  in.seekg(static_cast<std::streamoff>(pos));
  return n == 0 || static_cast<bool>(in.read(reinterpret_cast<char*>(out.data()), n));
}

}  // namespace

double BagIndexStream::Time::to_sec() const {
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);  // as ros::Time::toSec
}

std::unique_ptr<BagIndexStream> BagIndexStream::open(const std::string& path) {
  std::unique_ptr<BagIndexStream> s(new BagIndexStream(path));
  try {
    if (!s->read_index()) return nullptr;
  } catch (const std::exception&) {
    return nullptr;
  }
  return s;
}

bool BagIndexStream::read_index() {
  in_.open(path_, std::ios::binary);
  if (!in_) return false;
  char version[13];
  if (!in_.read(version, 13) || std::memcmp(version, "#ROSBAG V2.0\n", 13) != 0) return false;
  in_.seekg(0, std::ios::end);
  file_size_ = static_cast<uint64_t>(in_.tellg());
  FileRecord bag_header;
  uint64_t index_pos = 0;
  uint32_t conn_count = 0, chunk_count = 0;
  if (!read_record(in_, 13, file_size_, bag_header) || op_of(bag_header.fields) != kOpBagHeader ||
      !binary_field(bag_header.fields, "index_pos", index_pos) || !u32_of(bag_header.fields, "conn_count", conn_count) ||
      !u32_of(bag_header.fields, "chunk_count", chunk_count)) {
    return false;
  }
  if (bag_header.fields.count("encryptor") && !bag_header.fields["encryptor"].empty()) return false;
  if (index_pos == 0 || index_pos >= file_size_) return false;  // not indexed (cut short): BagSalvage's case
  uint64_t pos = index_pos;
  for (uint32_t i = 0; i < conn_count; ++i) {
    FileRecord r;
    if (!read_record(in_, pos, file_size_, r) || op_of(r.fields) != kOpConnection) return false;
    Connection c;
    const auto topic = r.fields.find("topic");
    if (!u32_of(r.fields, "conn", c.id) || topic == r.fields.end()) return false;
    c.topic = topic->second;
    std::vector<uint8_t> data;
    Fields def;
    // The data is the connection header's fields (type, md5sum, message_definition, ...).
    if (!read_bytes(in_, r.data_pos, r.data_size, data) || !parse_fields(data.data(), data.size(), def)) return false;
    c.type = def["type"];
    c.md5sum = def["md5sum"];
    connections_.emplace(c.id, c);  // the first record of an id wins, as in rosbag
    pos = r.data_pos + r.data_size;
  }
  bool first = true;
  Time begin, end;
  for (uint32_t i = 0; i < chunk_count; ++i) {
    FileRecord r;
    uint32_t ver = 0, n = 0;
    Chunk c;
    uint64_t start_raw = 0, end_raw = 0;
    if (!read_record(in_, pos, file_size_, r) || op_of(r.fields) != kOpChunkInfo || !u32_of(r.fields, "ver", ver) ||
        ver != 1 || !binary_field(r.fields, "chunk_pos", c.pos) || !binary_field(r.fields, "start_time", start_raw) ||
        !binary_field(r.fields, "end_time", end_raw) || !u32_of(r.fields, "count", n) ||
        uint64_t{n} * 8 != r.data_size) {
      return false;
    }
    c.start = {static_cast<uint32_t>(start_raw), static_cast<uint32_t>(start_raw >> 32)};
    c.end = {static_cast<uint32_t>(end_raw), static_cast<uint32_t>(end_raw >> 32)};
    std::vector<uint8_t> data;
    if (!read_bytes(in_, r.data_pos, r.data_size, data)) return false;
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t conn, count;
      std::memcpy(&conn, &data[8 * k], 4);
      std::memcpy(&count, &data[8 * k + 4], 4);
      if (!connections_.count(conn)) return false;
      c.counts[conn] = count;
    }
    // Every connection's entries in time order across chunks: guaranteed by non-overlapping chunk times.
    if (!chunks_.empty() && chunks_.back().end > c.start) return false;
    if (c.start > c.end || c.pos >= index_pos) return false;
    if (first || begin > c.start) begin = c.start;
    if (first || c.end > end) end = c.end;
    first = false;
    chunks_.push_back(std::move(c));
    pos = r.data_pos + r.data_size;
  }
  // Chunk infos are written in file order; a bag whose chunks are listed otherwise is left to rosbag.
  for (size_t i = 1; i < chunks_.size(); ++i)
    if (chunks_[i].pos <= chunks_[i - 1].pos) return false;
  // Every chunk record where its info says, uncompressed (rosbag reads past each one at open as well).
  for (Chunk& c : chunks_) locate(c);
  if (!chunks_.empty()) {
    t_begin_ = begin.to_sec();
    t_end_ = end.to_sec();
  }
  return true;
}

size_t BagIndexStream::count(const std::string& topic) const {
  size_t n = 0;
  for (const Chunk& c : chunks_)
    for (const auto& kv : c.counts)
      if (connections_.at(kv.first).topic == topic) n += kv.second;
  return n;
}

void BagIndexStream::fail(const std::string& why) const { throw BagError(why); }  // BagReader adds the path

void BagIndexStream::locate(Chunk& c) {
  if (c.located) return;
  FileRecord r;
  if (!read_record(in_, c.pos, file_size_, r) || op_of(r.fields) != kOpChunk) {
    fail("corrupt bag: no chunk record at byte " + std::to_string(c.pos));
  }
  const auto comp = r.fields.find("compression");
  if (comp == r.fields.end() || comp->second != "none") {
    fail("chunk at byte " + std::to_string(c.pos) + " is compressed");
  }
  c.data_pos = r.data_pos;
  c.data_size = r.data_size;
  c.index_pos = r.data_pos + r.data_size;
  c.located = true;
}

void BagIndexStream::load_entries(Cursor& cur) {
  Chunk& c = chunks_[cur.chunks[cur.chunk_ordinal]];
  locate(c);
  cur.entries.clear();
  cur.pos = 0;
  // The chunk's index data records (one per connection in it) follow the chunk.
  uint64_t pos = c.index_pos;
  for (size_t k = 0; k < c.counts.size(); ++k) {
    FileRecord r;
    uint32_t ver = 0, conn = 0, count = 0;
    if (!read_record(in_, pos, file_size_, r) || op_of(r.fields) != kOpIndexData || !u32_of(r.fields, "ver", ver) ||
        ver != 1 || !u32_of(r.fields, "conn", conn) || !u32_of(r.fields, "count", count) ||
        uint64_t{count} * 12 != r.data_size) {
      fail("corrupt bag: bad index record after the chunk at byte " + std::to_string(c.pos));
    }
    if (conn == cur.conn) {
      std::vector<uint8_t> data;
      if (!read_bytes(in_, r.data_pos, r.data_size, data)) fail("read failed in the index after byte " + std::to_string(c.pos));
      cur.entries.reserve(count);
      for (uint32_t i = 0; i < count; ++i) {
        Entry en;
        std::memcpy(&en.time.sec, &data[12 * i], 4);
        std::memcpy(&en.time.nsec, &data[12 * i + 4], 4);
        std::memcpy(&en.offset, &data[12 * i + 8], 4);
        // rosbag drops entries outside [TIME_MIN, TIME_MAX] = [(0, 1), (2^32 - 1, 999999999)].
        if ((en.time.sec == 0 && en.time.nsec == 0) || en.time.nsec > 999999999u) continue;
        cur.entries.push_back(en);
      }
      // rosbag's multiset: entries by time, equal times in record order.
      std::stable_sort(cur.entries.begin(), cur.entries.end(),
                       [](const Entry& a, const Entry& b) { return b.time > a.time; });
      return;
    }
    pos = r.data_pos + r.data_size;
  }
  fail("corrupt bag: no index record for connection " + std::to_string(cur.conn) + " after the chunk at byte " +
       std::to_string(c.pos));
}

bool BagIndexStream::advance(Cursor& cur) {
  if (++cur.pos < cur.entries.size()) return true;
  while (++cur.chunk_ordinal < cur.chunks.size()) {
    load_entries(cur);
    if (!cur.entries.empty()) return true;
  }
  return false;
}

bool BagIndexStream::start(Cursor& cur) {
  cur.chunk_ordinal = 0;
  load_entries(cur);
  if (!cur.entries.empty()) return true;
  cur.pos = 0;
  return advance(cur);
}

const std::vector<uint8_t>& BagIndexStream::chunk_data(size_t chunk) {
  for (int i = 0; i < 2; ++i)
    if (cached_chunk_[i] == chunk) return cached_data_[i];
  Chunk& c = chunks_[chunk];
  locate(c);
  const int slot = cache_next_;
  cache_next_ = 1 - cache_next_;
  cached_chunk_[slot] = SIZE_MAX;
  if (!read_bytes(in_, c.data_pos, c.data_size, cached_data_[slot])) {
    fail("read failed in the chunk at byte " + std::to_string(c.pos) + " (truncated or corrupt bag)");
  }
  cached_chunk_[slot] = chunk;
  return cached_data_[slot];
}

void BagIndexStream::for_each(const std::set<std::string>& topics,
                              const std::function<void(const SalvagedMessage&)>& fn) {
  // View's ranges: the matching connections in id order, each with at least one message.
  std::vector<Cursor> cursors;
  for (const auto& kv : connections_) {
    if (!topics.count(kv.second.topic)) continue;
    Cursor cur;
    cur.conn = kv.first;
    cur.topic = &kv.second.topic;
    for (size_t i = 0; i < chunks_.size(); ++i) {
      const auto it = chunks_[i].counts.find(kv.first);
      if (it != chunks_[i].counts.end() && it->second > 0) cur.chunks.push_back(i);
    }
    if (cur.chunks.empty() || !start(cur)) continue;
    cursors.push_back(std::move(cur));
  }
  // View::iterator: iters_ sorted by time descending, the back one is next; after each step the stepped cursor
  // moves on (or leaves) and the vector is sorted again. The same comparisons on the same sequence give the same
  // order, ties included.
  std::vector<Cursor*> iters;
  for (Cursor& cur : cursors) iters.push_back(&cur);
  auto later = [](const Cursor* a, const Cursor* b) { return a->current().time > b->current().time; };
  std::sort(iters.begin(), iters.end(), later);
  while (!iters.empty()) {
    Cursor& cur = *iters.back();
    const Entry& e = cur.current();
    const std::vector<uint8_t>& data = chunk_data(cur.chunks[cur.chunk_ordinal]);
    // The message data record at the entry's offset: [u32 hlen][header][u32 dlen][data].
    const size_t n = data.size();
    uint32_t hlen = 0, dlen = 0;
    if (uint64_t{e.offset} + 4 > n) fail("corrupt bag: index offset beyond its chunk");
    std::memcpy(&hlen, &data[e.offset], 4);
    const uint64_t dpos = uint64_t{e.offset} + 8 + hlen;
    if (dpos > n) fail("corrupt bag: message record beyond its chunk");
    std::memcpy(&dlen, &data[e.offset + 4 + hlen], 4);
    if (uint64_t{dlen} > n - dpos) fail("corrupt bag: message data beyond its chunk");
    fn(SalvagedMessage{cur.topic, e.time.to_sec(), data.data() + dpos, dlen});
    if (!advance(cur)) iters.pop_back();
    std::sort(iters.begin(), iters.end(), later);
  }
}

}  // namespace liuw::io::detail
