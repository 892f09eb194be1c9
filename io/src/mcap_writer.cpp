// MCAP writer (ROS 2 profile): <magic><header>[chunk <message index>...]<data end><summary: schemas, channels,
// statistics, chunk indexes><summary offsets><footer><magic>. Schema and channel records go into the chunk where
// their topic first appears (and into the summary); every chunk carries the CRC32 of its records.
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "mcap_format.hpp"
#include "message_sink.hpp"

namespace liuw::io::detail {
namespace {

namespace fmt = mcap;

/// A growable little-endian record buffer.
class Bytes {
 public:
  template <class T>
  void put(T v) {
    const size_t at = b_.size();
    b_.resize(at + sizeof(T));
    std::memcpy(b_.data() + at, &v, sizeof(T));
  }
  void put_string(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    b_.insert(b_.end(), s.begin(), s.end());
  }
  void put_bytes(const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  /// Starts a record; finish_record(at) fills in its length.
  size_t begin_record(uint8_t op) {
    put<uint8_t>(op);
    const size_t at = b_.size();
    put<uint64_t>(0);
    return at;
  }
  void finish_record(size_t at) {
    const uint64_t len = b_.size() - at - 8;
    std::memcpy(b_.data() + at, &len, 8);
  }
  std::vector<uint8_t>& raw() { return b_; }
  size_t size() const { return b_.size(); }
  void clear() { b_.clear(); }

 private:
  std::vector<uint8_t> b_;
};

struct ChunkIndex {
  uint64_t start, end, offset, length;
  std::map<uint16_t, uint64_t> index_offsets;
  uint64_t index_length;
  std::string compression;
  uint64_t compressed, uncompressed;
};

class McapSink : public MessageSink {
 public:
  McapSink(const std::string& path, McapCompression compression, size_t chunk_bytes)
      : path_(path), chunk_bytes_(chunk_bytes) {
    compression_ = compression == McapCompression::kZstd ? "zstd" : compression == McapCompression::kLz4 ? "lz4" : "";
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) throw BagWriteError("mcap writer: cannot create " + path + ": " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    Bytes head;
    head.put_bytes(fmt::kMagic, 8);
    const size_t at = head.begin_record(fmt::kHeader);
    head.put_string("ros2");
    head.put_string("liuw");
    head.finish_record(at);
    emit(head);
  }
  ~McapSink() override {
    if (file_) std::fclose(file_);
    if (zstd_) ZSTD_freeCCtx(zstd_);
  }

  int add_topic(const std::string& topic, const std::string& type, const std::string& definition) override {
    uint16_t schema = 0;
    for (const auto& kv : schemas_) {
      if (kv.second.first == type) schema = kv.first;
    }
    if (schema == 0) {
      schema = static_cast<uint16_t>(schemas_.size() + 1);
      schemas_[schema] = {type, definition};
    }
    const auto id = static_cast<uint16_t>(channels_.size() + 1);
    channels_[id] = {topic, schema};
    return id;
  }

  void write(int topic, uint64_t ns, const uint8_t* data, size_t size) override {
    const auto ch = static_cast<uint16_t>(topic);
    if (!announced_.count(ch)) {
      announced_.insert(ch);
      if (!schema_written_.count(channels_.at(ch).second)) {
        schema_written_.insert(channels_.at(ch).second);
        schema_record(chunk_, channels_.at(ch).second);
      }
      channel_record(chunk_, ch);
    }
    if (chunk_messages_ == 0) chunk_start_ = chunk_end_ = ns;
    chunk_start_ = std::min(chunk_start_, ns);
    chunk_end_ = std::max(chunk_end_, ns);
    index_[ch].emplace_back(ns, chunk_.size());
    const size_t at = chunk_.begin_record(fmt::kMessage);
    chunk_.put<uint16_t>(ch);
    chunk_.put<uint32_t>(sequence_[ch]++);
    chunk_.put<uint64_t>(ns);  // log time
    chunk_.put<uint64_t>(ns);  // publish time
    chunk_.put_bytes(data, size);
    chunk_.finish_record(at);
    ++chunk_messages_;
    ++counts_[ch];
    if (messages_ == 0) t_first_ = ns;
    t_first_ = std::min(t_first_, ns);
    t_last_ = std::max(t_last_, ns);
    ++messages_;
    if (chunk_.size() >= chunk_bytes_) flush_chunk();
  }

  void close() override {
    if (!file_) return;
    flush_chunk();
    Bytes b;
    size_t at = b.begin_record(fmt::kDataEnd);
    b.put<uint32_t>(0);
    b.finish_record(at);
    emit(b);
    // Summary, grouped by opcode.
    const uint64_t summary_start = offset_;
    std::vector<std::pair<uint8_t, std::pair<uint64_t, uint64_t>>> groups;
    auto group = [&](uint8_t op, Bytes& g) {
      if (g.size() == 0) return;
      groups.push_back({op, {offset_, g.size()}});
      emit(g);
    };
    Bytes schemas, channels, stats, chunks;
    for (const auto& kv : schemas_) schema_record(schemas, kv.first);
    for (const auto& kv : channels_) channel_record(channels, kv.first);
    at = stats.begin_record(fmt::kStatistics);
    stats.put<uint64_t>(messages_);
    stats.put<uint16_t>(static_cast<uint16_t>(schemas_.size()));
    stats.put<uint32_t>(static_cast<uint32_t>(channels_.size()));
    stats.put<uint32_t>(0);  // attachments
    stats.put<uint32_t>(0);  // metadata
    stats.put<uint32_t>(static_cast<uint32_t>(chunk_index_.size()));
    stats.put<uint64_t>(messages_ ? t_first_ : 0);
    stats.put<uint64_t>(messages_ ? t_last_ : 0);
    stats.put<uint32_t>(static_cast<uint32_t>(counts_.size() * 10));
    for (const auto& kv : counts_) {
      stats.put<uint16_t>(kv.first);
      stats.put<uint64_t>(kv.second);
    }
    stats.finish_record(at);
    for (const ChunkIndex& c : chunk_index_) {
      at = chunks.begin_record(fmt::kChunkIndex);
      chunks.put<uint64_t>(c.start);
      chunks.put<uint64_t>(c.end);
      chunks.put<uint64_t>(c.offset);
      chunks.put<uint64_t>(c.length);
      chunks.put<uint32_t>(static_cast<uint32_t>(c.index_offsets.size() * 10));
      for (const auto& kv : c.index_offsets) {
        chunks.put<uint16_t>(kv.first);
        chunks.put<uint64_t>(kv.second);
      }
      chunks.put<uint64_t>(c.index_length);
      chunks.put_string(c.compression);
      chunks.put<uint64_t>(c.compressed);
      chunks.put<uint64_t>(c.uncompressed);
      chunks.finish_record(at);
    }
    group(fmt::kSchema, schemas);
    group(fmt::kChannel, channels);
    group(fmt::kStatistics, stats);
    group(fmt::kChunkIndex, chunks);
    const uint64_t offsets_start = offset_;
    Bytes offs;
    for (const auto& g : groups) {
      at = offs.begin_record(fmt::kSummaryOffset);
      offs.put<uint8_t>(g.first);
      offs.put<uint64_t>(g.second.first);
      offs.put<uint64_t>(g.second.second);
      offs.finish_record(at);
    }
    emit(offs);
    Bytes foot;
    at = foot.begin_record(fmt::kFooter);
    foot.put<uint64_t>(summary_start);
    foot.put<uint64_t>(offsets_start);
    foot.put<uint32_t>(0);  // no summary CRC
    foot.finish_record(at);
    foot.put_bytes(fmt::kMagic, 8);
    emit(foot);
    const bool ok = std::fflush(file_) == 0;
    std::fclose(file_);
    file_ = nullptr;
    if (!ok) throw BagWriteError("mcap writer: writing " + path_ + " failed");
  }

 private:
  void emit(Bytes& b) {
    if (b.size() == 0) return;
    if (std::fwrite(b.raw().data(), 1, b.size(), file_) != b.size()) {
      throw BagWriteError("mcap writer: writing " + path_ + " failed: " + std::strerror(errno));
    }
    offset_ += b.size();
    b.clear();
  }

  void schema_record(Bytes& b, uint16_t id) {
    const auto& s = schemas_.at(id);
    const size_t at = b.begin_record(fmt::kSchema);
    b.put<uint16_t>(id);
    b.put_string(s.first);
    b.put_string("ros2msg");
    b.put_string(s.second);  // u32 length + bytes, as a String
    b.finish_record(at);
  }

  void channel_record(Bytes& b, uint16_t id) {
    const auto& c = channels_.at(id);
    const size_t at = b.begin_record(fmt::kChannel);
    b.put<uint16_t>(id);
    b.put<uint16_t>(c.second);
    b.put_string(c.first);
    b.put_string("cdr");
    const std::string key = "offered_qos_profiles", value;
    b.put<uint32_t>(static_cast<uint32_t>(8 + key.size() + value.size()));
    b.put_string(key);
    b.put_string(value);
    b.finish_record(at);
  }

  void flush_chunk() {
    if (chunk_.size() == 0) return;
    std::vector<uint8_t>& records = chunk_.raw();
    const uint32_t crc =
        static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), records.data(), static_cast<uInt>(records.size())));
    const uint8_t* stored = records.data();
    size_t stored_size = records.size();
    if (compression_ == "zstd") {
      if (!zstd_) zstd_ = ZSTD_createCCtx();
      packed_.resize(ZSTD_compressBound(records.size()));
      const size_t n = ZSTD_compressCCtx(zstd_, packed_.data(), packed_.size(), records.data(), records.size(), 1);
      if (ZSTD_isError(n)) throw BagWriteError("mcap writer: zstd failed: " + std::string(ZSTD_getErrorName(n)));
      stored = packed_.data();
      stored_size = n;
    } else if (compression_ == "lz4") {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = records.size();
      packed_.resize(LZ4F_compressFrameBound(records.size(), &prefs));
      const size_t n = LZ4F_compressFrame(packed_.data(), packed_.size(), records.data(), records.size(), &prefs);
      if (LZ4F_isError(n)) throw BagWriteError("mcap writer: lz4 failed: " + std::string(LZ4F_getErrorName(n)));
      stored = packed_.data();
      stored_size = n;
    }
    ChunkIndex ci;
    ci.start = chunk_start_;
    ci.end = chunk_end_;
    ci.offset = offset_;
    ci.compression = compression_;
    ci.compressed = stored_size;
    ci.uncompressed = records.size();
    Bytes b;
    const size_t at = b.begin_record(fmt::kChunk);
    b.put<uint64_t>(chunk_start_);
    b.put<uint64_t>(chunk_end_);
    b.put<uint64_t>(records.size());
    b.put<uint32_t>(crc);
    b.put_string(compression_);
    b.put<uint64_t>(stored_size);
    // The records are appended after the record header without another copy.
    const uint64_t content = b.size() - at - 8 + stored_size;
    std::memcpy(b.raw().data() + at, &content, 8);
    emit(b);
    if (std::fwrite(stored, 1, stored_size, file_) != stored_size) {
      throw BagWriteError("mcap writer: writing " + path_ + " failed: " + std::strerror(errno));
    }
    offset_ += stored_size;
    ci.length = offset_ - ci.offset;
    const uint64_t index_start = offset_;
    Bytes idx;
    for (const auto& kv : index_) {
      ci.index_offsets[kv.first] = offset_ + idx.size();
      const size_t mi = idx.begin_record(fmt::kMessageIndex);
      idx.put<uint16_t>(kv.first);
      idx.put<uint32_t>(static_cast<uint32_t>(kv.second.size() * 16));
      for (const auto& e : kv.second) {
        idx.put<uint64_t>(e.first);
        idx.put<uint64_t>(e.second);
      }
      idx.finish_record(mi);
    }
    emit(idx);
    ci.index_length = offset_ - index_start;
    chunk_index_.push_back(std::move(ci));
    chunk_.clear();
    index_.clear();
    chunk_messages_ = 0;
  }

  std::string path_;
  size_t chunk_bytes_;
  std::string compression_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  std::map<uint16_t, std::pair<std::string, std::string>> schemas_;  ///< id -> (type, definition)
  std::map<uint16_t, std::pair<std::string, uint16_t>> channels_;    ///< id -> (topic, schema)
  std::set<uint16_t> announced_, schema_written_;
  std::map<uint16_t, uint32_t> sequence_;
  std::map<uint16_t, uint64_t> counts_;
  uint64_t messages_ = 0, t_first_ = 0, t_last_ = 0;
  Bytes chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  size_t chunk_messages_ = 0;
  std::vector<ChunkIndex> chunk_index_;
  std::vector<uint8_t> packed_;
  ZSTD_CCtx* zstd_ = nullptr;
};

}  // namespace

std::unique_ptr<MessageSink> open_mcap_sink(const std::string& path, McapCompression compression, size_t chunk_bytes) {
  return std::make_unique<McapSink>(path, compression, chunk_bytes);
}

}  // namespace liuw::io::detail
