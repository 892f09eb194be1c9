// Builds MCAP files record by record for the reader tests, from the specification (https://mcap.dev/spec), not
// from liuw's writer: every edge case the conformance files would cover (no summary, no chunk index, padding,
// attachments and metadata between chunks, overlapping chunks, cut files, unknown compression, bad CRC).
#pragma once

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace liuw::test {

class Bytes {
 public:
  template <class T>
  Bytes& put(T v) {
    const size_t at = b.size();
    b.resize(at + sizeof(T));
    std::memcpy(b.data() + at, &v, sizeof(T));
    return *this;
  }
  Bytes& str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Bytes& raw(const std::vector<uint8_t>& v) {
    b.insert(b.end(), v.begin(), v.end());
    return *this;
  }
  std::vector<uint8_t> b;
};

class McapBuilder {
 public:
  static constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

  McapBuilder() {
    out_.b.assign(kMagic, kMagic + 8);
    header();
  }

  /// Appends <op><u64 length><content + padding bytes> to `to` and returns the record's offset in it.
  static uint64_t record(Bytes& to, uint8_t op, const Bytes& content, size_t padding = 0) {
    const uint64_t at = to.b.size();
    to.put<uint8_t>(op).put<uint64_t>(content.b.size() + padding).raw(content.b);
    to.b.insert(to.b.end(), padding, 0xEE);
    return at;
  }

  void header() { record(out_, 0x01, Bytes().str("ros2").str("liuw-test")); }
  static Bytes schema(uint16_t id, const std::string& name, const std::string& encoding, const std::string& data) {
    Bytes c;
    c.put<uint16_t>(id).str(name).str(encoding).str(data);
    return c;
  }
  static Bytes channel(uint16_t id, uint16_t schema, const std::string& topic, const std::string& encoding) {
    Bytes c;
    c.put<uint16_t>(id).put<uint16_t>(schema).str(topic).str(encoding).put<uint32_t>(0);  // empty metadata map
    return c;
  }
  static Bytes message(uint16_t channel, uint64_t log_time, const std::vector<uint8_t>& data) {
    Bytes c;
    c.put<uint16_t>(channel).put<uint32_t>(0).put<uint64_t>(log_time).put<uint64_t>(log_time).raw(data);
    return c;
  }

  /// A data-section record (schema, channel, message, attachment, metadata, ...).
  uint64_t add(uint8_t op, const Bytes& content, size_t padding = 0) { return record(out_, op, content, padding); }

  /// A chunk of `records` (already serialised records) compressed with `compression` ("", "zstd", "lz4" or any
  /// other name, stored raw); `crc_delta` corrupts the CRC; `padding` adds unknown bytes after the records field.
  uint64_t chunk(const Bytes& records, uint64_t start, uint64_t end, const std::string& compression,
                 uint32_t crc_delta = 0, size_t padding = 0) {
    std::vector<uint8_t> stored = records.b;
    if (compression == "zstd") {
      stored.resize(ZSTD_compressBound(records.b.size()));
      stored.resize(ZSTD_compress(stored.data(), stored.size(), records.b.data(), records.b.size(), 3));
    } else if (compression == "lz4") {
      stored.resize(LZ4F_compressFrameBound(records.b.size(), nullptr));
      stored.resize(LZ4F_compressFrame(stored.data(), stored.size(), records.b.data(), records.b.size(), nullptr));
    }
    const uint32_t crc =
        static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), records.b.data(), static_cast<uInt>(records.b.size()))) +
        crc_delta;
    Bytes c;
    c.put<uint64_t>(start).put<uint64_t>(end).put<uint64_t>(records.b.size()).put<uint32_t>(crc).str(compression);
    c.put<uint64_t>(stored.size()).raw(stored);
    const uint64_t at = add(0x06, c, padding);
    chunks_.push_back({at, out_.b.size() - at, start, end, compression, stored.size(), records.b.size()});
    return at;
  }

  void data_end() { add(0x0F, Bytes().put<uint32_t>(0)); }

  /// The summary: `schemas_and_channels` (records), optionally statistics with `counts` and the chunk index.
  void summary(const Bytes& schemas_and_channels, const std::map<uint16_t, uint64_t>* counts, bool chunk_index,
               uint64_t t0, uint64_t t1) {
    summary_start_ = out_.b.size();
    out_.raw(schemas_and_channels.b);
    if (counts) {
      Bytes s;
      uint64_t total = 0;
      for (const auto& kv : *counts) total += kv.second;
      s.put<uint64_t>(total).put<uint16_t>(1).put<uint32_t>(static_cast<uint32_t>(counts->size()));
      s.put<uint32_t>(0).put<uint32_t>(0).put<uint32_t>(static_cast<uint32_t>(chunks_.size()));
      s.put<uint64_t>(t0).put<uint64_t>(t1).put<uint32_t>(static_cast<uint32_t>(counts->size() * 10));
      for (const auto& kv : *counts) s.put<uint16_t>(kv.first).put<uint64_t>(kv.second);
      add(0x0B, s);
    }
    if (chunk_index) {
      for (const Chunk& c : chunks_) {
        Bytes ci;
        ci.put<uint64_t>(c.start).put<uint64_t>(c.end).put<uint64_t>(c.offset).put<uint64_t>(c.length);
        ci.put<uint32_t>(0)
            .put<uint64_t>(0)
            .str(c.compression)
            .put<uint64_t>(c.compressed)
            .put<uint64_t>(c.uncompressed);
        add(0x08, ci);
      }
    }
  }

  /// Footer and trailing magic.
  std::vector<uint8_t> finish() {
    Bytes f;
    f.put<uint64_t>(summary_start_).put<uint64_t>(0).put<uint32_t>(0);
    add(0x02, f);
    out_.b.insert(out_.b.end(), kMagic, kMagic + 8);
    return out_.b;
  }

  static void save(const std::vector<uint8_t>& bytes, const std::string& path) {
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }

 private:
  struct Chunk {
    uint64_t offset, length, start, end;
    std::string compression;
    uint64_t compressed, uncompressed;
  };
  Bytes out_;
  std::vector<Chunk> chunks_;
  uint64_t summary_start_ = 0;
};

}  // namespace liuw::test
