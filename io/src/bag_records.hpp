// ROS bag 2.0 records: [u32 header_len][header: fields of [u32 len]["name=value"]][u32 data_len][data].
// op=0x05 chunk (data: connection 0x07 and message 0x02 records), 0x04 index data, 0x06 chunk info, 0x03 bag
// header, 0x07 connection. The field parsing shared by BagSalvage and BagIndexStream. Internal to io/.
#pragma once

#include <cstdint>
#include <cstring>
#include <istream>
#include <map>
#include <string>

namespace liuw::io::detail {

using Fields = std::map<std::string, std::string>;

constexpr uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05,
                  kOpChunkInfo = 0x06, kOpConnection = 0x07;
constexpr uint32_t kMaxHeader = 1u << 20;

/// The fields of a header of n bytes; false when malformed.
inline bool parse_fields(const uint8_t* p, size_t n, Fields& out) {
  size_t i = 0;
  while (i < n) {
    if (n - i < 4) return false;
    uint32_t len;
    std::memcpy(&len, p + i, 4);
    i += 4;
    if (len > n - i) return false;
    const std::string f(reinterpret_cast<const char*>(p + i), len);
    i += len;
    const size_t eq = f.find('=');
    if (eq == std::string::npos) return false;
    out[f.substr(0, eq)] = f.substr(eq + 1);
  }
  return true;
}

inline uint8_t op_of(const Fields& f) {
  const auto it = f.find("op");
  return it != f.end() && it->second.size() == 1 ? static_cast<uint8_t>(it->second[0]) : 0;
}

/// A little-endian binary field of exactly sizeof(T) bytes.
template <class T>
bool binary_field(const Fields& f, const char* name, T& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != sizeof(T)) return false;
  std::memcpy(&v, it->second.data(), sizeof(T));
  return true;
}

inline bool u32_of(const Fields& f, const char* name, uint32_t& v) { return binary_field(f, name, v); }

inline bool read_u32(std::istream& in, uint32_t& v) {
  char b[4];
  if (!in.read(b, 4)) return false;
  std::memcpy(&v, b, 4);
  return true;
}

}  // namespace liuw::io::detail
