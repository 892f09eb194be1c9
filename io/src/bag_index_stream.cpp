#include "bag_index_stream.hpp"

#include <algorithm>
#include <cstring>

#include "bag_records.hpp"

namespace liuw::io::detail {
namespace {

using Time = BagIndexStream::Time;

/// One record read from the file: its header fields and where its data lies.
struct FileRecord {
  Fields fields;
  uint64_t data_pos = 0;
  uint32_t data_size = 0;
};

/// Reads the record at `pos`; false when it does not end by `limit` (the file's size, or a chunk's end) or is
/// malformed.
bool read_record(std::ifstream& in, uint64_t pos, uint64_t limit, FileRecord& r) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(pos));
  uint32_t hlen = 0;
  if (pos >= limit || !read_u32(in, hlen) || hlen > kMaxHeader || uint64_t{hlen} + 8 > limit - pos) return false;
  std::vector<uint8_t> header(hlen);
  if (!in.read(reinterpret_cast<char*>(header.data()), hlen)) return false;
  r.fields.clear();
  if (!parse_fields(header.data(), hlen, r.fields) || !read_u32(in, r.data_size)) return false;
  r.data_pos = pos + 8 + hlen;
  return uint64_t{r.data_size} <= limit - r.data_pos;
}

bool read_bytes(std::ifstream& in, uint64_t pos, uint32_t n, std::vector<uint8_t>& out) {
  out.resize(n);
  in.clear();
  in.seekg(static_cast<std::streamoff>(pos));
  return n == 0 || static_cast<bool>(in.read(reinterpret_cast<char*>(out.data()), n));
}

/// ros::Time(sec, nsec): nanoseconds beyond a second carry into the seconds; false beyond 32-bit seconds (where
/// ros::Time throws).
bool normalised(uint32_t sec, uint32_t nsec, Time& t) {
  const uint64_t s = uint64_t{sec} + nsec / 1000000000u;
  if (s > UINT32_MAX) return false;
  t = {static_cast<uint32_t>(s), nsec % 1000000000u};
  return true;
}

/// A packed time field (u32 sec, u32 nsec), as rosbag reads it.
bool time_field(const Fields& f, const char* name, Time& t) {
  uint64_t raw = 0;
  return binary_field(f, name, raw) && normalised(static_cast<uint32_t>(raw), static_cast<uint32_t>(raw >> 32), t);
}

bool in_range(const Time& t, const Time& from, const Time& to) {
  return !(from > t) && !(t > to);
}

}  // namespace

uint32_t BagIndexStream::Chunk::messages(uint32_t conn) const {
  const auto it = std::lower_bound(counts.begin(), counts.end(), std::make_pair(conn, uint32_t{0}));
  return it != counts.end() && it->first == conn ? it->second : 0;
}

double BagIndexStream::Time::to_sec() const {
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);  // as ros::Time::toSec
}

std::unique_ptr<BagIndexStream> BagIndexStream::open(const std::string& path) {
  std::unique_ptr<BagIndexStream> s(new BagIndexStream(path));
  try {
    if (!s->read_index()) return nullptr;
  } catch (const std::exception&) {  // BagStreamError of a chunk or index record, bad_alloc of a wild size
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
  const auto encryptor = bag_header.fields.find("encryptor");
  if (encryptor != bag_header.fields.end() && !encryptor->second.empty()) return false;
  if (index_pos == 0 || index_pos >= file_size_) return false;  // not indexed (cut short): BagSalvage's case
  uint64_t pos = index_pos;
  if (!read_connections(pos, conn_count) || !read_chunk_infos(pos, chunk_count, index_pos)) return false;
  // Every chunk record where its info says, uncompressed (rosbag reads past each one at open as well).
  for (Chunk& c : chunks_) locate(c);
  bool first = true;
  Time begin, end;
  for (auto& kv : connections_) {
    Connection& c = kv.second;
    span_of(c);
    if (!c.has_messages) continue;
    if (first || begin > c.first) begin = c.first;
    if (first || c.last > end) end = c.last;
    first = false;
  }
  if (!first) {
    t_begin_ = begin.to_sec();
    t_end_ = end.to_sec();
  }
  return true;
}

bool BagIndexStream::read_connections(uint64_t& pos, uint32_t count) {
  for (uint32_t i = 0; i < count; ++i) {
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
    c.definition = def["message_definition"];
    connections_.emplace(c.id, c);  // the first record of an id wins, as in rosbag
    pos = r.data_pos + r.data_size;
  }
  return true;
}

bool BagIndexStream::read_chunk_infos(uint64_t pos, uint32_t count, uint64_t index_pos) {
  for (uint32_t i = 0; i < count; ++i) {
    FileRecord r;
    uint32_t ver = 0, n = 0;
    Chunk c;
    if (!read_record(in_, pos, file_size_, r) || op_of(r.fields) != kOpChunkInfo || !u32_of(r.fields, "ver", ver) ||
        ver != 1 || !binary_field(r.fields, "chunk_pos", c.pos) || !time_field(r.fields, "start_time", c.start) ||
        !time_field(r.fields, "end_time", c.end) || !u32_of(r.fields, "count", n) ||
        uint64_t{n} * 8 != r.data_size) {
      return false;
    }
    std::vector<uint8_t> data;
    if (!read_bytes(in_, r.data_pos, r.data_size, data)) return false;
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t conn, messages;
      std::memcpy(&conn, &data[8 * k], 4);
      std::memcpy(&messages, &data[8 * k + 4], 4);
      const auto it = connections_.find(conn);
      if (it == connections_.end()) return false;
      c.counts.emplace_back(conn, messages);
      it->second.count += messages;
    }
    std::sort(c.counts.begin(), c.counts.end());
    for (size_t k = 1; k < c.counts.size(); ++k)
      if (c.counts[k].first == c.counts[k - 1].first) return false;  // a connection listed twice
    c.counts.shrink_to_fit();
    // Chunk infos in file order, and every connection's entries in time order across chunks: guaranteed by
    // non-overlapping chunk times (each entry is checked against its chunk's range when read).
    if (!chunks_.empty() && (chunks_.back().end > c.start || c.pos <= chunks_.back().pos)) return false;
    if (c.start > c.end || c.pos >= index_pos) return false;
    chunks_.push_back(std::move(c));
    pos = r.data_pos + r.data_size;
  }
  return true;
}

void BagIndexStream::fail(const std::string& why) const {
  throw BagStreamError(why);
}

void BagIndexStream::locate(Chunk& c) {
  FileRecord r;
  if (!read_record(in_, c.pos, file_size_, r) || op_of(r.fields) != kOpChunk) {
    fail("no chunk record at byte " + std::to_string(c.pos));
  }
  const auto comp = r.fields.find("compression");
  uint32_t size = 0;
  if (comp == r.fields.end() || comp->second != "none" || !u32_of(r.fields, "size", size) || size != r.data_size) {
    fail("chunk at byte " + std::to_string(c.pos) + " is compressed");
  }
  c.data_pos = r.data_pos;
  c.data_size = r.data_size;
  c.index_pos = r.data_pos + r.data_size;
}

void BagIndexStream::span_of(Connection& conn) {
  std::vector<Entry> entries;
  for (size_t i = 0; i < chunks_.size() && !conn.has_messages; ++i) {
    if (chunks_[i].messages(conn.id) == 0) continue;
    load_entries(conn.id, i, kTimeMin, kTimeMax, entries);
    if (entries.empty()) continue;
    conn.has_messages = true;
    conn.first = entries.front().time;
  }
  for (size_t i = chunks_.size(); i-- > 0 && conn.has_messages;) {
    if (chunks_[i].messages(conn.id) == 0) continue;
    load_entries(conn.id, i, kTimeMin, kTimeMax, entries);
    if (entries.empty()) continue;
    conn.last = entries.back().time;
    break;
  }
}

void BagIndexStream::load_entries(uint32_t conn, size_t chunk, Time from, Time to, std::vector<Entry>& out) {
  const Chunk& c = chunks_[chunk];
  out.clear();
  // The chunk's index data records (one per connection in it) follow the chunk.
  uint64_t pos = c.index_pos;
  for (size_t k = 0; k < c.counts.size(); ++k) {
    FileRecord r;
    uint32_t ver = 0, id = 0, count = 0;
    if (!read_record(in_, pos, file_size_, r) || op_of(r.fields) != kOpIndexData || !u32_of(r.fields, "ver", ver) ||
        ver != 1 || !u32_of(r.fields, "conn", id) || !u32_of(r.fields, "count", count) ||
        uint64_t{count} * 12 != r.data_size) {
      fail("bad index record after the chunk at byte " + std::to_string(c.pos));
    }
    pos = r.data_pos + r.data_size;
    if (id != conn) continue;
    std::vector<uint8_t> data;
    if (!read_bytes(in_, r.data_pos, r.data_size, data)) {
      fail("read failed in the index after the chunk at byte " + std::to_string(c.pos));
    }
    out.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
      uint32_t sec, nsec;
      Entry en;
      std::memcpy(&sec, &data[12 * i], 4);
      std::memcpy(&nsec, &data[12 * i + 4], 4);
      std::memcpy(&en.offset, &data[12 * i + 8], 4);
      if (!normalised(sec, nsec, en.time)) fail("index time out of range after the chunk at byte " + std::to_string(c.pos));
      if (kTimeMin > en.time) continue;  // rosbag drops entries before TIME_MIN
      if (!in_range(en.time, c.start, c.end)) {
        fail("index entry outside its chunk's time range after the chunk at byte " + std::to_string(c.pos));
      }
      if (in_range(en.time, from, to)) out.push_back(en);
    }
    // rosbag's multiset: entries by time, equal times in record order.
    std::stable_sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) { return b.time > a.time; });
    return;
  }
  fail("no index record for connection " + std::to_string(conn) + " after the chunk at byte " +
       std::to_string(c.pos));
}

bool BagIndexStream::advance(Cursor& cur, Time from, Time to) {
  if (++cur.pos < cur.entries.size()) return true;
  while (++cur.chunk_ordinal < cur.chunks.size()) {
    load_entries(cur.conn->id, cur.chunks[cur.chunk_ordinal], from, to, cur.entries);
    cur.pos = 0;
    if (!cur.entries.empty()) return true;
  }
  return false;
}

BagIndexStream::Message BagIndexStream::message_at(size_t chunk, uint32_t offset) {
  const Chunk& c = chunks_[chunk];
  const uint64_t end = c.data_pos + c.data_size;
  uint64_t pos = c.data_pos + offset;
  while (true) {
    FileRecord r;
    if (!read_record(in_, pos, end, r)) {
      fail("malformed message record at an index offset in the chunk at byte " + std::to_string(c.pos));
    }
    const uint8_t op = op_of(r.fields);
    if (op == kOpMessage) {
      if (!read_bytes(in_, r.data_pos, r.data_size, message_)) {
        fail("read failed in the chunk at byte " + std::to_string(c.pos));
      }
      return Message{nullptr, 0.0, message_.data(), message_.size()};
    }
    if (op != kOpConnection) fail("no message record at an index offset in the chunk at byte " + std::to_string(c.pos));
    pos = r.data_pos + r.data_size;
  }
}

void BagIndexStream::for_each(const std::vector<std::string>& topics, Time from, Time to,
                              const std::function<void(const Message&)>& fn) {
  // View's ranges: the matching connections in id order, each with at least one message in the window.
  std::vector<Cursor> cursors;
  for (const auto& kv : connections_) {
    const Connection& conn = kv.second;
    if (!topics.empty() && std::find(topics.begin(), topics.end(), conn.topic) == topics.end()) continue;
    Cursor cur;
    cur.conn = &conn;
    for (size_t i = 0; i < chunks_.size(); ++i) {
      const Chunk& c = chunks_[i];
      if (c.messages(conn.id) > 0 && !(from > c.end) && !(c.start > to)) cur.chunks.push_back(i);
    }
    if (cur.chunks.empty()) continue;
    load_entries(conn.id, cur.chunks[0], from, to, cur.entries);
    cur.pos = 0;
    if (cur.entries.empty() && !advance(cur, from, to)) continue;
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
    Message m = message_at(cur.chunks[cur.chunk_ordinal], e.offset);
    m.connection = cur.conn;
    m.t = e.time.to_sec();
    fn(m);
    if (!advance(cur, from, to)) iters.pop_back();
    std::sort(iters.begin(), iters.end(), later);
  }
}

}  // namespace liuw::io::detail
