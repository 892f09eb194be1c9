// MCAP reader: memory-maps the file and reads its data section in one linear pass (chunked or not; chunks
// uncompressed, zstd or lz4 frames; CRCs checked when the writer gave them), delivering messages in log-time
// order: messages wait in a heap until the next chunk's message_start_time shows nothing earlier can follow.
// The summary (statistics, channels, chunk index) is used when present; without one the file is scanned once at
// open to list its topics. A read of a time window skips the chunks outside it unread (by their headers) and, with
// a chunk index, reads only the part of the data section between the first and the last chunk that overlaps the
// window (as indexed MCAP readers do, it then expects every message in a chunk). Records are read within their own
// length, so padding and fields added by later versions of the format are skipped; attachments, metadata and index
// records between chunks are ignored.
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <queue>
#include <set>

#include "container.hpp"
#include "mcap_format.hpp"

namespace liuw::io::detail {

const char* mcap::op_name(uint8_t op) {
  switch (op) {
    case kHeader:
      return "header";
    case kFooter:
      return "footer";
    case kSchema:
      return "schema";
    case kChannel:
      return "channel";
    case kMessage:
      return "message";
    case kChunk:
      return "chunk";
    case kMessageIndex:
      return "message index";
    case kChunkIndex:
      return "chunk index";
    case kAttachment:
      return "attachment";
    case kAttachmentIndex:
      return "attachment index";
    case kStatistics:
      return "statistics";
    case kMetadata:
      return "metadata";
    case kMetadataIndex:
      return "metadata index";
    case kSummaryOffset:
      return "summary offset";
    case kDataEnd:
      return "data end";
    default:
      return "unknown";
  }
}

namespace {

namespace fmt = mcap;
using mcap::Cursor;

uint64_t g_max_chunk_bytes = uint64_t{1} << 30;

double ns_to_sec(uint64_t ns) {
  return static_cast<double>(ns / 1000000000ull) + 1e-9 * static_cast<double>(ns % 1000000000ull);
}

/// Seconds -> nanoseconds, clamped to what a log time can hold.
uint64_t sec_to_ns(double s) {
  if (!(s > 0.0)) return 0;
  if (s >= 1.8e10) return UINT64_MAX;
  return static_cast<uint64_t>(s * 1e9);
}

uint64_t u64_at(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

/// The whole file, read-only mapped.
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw BagError(path + ": cannot open (" + std::strerror(errno) + ")");
    struct stat st {};
    if (fstat(fd, &st) != 0) {
      ::close(fd);
      throw BagError(path + ": cannot stat (" + std::strerror(errno) + ")");
    }
    size_ = static_cast<uint64_t>(st.st_size);
    if (size_ > 0) {
      void* m = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (m == MAP_FAILED) {
        ::close(fd);
        throw BagError(path + ": cannot map the file (" + std::strerror(errno) + ")");
      }
      data_ = static_cast<const uint8_t*>(m);
      madvise(m, size_, MADV_SEQUENTIAL);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) munmap(const_cast<uint8_t*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const uint8_t* data() const { return data_; }
  uint64_t size() const { return size_; }

 private:
  const uint8_t* data_ = nullptr;
  uint64_t size_ = 0;
};

/// A decompressed chunk, recycled once all its messages are delivered.
struct Buffer {
  std::unique_ptr<uint8_t[]> bytes;
  size_t capacity = 0;
  void ensure(size_t n) {
    if (n <= capacity) return;
    bytes.reset(new uint8_t[n]);  // not value-initialised: decompression overwrites it
    capacity = n;
  }
};

class Decompressor {
 public:
  ~Decompressor() {
    if (zstd_) ZSTD_freeDCtx(zstd_);
    if (lz4_) LZ4F_freeDecompressionContext(lz4_);
  }
  /// Decompresses exactly `out_size` bytes; an error text on failure.
  std::string run(const std::string& compression, const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
    if (compression == "zstd") {
      if (!zstd_) zstd_ = ZSTD_createDCtx();
      const size_t r = ZSTD_decompressDCtx(zstd_, out, out_size, in, in_size);
      if (ZSTD_isError(r)) return std::string("zstd: ") + ZSTD_getErrorName(r);
      if (r != out_size)
        return "zstd data holds " + std::to_string(r) + " bytes, the chunk says " + std::to_string(out_size);
      return "";
    }
    if (!lz4_ && LZ4F_isError(LZ4F_createDecompressionContext(&lz4_, LZ4F_VERSION))) return "lz4: no context";
    LZ4F_resetDecompressionContext(lz4_);
    size_t done_in = 0, done_out = 0, hint = 1;
    while (hint != 0) {
      size_t n_out = out_size - done_out, n_in = in_size - done_in;
      hint = LZ4F_decompress(lz4_, out + done_out, &n_out, in + done_in, &n_in, nullptr);
      if (LZ4F_isError(hint)) return std::string("lz4: ") + LZ4F_getErrorName(hint);
      done_in += n_in;
      done_out += n_out;
      if (hint != 0 && n_in == 0 && n_out == 0) {
        return done_in == in_size ? "lz4 frame is cut short"
                                  : "lz4 data holds more than the chunk's " + std::to_string(out_size) + " bytes";
      }
    }
    if (done_out != out_size)
      return "lz4 data holds " + std::to_string(done_out) + " bytes, the chunk says " + std::to_string(out_size);
    return "";
  }

 private:
  ZSTD_DCtx* zstd_ = nullptr;
  LZ4F_dctx* lz4_ = nullptr;
};

class McapContainer : public Container {
 public:
  explicit McapContainer(const std::string& path) : path_(path), file_(path) {
    info_.path = path;
    info_.format = "MCAP";
    open();
  }

  void read(const std::vector<std::string>& topics, const TimeWindow& window,
            const std::function<void(const RawMessage&)>& fn) override {
    std::set<std::string> wanted(topics.begin(), topics.end());
    wanted_all_ = wanted.empty();
    wanted_topics_ = std::move(wanted);
    window_ = window;
    from_ns_ = window.bounded() ? sec_to_ns(window.from - kSeekMargin) : 0;
    to_ns_ = window.bounded() && std::isfinite(window.to) ? sec_to_ns(window.to + kSeekMargin) : UINT64_MAX;
    uint64_t begin = 8, end = data_end_;
    if (window.bounded() && !chunks_in_window(begin, end)) return;
    deliver_ = &fn;
    const PassResult r = pass(true, begin, end);
    deliver_ = nullptr;
    window_ = TimeWindow{};
    from_ns_ = 0;
    to_ns_ = UINT64_MAX;
    if (!r.stop.empty()) throw BagError(path_ + ": " + r.stop);
  }

  std::string describe(const RawMessage& m) const override {
    if (m.where_b == 0) return "message record at byte " + std::to_string(m.where_a);
    return "message " + std::to_string(m.where_b) + " of the chunk at byte " + std::to_string(m.where_a);
  }

 private:
  struct Channel {
    std::string topic, encoding;
    uint16_t schema = 0;
    int topic_index = -1;
  };
  struct Schema {
    std::string name, encoding, data;
  };
  struct Pending {
    uint64_t time, order;
    uint16_t channel;
    const uint8_t* data;
    size_t size;
    uint64_t where_a, where_b;
    int chunk;  ///< index into live_ (-1: points into the mapped file)
    bool operator>(const Pending& o) const { return time != o.time ? time > o.time : order > o.order; }
  };
  struct Live {
    Buffer buffer;
    size_t remaining = 0;
  };
  struct PassResult {
    std::string stop;  ///< why the pass ended early (truncation), "" when it reached the end of the data section
    uint64_t messages = 0;
    uint64_t last_time = 0;
  };
  struct Counter {
    size_t count = 0;
    uint64_t first = 0, last = 0;
  };
  /// A chunk as the chunk index lists it.
  struct ChunkRef {
    uint64_t start_time, end_time, offset, length;
  };

  [[noreturn]] void fail(const std::string& why) const { throw BagError(path_ + ": " + why); }

  void open() {
    const uint8_t* p = file_.data();
    const uint64_t n = file_.size();
    if (n == 0) fail("empty file (0 bytes), not an MCAP file");
    if (n < 8 || std::memcmp(p, fmt::kMagic, 8) != 0) fail("not an MCAP file (no magic bytes)");
    if (n < 8 + fmt::kRecordHeader || p[8] != fmt::kHeader) fail("not an MCAP file: no header record after the magic");
    // A closed file ends with <footer record><magic>.
    const bool closed = n >= 16 + fmt::kRecordHeader + fmt::kFooterRecord &&
                        std::memcmp(p + n - 8, fmt::kMagic, 8) == 0 && p[n - 8 - fmt::kFooterRecord] == fmt::kFooter &&
                        u64_at(p + n - 8 - fmt::kFooterRecord + 1) == 20;
    uint64_t summary_start = 0;
    if (closed) {
      footer_pos_ = n - 8 - fmt::kFooterRecord;
      summary_start = u64_at(p + footer_pos_ + fmt::kRecordHeader);
      data_end_ = summary_start > 0 && summary_start < footer_pos_ ? summary_start : footer_pos_;
    } else {
      data_end_ = n;
      info_.truncated = true;
      info_.notes.push_back("the file has no footer (cut short or not closed by its writer): reading it linearly");
    }
    bool have_stats = false;
    if (closed && summary_start > 0) have_stats = read_summary(summary_start, footer_pos_);
    std::string index_text;
    if (closed && summary_start > 0) {
      index_text = "summary section" +
                   std::string(chunk_index_count_ > 0 ? " with chunk index" : " without chunk index") +
                   (have_stats ? "" : ", no message counts");
    } else {
      index_text = closed ? "no summary section" : "no footer";
    }
    if (!have_stats) {
      // No counts to list the topics with: one pass over the file counts them (and finds a truncation).
      info_.indexed = false;
      counting_ = true;
      const PassResult r = pass(false);
      counting_ = false;
      if (!r.stop.empty()) {
        info_.truncated = true;
        info_.truncation = r.stop;
      } else if (info_.truncated) {
        info_.truncation = "the file ends after its last complete record, without a footer";
      }
      finish_topics_from_counts();
    }
    std::string chunks;
    for (const auto& kv : compressions_) {
      chunks += (chunks.empty() ? "" : ", ") + (kv.first.empty() ? std::string("uncompressed") : kv.first) + " x " +
                std::to_string(kv.second);
    }
    info_.details = index_text + "; chunks: " + (chunks.empty() ? "none" : chunks);
    if (attachments_ > 0) info_.details += "; attachments: " + std::to_string(attachments_);
    if (metadata_ > 0) info_.details += "; metadata records: " + std::to_string(metadata_);
  }

  /// Reads the summary section; true when it has message counts per channel (then no scan is needed).
  bool read_summary(uint64_t start, uint64_t end) {
    const uint8_t* p = file_.data();
    std::map<uint16_t, uint64_t> counts;
    bool have_stats = false;
    bool refs_ok = true;
    uint64_t t0 = 0, t1 = 0;
    for (uint64_t pos = start; pos < end;) {
      if (end - pos < fmt::kRecordHeader) break;
      const uint8_t op = p[pos];
      const uint64_t len = u64_at(p + pos + 1);
      if (len > end - pos - fmt::kRecordHeader) {
        info_.notes.push_back("summary section cut at byte " + std::to_string(pos) + ": scanning the file instead");
        return false;
      }
      Cursor c(p + pos + fmt::kRecordHeader, len);
      if (op == fmt::kSchema || op == fmt::kChannel) {
        register_record(op, c, pos);
      } else if (op == fmt::kStatistics) {
        c.get<uint64_t>();
        c.get<uint16_t>();
        c.get<uint32_t>();
        attachments_ = c.get<uint32_t>();
        metadata_ = c.get<uint32_t>();
        c.get<uint32_t>();
        t0 = c.get<uint64_t>();
        t1 = c.get<uint64_t>();
        uint64_t map_bytes = 0;
        const uint8_t* m = c.bytes(map_bytes);
        if (c.ok() && m) {
          Cursor e(m, map_bytes);
          while (e.left() >= 10) {
            const uint16_t ch = e.get<uint16_t>();
            counts[ch] = e.get<uint64_t>();
          }
          have_stats = !counts.empty();
        }
      } else if (op == fmt::kChunkIndex) {
        ChunkRef ref{};
        ref.start_time = c.get<uint64_t>();
        ref.end_time = c.get<uint64_t>();
        ref.offset = c.get<uint64_t>();
        ref.length = c.get<uint64_t>();
        uint64_t map_bytes = 0;
        c.bytes(map_bytes);
        c.get<uint64_t>();
        const std::string compression = c.string();
        if (c.ok()) {
          ++compressions_[compression];
          ++chunk_index_count_;
          chunk_refs_.push_back(ref);
        } else {
          refs_ok = false;
        }
      }
      pos += fmt::kRecordHeader + len;
    }
    // Usable for seeking only when every entry points at a chunk record inside the data section.
    for (const ChunkRef& ref : chunk_refs_) {
      refs_ok = refs_ok && ref.offset >= 8 && ref.offset < data_end_ && ref.length <= data_end_ - ref.offset &&
                ref.length >= fmt::kRecordHeader && p[ref.offset] == fmt::kChunk;
    }
    chunk_refs_ok_ = refs_ok && !chunk_refs_.empty();
    if (!have_stats) return false;
    // Topics from the channels and their counts.
    std::map<std::pair<std::string, std::string>, TopicInfo> topics;
    for (const auto& kv : channels_) {
      TopicInfo& t = topic_entry(topics, kv.second);
      const auto it = counts.find(kv.first);
      if (it != counts.end()) t.count += it->second;
    }
    info_.t_begin = ns_to_sec(t0);
    info_.t_end = ns_to_sec(t1);
    finish_topics(topics);
    return true;
  }

  TopicInfo& topic_entry(std::map<std::pair<std::string, std::string>, TopicInfo>& topics, const Channel& ch) {
    const Schema* s = schema_of(ch.schema);
    const std::string type = s ? s->name : "";
    TopicInfo& t = topics[{ch.topic, type}];
    t.name = ch.topic;
    t.type = type;
    t.encoding = ch.encoding;
    if (s && (s->encoding == "ros2msg" || s->encoding == "ros1msg")) t.definition = s->data;
    return t;
  }

  const Schema* schema_of(uint16_t id) const {
    const auto it = schemas_.find(id);
    return it == schemas_.end() ? nullptr : &it->second;
  }

  /// Sorts the topics and points every channel at its entry.
  void finish_topics(std::map<std::pair<std::string, std::string>, TopicInfo>& topics) {
    info_.topics.clear();
    for (auto& kv : topics) info_.topics.push_back(kv.second);
    for (auto& kv : channels_) kv.second.topic_index = find_topic(kv.second);
  }

  int find_topic(const Channel& ch) const {
    const Schema* s = schema_of(ch.schema);
    const std::string type = s ? s->name : "";
    for (size_t i = 0; i < info_.topics.size(); ++i) {
      if (info_.topics[i].name == ch.topic && info_.topics[i].type == type) return static_cast<int>(i);
    }
    return -1;
  }

  void finish_topics_from_counts() {
    std::map<std::pair<std::string, std::string>, TopicInfo> topics;
    bool first = true;
    for (const auto& kv : channels_) {
      TopicInfo& t = topic_entry(topics, kv.second);
      const auto it = per_channel_.find(kv.first);
      if (it == per_channel_.end()) continue;
      const Counter& c = it->second;
      if (c.count == 0) continue;
      t.t_begin = t.count == 0 ? ns_to_sec(c.first) : std::min(t.t_begin, ns_to_sec(c.first));
      t.t_end = std::max(t.t_end, ns_to_sec(c.last));
      t.count += c.count;
      info_.t_begin = first ? t.t_begin : std::min(info_.t_begin, t.t_begin);
      info_.t_end = first ? t.t_end : std::max(info_.t_end, t.t_end);
      first = false;
    }
    finish_topics(topics);
  }

  /// A schema or channel record (data section, chunk or summary); a second record with a known id is ignored.
  void register_record(uint8_t op, Cursor& c, uint64_t pos) {
    if (op == fmt::kSchema) {
      const uint16_t id = c.get<uint16_t>();
      Schema s;
      s.name = c.string();
      s.encoding = c.string();
      uint64_t n = 0;
      const uint8_t* d = c.bytes(n);
      if (!c.ok()) {
        note("schema record at byte " + std::to_string(pos) + " is malformed; ignored");
        return;
      }
      s.data.assign(reinterpret_cast<const char*>(d), n);
      if (id != 0) schemas_.emplace(id, std::move(s));
      return;
    }
    const uint16_t id = c.get<uint16_t>();
    Channel ch;
    ch.schema = c.get<uint16_t>();
    ch.topic = c.string();
    ch.encoding = c.string();
    if (!c.ok()) {
      note("channel record at byte " + std::to_string(pos) + " is malformed; ignored");
      return;
    }
    if (channels_.count(id)) return;
    if (!counting_) ch.topic_index = find_topic(ch);
    channels_.emplace(id, std::move(ch));
  }

  bool wanted(const Channel& ch) const {
    return ch.topic_index >= 0 && (wanted_all_ || wanted_topics_.count(ch.topic) > 0);
  }

  /// One message record (in a chunk when chunk >= 0).
  void on_message(Cursor& c, uint64_t where_a, uint64_t where_b, int chunk) {
    const uint16_t channel = c.get<uint16_t>();
    c.get<uint32_t>();  // sequence
    const uint64_t log_time = c.get<uint64_t>();
    c.get<uint64_t>();  // publish_time
    if (!c.ok()) {
      note("message record at byte " + std::to_string(where_a) + " is shorter than its fields; skipped");
      return;
    }
    const auto it = channels_.find(channel);
    if (it == channels_.end()) {
      note("message on channel " + std::to_string(channel) + " with no channel record before it (at byte " +
           std::to_string(where_a) + "); its messages are skipped");
      return;
    }
    if (counting_) {
      Counter& k = per_channel_[channel];
      k.first = k.count == 0 ? log_time : std::min(k.first, log_time);
      k.last = std::max(k.last, log_time);
      ++k.count;
      return;
    }
    if (!wanted(it->second) || !window_.contains(ns_to_sec(log_time))) return;
    heap_.push({log_time, order_++, channel, c.here(), static_cast<size_t>(c.left()), where_a, where_b, chunk});
    if (chunk >= 0) ++live_[chunk].remaining;
  }

  /// Delivers every waiting message older than `watermark` (all of them for UINT64_MAX).
  void flush(uint64_t watermark, PassResult& r) {
    while (!heap_.empty() && heap_.top().time < watermark) {
      const Pending m = heap_.top();
      heap_.pop();
      const Channel& ch = channels_.at(m.channel);
      RawMessage raw;
      raw.topic = &info_.topics[static_cast<size_t>(ch.topic_index)];
      raw.t = ns_to_sec(m.time);
      raw.data = m.data;
      raw.size = m.size;
      raw.wire = ch.encoding == "ros1" ? Wire::kRos1 : Wire::kCdr;
      raw.where_a = m.where_a;
      raw.where_b = m.where_b;
      ++r.messages;
      r.last_time = m.time;
      (*deliver_)(raw);
      if (m.chunk >= 0 && --live_[m.chunk].remaining == 0) release(m.chunk);
    }
  }

  void release(int chunk) {
    auto it = live_.find(chunk);
    if (it == live_.end()) return;
    pool_.push_back(std::move(it->second.buffer));
    live_.erase(it);
  }

  /// A chunk record at `pos`: decompressed (or used in place) and its records handled.
  void on_chunk(Cursor& c, uint64_t pos, PassResult& r) {
    const uint64_t start_time = c.get<uint64_t>();
    const uint64_t end_time = c.get<uint64_t>();
    const uint64_t size = c.get<uint64_t>();
    const uint32_t crc = c.get<uint32_t>();
    const std::string compression = c.string();
    uint64_t stored = 0;
    const uint8_t* records = c.bytes(stored, true);
    if (!c.ok()) {
      note("chunk record at byte " + std::to_string(pos) + " is shorter than its fields; skipped");
      return;
    }
    if (counting_) ++compressions_[compression];
    if (!compression.empty() && compression != "zstd" && compression != "lz4") {
      fail("chunk at byte " + std::to_string(pos) + " is compressed with '" + compression +
           "', which liuw cannot read (it reads zstd, lz4 and uncompressed chunks)");
    }
    const bool timed = start_time != 0 || end_time != 0;
    if (!counting_ && timed && (end_time < from_ns_ || start_time > to_ns_)) return;  // outside the read's window
    if (!counting_ && deliver_ && timed) flush(start_time, r);
    const uint8_t* data = records;
    int id = -1;
    if (!compression.empty()) {
      if (size > g_max_chunk_bytes) {
        note("chunk at byte " + std::to_string(pos) + " claims " + std::to_string(size) +
             " bytes uncompressed (more than the limit of " + std::to_string(g_max_chunk_bytes) + "); skipped");
        return;
      }
      id = next_chunk_++;
      Live& live = live_[id];
      if (!pool_.empty()) {
        live.buffer = std::move(pool_.back());
        pool_.pop_back();
      }
      live.buffer.ensure(std::max<uint64_t>(size, 1));
      const std::string err = decompressor_.run(compression, records, stored, live.buffer.bytes.get(), size);
      if (!err.empty()) {
        release(id);
        note("chunk at byte " + std::to_string(pos) + " does not decompress (" + err + "); its messages are skipped");
        return;
      }
      data = live.buffer.bytes.get();
    } else if (stored != size) {
      note("uncompressed chunk at byte " + std::to_string(pos) + " holds " + std::to_string(stored) +
           " bytes but says " + std::to_string(size) + "; read as stored");
    }
    const uint64_t n = compression.empty() ? stored : size;
    if (crc != 0 && check_crc_ && crc32_of(data, n) != crc) {
      if (id >= 0) release(id);
      note("chunk at byte " + std::to_string(pos) + " fails its CRC check (corrupt file); its messages are skipped");
      return;
    }
    uint64_t index = 0;
    for (uint64_t i = 0; i < n;) {
      if (n - i < fmt::kRecordHeader || u64_at(data + i + 1) > n - i - fmt::kRecordHeader) {
        note("chunk at byte " + std::to_string(pos) + " has a record running past its end at offset " +
             std::to_string(i) + "; the rest of the chunk is skipped");
        break;
      }
      const uint8_t op = data[i];
      const uint64_t len = u64_at(data + i + 1);
      Cursor rc(data + i + fmt::kRecordHeader, len);
      if (op == fmt::kSchema || op == fmt::kChannel) {
        register_record(op, rc, pos);
      } else if (op == fmt::kMessage) {
        on_message(rc, pos, ++index, id);
      }
      i += fmt::kRecordHeader + len;
    }
    if (id >= 0 && live_.count(id) && live_[id].remaining == 0) release(id);
  }

  static uint32_t crc32_of(const uint8_t* data, uint64_t n) {
    uLong crc = crc32(0L, Z_NULL, 0);
    while (n > 0) {
      const uInt step = static_cast<uInt>(std::min<uint64_t>(n, 1u << 30));
      crc = crc32(crc, data, step);
      data += step;
      n -= step;
    }
    return static_cast<uint32_t>(crc);
  }

  /// The part [begin, end) of the data section that holds the chunks overlapping the read's window, from the
  /// chunk index (unchanged when there is no usable index); false when no chunk overlaps it.
  bool chunks_in_window(uint64_t& begin, uint64_t& end) const {
    if (!chunk_refs_ok_) return true;
    uint64_t first = UINT64_MAX, last = 0;
    for (const ChunkRef& ref : chunk_refs_) {
      if (ref.end_time < from_ns_ || ref.start_time > to_ns_) continue;
      first = std::min(first, ref.offset);
      last = std::max(last, ref.offset + ref.length);
    }
    if (first == UINT64_MAX) return false;
    begin = first;
    end = last;
    return true;
  }

  /// The linear pass over the data section, or its part [begin, end) (record boundaries): counting (open without
  /// summary) or delivering (read).
  PassResult pass(bool deliver, uint64_t begin = 8, uint64_t end = 0) {
    PassResult r;
    const uint8_t* p = file_.data();
    order_ = 0;
    const uint64_t data_end = end > 0 ? end : data_end_;
    for (uint64_t pos = begin; pos < data_end;) {
      if (data_end - pos < fmt::kRecordHeader) {
        r.stop = "truncated MCAP: cut inside the record header at byte " + std::to_string(pos);
        break;
      }
      const uint8_t op = p[pos];
      const uint64_t len = u64_at(p + pos + 1);
      if (len > data_end - pos - fmt::kRecordHeader) {
        r.stop = "truncated MCAP: the " + std::string(fmt::op_name(op)) + " record at byte " + std::to_string(pos) +
                 " needs " + std::to_string(len) + " bytes, the file ends " +
                 std::to_string(data_end - pos - fmt::kRecordHeader) + " bytes after its header";
        break;
      }
      Cursor c(p + pos + fmt::kRecordHeader, len);
      if (op == fmt::kDataEnd || op == fmt::kFooter) break;
      if (op == fmt::kSchema || op == fmt::kChannel) {
        register_record(op, c, pos);
      } else if (op == fmt::kMessage) {
        if (deliver && !counting_) {
          // A message outside chunks: everything waiting that is older goes first.
          Cursor probe(p + pos + fmt::kRecordHeader, len);
          probe.get<uint16_t>();
          probe.get<uint32_t>();
          const uint64_t t = probe.get<uint64_t>();
          if (probe.ok()) flush(t, r);
        }
        on_message(c, pos, 0, -1);
      } else if (op == fmt::kChunk) {
        on_chunk(c, pos, r);
      } else if (counting_ && op == fmt::kAttachment) {
        ++attachments_;
      } else if (counting_ && op == fmt::kMetadata) {
        ++metadata_;
      }
      pos += fmt::kRecordHeader + len;
    }
    if (deliver) {
      flush(UINT64_MAX, r);
      if (!r.stop.empty()) {
        r.stop += ": read " + std::to_string(r.messages) + " messages up to t=" + fmt_time(ns_to_sec(r.last_time));
      } else if (info_.truncated) {
        r.stop = "truncated MCAP (no footer): read " + std::to_string(r.messages) +
                 " messages up to t=" + fmt_time(ns_to_sec(r.last_time));
      }
    }
    return r;
  }

  std::string path_;
  MappedFile file_;
  uint64_t data_end_ = 0, footer_pos_ = 0;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::map<uint16_t, Counter> per_channel_;
  std::map<std::string, size_t> compressions_;
  size_t chunk_index_count_ = 0;
  std::vector<ChunkRef> chunk_refs_;
  bool chunk_refs_ok_ = false;  ///< chunk_refs_ lists every chunk and may be used to seek
  uint64_t attachments_ = 0, metadata_ = 0;
  bool counting_ = false;
  bool check_crc_ = true;
  // Delivery state.
  bool wanted_all_ = true;
  std::set<std::string> wanted_topics_;
  const std::function<void(const RawMessage&)>* deliver_ = nullptr;
  TimeWindow window_;                          ///< of the read under way
  uint64_t from_ns_ = 0, to_ns_ = UINT64_MAX;  ///< the window widened by kSeekMargin [ns]
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> heap_;
  uint64_t order_ = 0;
  std::map<int, Live> live_;
  std::vector<Buffer> pool_;
  int next_chunk_ = 0;
  Decompressor decompressor_;
};

}  // namespace

void set_mcap_chunk_limit(uint64_t bytes) {
  g_max_chunk_bytes = bytes;
}

std::unique_ptr<Container> open_mcap(const std::string& path) {
  return std::make_unique<McapContainer>(path);
}

}  // namespace liuw::io::detail
