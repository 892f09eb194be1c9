// MCAP's binary layout (https://mcap.dev/spec): records are <opcode u8><length u64><content>; integers are
// little-endian; String = u32 length + bytes, Bytes/Map/Array = u32 (u64 for chunk records and attachment data)
// byte length + content. Shared by the MCAP reader and writer. Internal to io/.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace liuw::io::detail::mcap {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr size_t kRecordHeader = 9;                   ///< opcode + u64 length
constexpr size_t kFooterRecord = kRecordHeader + 20;  ///< summary_start u64, summary_offset_start u64, crc u32

const char* op_name(uint8_t op);

/// A bounds-checked cursor over one record's content; `ok()` turns false (and stays false) on the first read past
/// its end, so a caller checks once after reading the fields it needs.
class Cursor {
 public:
  Cursor(const uint8_t* p, uint64_t n) : p_(p), n_(n) {}
  bool ok() const { return ok_; }
  uint64_t pos() const { return i_; }
  uint64_t left() const { return ok_ ? n_ - i_ : 0; }
  const uint8_t* here() const { return p_ + i_; }

  template <class T>
  T get() {
    T v{};
    if (!ok_ || n_ - i_ < sizeof(T)) {
      ok_ = false;
      return v;
    }
    std::memcpy(&v, p_ + i_, sizeof(T));  // little-endian host (the writer and the reader check it)
    i_ += sizeof(T);
    return v;
  }
  /// u32-prefixed (or u64-prefixed with wide) bytes: pointer and size, nullptr on overrun.
  const uint8_t* bytes(uint64_t& size, bool wide = false) {
    size = wide ? get<uint64_t>() : get<uint32_t>();
    if (!ok_ || size > n_ - i_) {
      ok_ = false;
      size = 0;
      return nullptr;
    }
    const uint8_t* b = p_ + i_;
    i_ += size;
    return b;
  }
  std::string string() {
    uint64_t n = 0;
    const uint8_t* b = bytes(n);
    return b ? std::string(reinterpret_cast<const char*>(b), n) : std::string();
  }
  void skip(uint64_t n) {
    if (!ok_ || n > n_ - i_) {
      ok_ = false;
      return;
    }
    i_ += n;
  }

 private:
  const uint8_t* p_;
  uint64_t n_;
  uint64_t i_ = 0;
  bool ok_ = true;
};

}  // namespace liuw::io::detail::mcap
