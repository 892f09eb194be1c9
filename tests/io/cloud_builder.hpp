// Builds PointCloud2 byte layouts by hand for the decoder tests (independent of the decoder's code).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "liuw/io/pointcloud2.hpp"

namespace liuw::test {

enum : uint8_t { INT8 = 1, UINT8, INT16, UINT16, INT32, UINT32, FLOAT32, FLOAT64 };

inline size_t type_size(uint8_t t) {
  static const size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return t <= 8 ? sizes[t] : 0;
}

class CloudBuilder {
 public:
  CloudBuilder(std::vector<io::PointFieldView> fields, uint32_t point_step, bool big_endian = false)
      : fields_(std::move(fields)), point_step_(point_step), big_endian_(big_endian) {}

  /// Appends one point; `values` are given in the order of the fields.
  void add(const std::vector<double>& values) {
    const size_t base = bytes_.size();
    bytes_.resize(base + point_step_, 0xAB);  // padding bytes are garbage on purpose
    for (size_t i = 0; i < fields_.size() && i < values.size(); ++i) {
      put(&bytes_[base + fields_[i].offset], fields_[i].datatype, values[i]);
    }
    ++count_;
  }

  /// The view of all points as one row (height 1) or as `height` rows.
  io::PointCloud2View view(double stamp, uint32_t height = 1, uint32_t row_padding = 0) {
    io::PointCloud2View v;
    v.stamp = stamp;
    v.height = height;
    v.width = static_cast<uint32_t>(count_ / height);
    v.point_step = point_step_;
    v.is_bigendian = big_endian_;
    v.fields = fields_;
    if (row_padding > 0) {
      std::vector<uint8_t> padded;
      const size_t row = size_t{v.width} * point_step_;
      for (uint32_t r = 0; r < height; ++r) {
        padded.insert(padded.end(), bytes_.begin() + static_cast<long>(r * row),
                      bytes_.begin() + static_cast<long>((r + 1) * row));
        padded.insert(padded.end(), row_padding, 0xCD);
      }
      bytes_ = padded;
    }
    v.row_step = v.width * point_step_ + row_padding;
    v.data = bytes_.data();
    v.data_size = bytes_.size();
    return v;
  }

 private:
  template <class T>
  void store(uint8_t* p, T v) const {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian_) std::reverse(b, b + sizeof(T));
    std::memcpy(p, b, sizeof(T));
  }
  void put(uint8_t* p, uint8_t type, double v) const {
    switch (type) {
      case INT8:
        store(p, static_cast<int8_t>(v));
        break;
      case UINT8:
        store(p, static_cast<uint8_t>(v));
        break;
      case INT16:
        store(p, static_cast<int16_t>(v));
        break;
      case UINT16:
        store(p, static_cast<uint16_t>(v));
        break;
      case INT32:
        store(p, static_cast<int32_t>(v));
        break;
      case UINT32:
        store(p, static_cast<uint32_t>(v));
        break;
      case FLOAT32:
        store(p, static_cast<float>(v));
        break;
      case FLOAT64:
        store(p, v);
        break;
      default:
        break;
    }
  }
  std::vector<io::PointFieldView> fields_;
  uint32_t point_step_;
  bool big_endian_;
  std::vector<uint8_t> bytes_;
  size_t count_ = 0;
};

}  // namespace liuw::test
