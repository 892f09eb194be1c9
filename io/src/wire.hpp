// Reading and writing the two serialisations of ROS messages, field by field, without ROS:
//   ROS1: little-endian, packed (no alignment), string = uint32 length + bytes, time = uint32 sec + uint32 nsec;
//   CDR (XCDR1, what ROS 2 uses): a 4-byte encapsulation header (0x00 0x00 big-endian, 0x00 0x01 little-endian,
//   two option bytes), then every primitive aligned to its own size (8 at most) relative to the byte after the
//   header, string = uint32 length counting a terminating NUL + bytes + NUL, sequence = uint32 count + elements.
// Internal to io/. Every read is bounds-checked: a message shorter than its fields is a DecodeError naming the
// field, the byte offset and the length.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "liuw/io/pointcloud2.hpp"  // DecodeError

namespace liuw::io::detail {

enum class Wire : uint8_t { kRos1, kCdr };

inline bool host_big_endian() {
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

/// A T at p, its bytes reversed when `swap`.
template <class T>
T load(const uint8_t* p, bool swap) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

class WireReader {
 public:
  /// ROS1 serialisation of one message (the bytes after the record's length prefix).
  static WireReader ros1(const uint8_t* data, size_t size) { return WireReader(Wire::kRos1, data, size, 0, false); }
  /// A CDR message including its encapsulation header; plain CDR only (parameter lists and XCDR2 are refused).
  static WireReader cdr(const uint8_t* data, size_t size) {
    if (size < 4) throw DecodeError("CDR message of " + std::to_string(size) + " bytes has no encapsulation header");
    if (data[0] != 0 || data[1] > 1) {
      throw DecodeError("CDR encapsulation 0x" + hex2(data[0]) + hex2(data[1]) +
                        " is not plain CDR (0x0000 big-endian or 0x0001 little-endian); XCDR2 and parameter lists "
                        "are not supported");
    }
    const bool big = data[1] == 0;
    return WireReader(Wire::kCdr, data, size, 4, big != host_big_endian());
  }
  static WireReader make(Wire wire, const uint8_t* data, size_t size) {
    return wire == Wire::kCdr ? cdr(data, size) : ros1(data, size);
  }

  Wire wire() const { return wire_; }
  bool swapped() const { return swap_; }
  size_t position() const { return pos_; }  ///< from the start of the buffer (including the CDR header)
  size_t size() const { return size_; }
  size_t remaining() const { return size_ - pos_; }
  const uint8_t* data() const { return data_; }
  /// Offset that CDR alignment is relative to.
  size_t origin() const { return origin_; }

  /// CDR: advances to a multiple of n (relative to the origin); ROS1: nothing.
  void align(size_t n, const char* field) {
    if (wire_ != Wire::kCdr || n <= 1) return;
    const size_t rel = pos_ - origin_;
    const size_t pad = (n - rel % n) % n;
    need(pad, field);
    pos_ += pad;
  }

  template <class T>
  T read(const char* field) {
    static_assert(std::is_arithmetic<T>::value, "primitive");
    align(sizeof(T), field);
    need(sizeof(T), field);
    const T v = load<T>(data_ + pos_, swap_);
    pos_ += sizeof(T);
    return v;
  }
  bool read_bool(const char* field) { return read<uint8_t>(field) != 0; }

  /// A string; CDR's terminating NUL is not part of the result.
  std::string read_string(const char* field) {
    const uint32_t n = read<uint32_t>(field);
    need(n, field);
    const char* p = reinterpret_cast<const char*>(data_ + pos_);
    pos_ += n;
    size_t len = n;
    if (wire_ == Wire::kCdr && len > 0 && p[len - 1] == '\0') --len;
    return std::string(p, len);
  }
  void skip_string(const char* field) {
    const uint32_t n = read<uint32_t>(field);
    need(n, field);
    pos_ += n;
  }

  /// The element count of a sequence (or dynamic array) whose elements take at least `min_element_bytes` each;
  /// a count that cannot fit in the rest of the message is a DecodeError (before anything is allocated).
  uint32_t read_count(const char* field, size_t min_element_bytes) {
    const uint32_t n = read<uint32_t>(field);
    if (min_element_bytes > 0 && uint64_t{n} * min_element_bytes > remaining()) {
      throw DecodeError("message field '" + std::string(field) + "': " + std::to_string(n) + " elements of at least " +
                        std::to_string(min_element_bytes) + " bytes do not fit in the " + std::to_string(remaining()) +
                        " bytes left (byte " + std::to_string(pos_) + " of " + std::to_string(size_) + ")");
    }
    return n;
  }

  /// n raw bytes (no alignment, no byte swap).
  const uint8_t* take(size_t n, const char* field) {
    need(n, field);
    const uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  void skip(size_t n, const char* field) { take(n, field); }

  /// ROS1 `time` / ROS 2 builtin_interfaces/Time, as ros::Time::toSec() computes it.
  double read_time(const char* field) {
    if (wire_ == Wire::kCdr) {
      const int32_t sec = read<int32_t>(field);
      const uint32_t nsec = read<uint32_t>(field);
      return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
    }
    const uint32_t sec = read<uint32_t>(field);
    const uint32_t nsec = read<uint32_t>(field);
    return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
  }

  /// std_msgs/Header: ROS1 has seq before the stamp, ROS 2 has not. Returns the stamp; frame_id if asked.
  double read_header(std::string* frame_id = nullptr) {
    if (wire_ == Wire::kRos1) read<uint32_t>("header.seq");
    const double t = read_time("header.stamp");
    if (frame_id) {
      *frame_id = read_string("header.frame_id");
    } else {
      skip_string("header.frame_id");
    }
    return t;
  }

  void need(size_t n, const char* field) const {
    if (n > size_ - pos_) {
      throw DecodeError("message ends at byte " + std::to_string(size_) + " while reading '" + field + "' at byte " +
                        std::to_string(pos_) + " (needs " + std::to_string(n) + " bytes, " +
                        std::to_string(size_ - pos_) + " left)");
    }
  }

 private:
  WireReader(Wire wire, const uint8_t* data, size_t size, size_t origin, bool swap)
      : wire_(wire), data_(data), size_(size), pos_(origin), origin_(origin), swap_(swap) {}
  static std::string hex2(uint8_t v) {
    const char* d = "0123456789abcdef";
    return {d[v >> 4], d[v & 15]};
  }

  Wire wire_;
  const uint8_t* data_;
  size_t size_;
  size_t pos_;
  size_t origin_;
  bool swap_;
};

/// The writing side, little-endian (the host order; a big-endian host is refused).
class WireWriter {
 public:
  explicit WireWriter(Wire wire) : wire_(wire) {
    if (host_big_endian()) throw DecodeError("writing ROS messages needs a little-endian host");
    reset();
  }
  /// Starts a new message (CDR: writes the little-endian encapsulation header 0x00 0x01 0x00 0x00).
  void reset() {
    buf_.clear();
    if (wire_ == Wire::kCdr) buf_ = {0x00, 0x01, 0x00, 0x00};
    origin_ = buf_.size();
  }
  void align(size_t n) {
    if (wire_ != Wire::kCdr || n <= 1) return;
    while ((buf_.size() - origin_) % n != 0) buf_.push_back(0);
  }
  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic<T>::value, "primitive");
    align(sizeof(T));
    const size_t at = buf_.size();
    buf_.resize(at + sizeof(T));
    std::memcpy(buf_.data() + at, &v, sizeof(T));
  }
  void put_string(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size() + (wire_ == Wire::kCdr ? 1 : 0)));
    buf_.insert(buf_.end(), s.begin(), s.end());
    if (wire_ == Wire::kCdr) buf_.push_back(0);
  }
  void put_bytes(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    buf_.insert(buf_.end(), b, b + n);
  }
  /// Reserves n raw bytes and returns where they start (valid until the next write).
  uint8_t* grow(size_t n) {
    const size_t at = buf_.size();
    buf_.resize(at + n);
    return buf_.data() + at;
  }
  /// A time given in nanoseconds: ROS1 uint32 sec + nsec, ROS 2 int32 sec + uint32 nanosec.
  void put_time_ns(uint64_t ns) {
    if (wire_ == Wire::kCdr) {
      put<int32_t>(static_cast<int32_t>(ns / 1000000000ull));
    } else {
      put<uint32_t>(static_cast<uint32_t>(ns / 1000000000ull));
    }
    put<uint32_t>(static_cast<uint32_t>(ns % 1000000000ull));
  }
  void put_header(uint32_t seq, uint64_t stamp_ns, const std::string& frame_id) {
    if (wire_ == Wire::kRos1) put<uint32_t>(seq);
    put_time_ns(stamp_ns);
    put_string(frame_id);
  }
  Wire wire() const { return wire_; }
  const std::vector<uint8_t>& bytes() const { return buf_; }
  size_t size() const { return buf_.size(); }

 private:
  Wire wire_;
  std::vector<uint8_t> buf_;
  size_t origin_ = 0;
};

}  // namespace liuw::io::detail
