// Records are parsed with bag_records.hpp (the ROS bag 2.0 layout is described there).
#include "bag_salvage.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "bag_records.hpp"
#include "liuw/io/source.hpp"  // BagError

namespace liuw::io::detail {
namespace {

bool time_of(const Fields& f, double& t) {
  const auto it = f.find("time");
  if (it == f.end() || it->second.size() != 8) return false;
  uint32_t sec, nsec;
  std::memcpy(&sec, it->second.data(), 4);
  std::memcpy(&nsec, it->second.data() + 4, 4);
  t = sec + nsec * 1e-9;
  return true;
}

/// One record inside a chunk's data.
struct InnerRecord {
  Fields header;
  const uint8_t* data;
  uint32_t size;
};

/// Splits a chunk's data into records; stops at the first malformed one.
std::vector<InnerRecord> split_records(const std::vector<uint8_t>& buf) {
  std::vector<InnerRecord> out;
  size_t i = 0;
  const size_t n = buf.size();
  while (n - i >= 4) {
    uint32_t hlen;
    std::memcpy(&hlen, &buf[i], 4);
    if (hlen > n - i - 4) break;
    InnerRecord r;
    if (!parse_fields(&buf[i + 4], hlen, r.header)) break;
    i += 4 + hlen;
    if (n - i < 4) break;
    std::memcpy(&r.size, &buf[i], 4);
    i += 4;
    if (r.size > n - i) break;
    r.data = &buf[i];
    i += r.size;
    out.push_back(std::move(r));
  }
  return out;
}

/// Walks the records of one chunk in file order: connection records update `conns` (id -> topic), message
/// records of a known connection go to `on_message(topic, time, data, size)`. Shared by scan and replay so
/// that both see exactly the same messages.
template <class OnConnection, class OnMessage>
void visit_chunk(const std::vector<uint8_t>& buf, std::map<uint32_t, std::string>& conns, OnConnection on_connection,
                 OnMessage on_message) {
  for (const InnerRecord& r : split_records(buf)) {
    uint32_t conn;
    double t;
    if (!u32_of(r.header, "conn", conn)) continue;
    const uint8_t op = op_of(r.header);
    if (op == kOpConnection) {
      const auto topic = r.header.find("topic");
      if (topic == r.header.end()) continue;
      Fields def;
      parse_fields(r.data, r.size, def);
      conns[conn] = topic->second;
      on_connection(topic->second, def["type"], def["message_definition"]);
    } else if (op == kOpMessage && time_of(r.header, t)) {
      const auto it = conns.find(conn);
      if (it != conns.end()) on_message(it->second, t, r.data, r.size);
    }
  }
}

}  // namespace

BagSalvage::BagSalvage(const std::string& path) : path_(path) {
  scan();
}

size_t BagSalvage::count(const std::string& topic) const {
  const auto it = counts_.find(topic);
  return it == counts_.end() ? 0 : it->second;
}

void BagSalvage::scan() {
  std::ifstream in(path_, std::ios::binary);
  char version[13];
  if (!in.read(version, 13) || std::memcmp(version, "#ROSBAG V2.0\n", 13) != 0) {
    throw BagError(path_ + ": not a ROS1 bag (format 2.0)");
  }
  in.seekg(0, std::ios::end);
  const uint64_t file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(13);
  bool first_message = true;
  while (true) {
    const uint64_t pos = static_cast<uint64_t>(in.tellg());
    if (pos == file_size) break;
    uint32_t hlen = 0, dlen = 0;
    std::vector<uint8_t> header;
    Fields f;
    if (!read_u32(in, hlen) || hlen > kMaxHeader || hlen > file_size - pos - 4) {
      stop_reason_ = "cut inside a record header at byte " + std::to_string(pos);
      break;
    }
    header.resize(hlen);
    in.read(reinterpret_cast<char*>(header.data()), hlen);
    if (!parse_fields(header.data(), hlen, f) || !read_u32(in, dlen) ||
        dlen > file_size - static_cast<uint64_t>(in.tellg())) {
      stop_reason_ = "cut inside a record at byte " + std::to_string(pos);
      break;
    }
    const uint64_t data_pos = static_cast<uint64_t>(in.tellg());
    const uint8_t op = op_of(f);
    if (op == kOpChunk) {
      if (f["compression"] != "none") {
        stop_reason_ = "a " + f["compression"] + "-compressed chunk at byte " + std::to_string(pos) +
                       " cannot be salvaged (run `rosbag reindex`)";
        break;
      }
      std::vector<uint8_t> buf(dlen);
      in.read(reinterpret_cast<char*>(buf.data()), dlen);
      chunks_.push_back({data_pos, dlen});
      visit_chunk(
          buf, conn_topic_,
          [this](const std::string& topic, const std::string& type, const std::string& definition) {
            types_[topic] = type;
            definitions_[topic] = definition;
          },
          [&](const std::string& topic, double t, const uint8_t*, uint32_t) {
            ++counts_[topic];
            t_begin_ = first_message ? t : std::min(t_begin_, t);
            t_end_ = first_message ? t : std::max(t_end_, t);
            first_message = false;
          });
    }
    in.seekg(static_cast<std::streamoff>(data_pos + dlen));
  }
}

void BagSalvage::for_each(const std::function<void(const SalvagedMessage&)>& fn) const {
  std::ifstream in(path_, std::ios::binary);
  std::vector<uint8_t> buf;
  std::vector<SalvagedMessage> messages;
  std::map<uint32_t, std::string> conns;  // rebuilt in file order, exactly as scan() did
  for (const Chunk& c : chunks_) {
    buf.resize(c.size);
    in.seekg(static_cast<std::streamoff>(c.data_pos));
    if (!in.read(reinterpret_cast<char*>(buf.data()), c.size)) return;
    messages.clear();
    visit_chunk(
        buf, conns, [](const std::string&, const std::string&, const std::string&) {},
        [&](const std::string& topic, double t, const uint8_t* data, uint32_t size) {
          messages.push_back({&types_.find(topic)->first, t, data, size});
        });
    std::stable_sort(messages.begin(), messages.end(),
                     [](const SalvagedMessage& a, const SalvagedMessage& b) { return a.t < b.t; });
    for (const SalvagedMessage& m : messages) fn(m);
  }
}

std::map<std::string, size_t> ros1_chunk_compressions(const std::string& path) {
  std::map<std::string, size_t> out;
  std::ifstream in(path, std::ios::binary);
  char version[13];
  if (!in.read(version, 13) || std::memcmp(version, "#ROSBAG V2.0\n", 13) != 0) return out;
  in.seekg(0, std::ios::end);
  const uint64_t file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(13);
  std::vector<uint8_t> header;
  while (true) {
    const uint64_t pos = static_cast<uint64_t>(in.tellg());
    uint32_t hlen = 0, dlen = 0;
    if (pos >= file_size || !read_u32(in, hlen) || hlen > kMaxHeader || hlen > file_size - pos - 4) break;
    header.resize(hlen);
    Fields f;
    if (!in.read(reinterpret_cast<char*>(header.data()), hlen) || !parse_fields(header.data(), hlen, f) ||
        !read_u32(in, dlen)) {
      break;
    }
    if (op_of(f) == kOpChunk) ++out[f["compression"]];
    const uint64_t next = static_cast<uint64_t>(in.tellg()) + dlen;
    if (next > file_size) break;
    in.seekg(static_cast<std::streamoff>(next));
  }
  return out;
}

}  // namespace liuw::io::detail
