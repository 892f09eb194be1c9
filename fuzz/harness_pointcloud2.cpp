// Fuzz harness: bytes -> PointCloud2View -> decode_pointcloud2, then the invariants of the result.
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "harness.hpp"
#include "liuw/io/pointcloud2.hpp"

namespace liuw::fuzz {
namespace {

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }
  double f64() {
    uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= uint64_t{u8()} << (8 * i);
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  const uint8_t* rest() const { return data_ + pos_; }
  size_t rest_size() const { return pos_ < size_ ? size_ - pos_ : 0; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

const char* const kNames[] = {"x",         "y",    "z", "intensity",   "ring",         "line",
                              "timestamp", "time", "t", "offset_time", "reflectivity", ""};

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

void run_pointcloud2(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  io::PointCloud2View v;
  const uint8_t flags = in.u8();
  v.is_bigendian = flags & 1;
  v.height = in.u8() % 5;
  v.width = in.u16() % 512;
  v.point_step = in.u8();
  const uint16_t row_step = in.u16();
  v.row_step = (flags & 4) ? v.width * v.point_step + (row_step & 0xFF) : row_step;
  v.stamp = in.f64();
  const int fields = in.u8() % 12;
  for (int i = 0; i < fields; ++i) {
    io::PointFieldView f;
    f.name = kNames[in.u8() % (sizeof(kNames) / sizeof(kNames[0]))];
    f.offset = in.u8();
    f.datatype = in.u8() % 10;
    f.count = in.u8() % 3;
    v.fields.push_back(f);
  }
  v.data = in.rest();
  v.data_size = in.rest_size();
  io::DecodeOptions options;
  options.uniform_time_if_missing = flags & 2;
  options.scan_period = 0.1;
  try {
    const LidarScan scan = io::decode_pointcloud2(v, options);
    check(std::isfinite(scan.t_start) && std::isfinite(scan.t_end) && scan.t_end >= scan.t_start);
    const double span = scan.t_end - scan.t_start;
    for (const LidarPoint& p : scan.points) {
      check(p.p_L.allFinite() && std::isfinite(p.intensity));
      check(p.dt >= 0.0f && static_cast<double>(p.dt) <= span + 1e-5);
    }
  } catch (const io::DecodeError&) {
    // a clean rejection
  }
}

}  // namespace liuw::fuzz
