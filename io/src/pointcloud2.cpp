// PointCloud2 -> LidarScan. Field offsets and datatypes are resolved once per cloud; the per-point loop then
// reads each value with one switch on the datatype (x/y/z float32 little-endian, the common case, with memcpy).
//
// Time fields, by name (the first present in this order wins):
//   timestamp    absolute [s] (RoboSense, Hesai, Livox); values above 1e14 are taken as [ns] (livox_ros_driver2)
//   time         relative to header.stamp [s] (Velodyne)
//   t            relative to header.stamp [ns] (Ouster)
//   offset_time  relative to header.stamp [ns] (Livox)
//   time_sec + time_nsec  absolute, split into two integer fields [s] and [ns] (Luminar)
// Relative layouts: t_start = header.stamp (or earlier, if a driver stamps the sweep end and writes negative
// offsets, so that every dt >= 0). Absolute layouts: t_start = earliest point time.
// Without a time field and with uniform_time_if_missing, the sweep is assumed to start at header.stamp at the
// first point's azimuth and to turn clockwise seen from above (as Velodyne, RoboSense, Hesai and Ouster spin):
// dt = scan_period * wrap(azimuth_first - azimuth) / (2 pi), azimuth = atan2(y, x).
// A time field that is present but holds one value for every point of a cloud of 10 or more points (drivers that
// fill zeros) is an error naming the field, or with uniform_time_if_missing the uniform sweep above.
// Big-endian clouds are byte-swapped. Points with a non-finite x, y, z or time are dropped.
#include "liuw/io/pointcloud2.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "wire.hpp"

namespace liuw::io {
namespace {

constexpr double kMaxSweep = 10.0;  ///< [s] a wider spread of point times is a corrupt time field
constexpr double kMaxTime = 1e10;   ///< [s] ROS time is uint32 seconds; beyond this a stamp is corrupt

enum Datatype : uint8_t { kInt8 = 1, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

uint32_t datatype_size(uint8_t type) {
  switch (type) {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

using detail::host_big_endian;
using detail::load;

/// One value of any datatype as double: inlined into the per-point loop, where its switch on the (loop-invariant)
/// type is a well-predicted branch rather than a call per field and point.
[[gnu::always_inline]] inline double read_value(const uint8_t* p, uint8_t type, bool swap) {
  switch (type) {
    case kInt8:
      return load<int8_t>(p, false);
    case kUint8:
      return load<uint8_t>(p, false);
    case kInt16:
      return load<int16_t>(p, swap);
    case kUint16:
      return load<uint16_t>(p, swap);
    case kInt32:
      return load<int32_t>(p, swap);
    case kUint32:
      return load<uint32_t>(p, swap);
    case kFloat32:
      return load<float>(p, swap);
    default:
      return load<double>(p, swap);  // kFloat64: types were checked when the fields were resolved
  }
}

/// A field resolved once per cloud.
struct Field {
  bool present = false;
  uint32_t offset = 0;
  uint8_t type = 0;
  std::string name;
};

enum class TimeKind { kNone, kAbsoluteSeconds, kRelativeSeconds, kRelativeNanoseconds, kSplitSeconds };

constexpr size_t kMinPointsForConstantCheck = 10;

struct Layout {
  Field x, y, z, intensity, ring, time;
  Field time_nsec;  ///< kSplitSeconds: the nanoseconds field (time holds the seconds)
  TimeKind time_kind = TimeKind::kNone;
  bool swap = false;
  bool xyz_float32 = false;  ///< fast path: x, y, z float32 in host byte order
};

Field find_field(const PointCloud2View& cloud, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (const PointFieldView& f : cloud.fields) {
      if (f.name != name) continue;
      if (datatype_size(f.datatype) == 0) {
        throw DecodeError("PointCloud2 field '" + f.name + "': unknown datatype " + std::to_string(f.datatype));
      }
      if (f.count < 1) throw DecodeError("PointCloud2 field '" + f.name + "': count is 0");
      const uint64_t end = uint64_t{f.offset} + datatype_size(f.datatype);
      if (end > cloud.point_step) {
        throw DecodeError("PointCloud2 field '" + f.name + "': ends at byte " + std::to_string(end) +
                          ", beyond point_step " + std::to_string(cloud.point_step));
      }
      return {true, f.offset, f.datatype, f.name};
    }
  }
  return {};
}

Layout resolve_layout(const PointCloud2View& cloud, const DecodeOptions& options) {
  Layout l;
  l.x = find_field(cloud, {"x"});
  l.y = find_field(cloud, {"y"});
  l.z = find_field(cloud, {"z"});
  for (const Field* f : {&l.x, &l.y, &l.z}) {
    if (!f->present) throw DecodeError("PointCloud2: no x, y and z fields (need all three)");
  }
  l.intensity = find_field(cloud, {"intensity"});
  l.ring = find_field(cloud, {"ring", "line", "laser_id"});
  const struct {
    const char* name;
    TimeKind kind;
  } kTimes[] = {{"timestamp", TimeKind::kAbsoluteSeconds},
                {"time", TimeKind::kRelativeSeconds},
                {"t", TimeKind::kRelativeNanoseconds},
                {"offset_time", TimeKind::kRelativeNanoseconds}};
  for (const auto& candidate : kTimes) {
    l.time = find_field(cloud, {candidate.name});
    if (l.time.present) {
      l.time_kind = candidate.kind;
      break;
    }
  }
  if (!l.time.present) {
    const Field sec = find_field(cloud, {"time_sec"}), nsec = find_field(cloud, {"time_nsec"});
    if (sec.present && nsec.present) {
      l.time = sec;
      l.time_nsec = nsec;
      l.time_kind = TimeKind::kSplitSeconds;
    }
  }
  if (!l.time.present && !options.uniform_time_if_missing) {
    throw DecodeError(
        "PointCloud2: no per-point time field (timestamp, time, t, offset_time or time_sec + time_nsec); "
        "set lidar.time_policy: uniform to assume a uniform sweep");
  }
  l.swap = cloud.is_bigendian != host_big_endian();
  l.xyz_float32 = !l.swap && l.x.type == kFloat32 && l.y.type == kFloat32 && l.z.type == kFloat32;
  return l;
}

void check_sizes(const PointCloud2View& cloud) {
  const uint64_t row = uint64_t{cloud.width} * cloud.point_step;
  if (cloud.row_step < row) {
    throw DecodeError("PointCloud2: row_step " + std::to_string(cloud.row_step) +
                      " < width * point_step = " + std::to_string(row));
  }
  const uint64_t need = uint64_t{cloud.height} * cloud.row_step;
  if (cloud.data_size < need || (need > 0 && cloud.data == nullptr)) {
    throw DecodeError("PointCloud2: data size " + std::to_string(cloud.data_size) +
                      " < height * row_step = " + std::to_string(need));
  }
}

/// double -> float when the value is finite and representable, else false.
bool to_float(double v, float& out) {
  if (!(std::abs(v) <= static_cast<double>(std::numeric_limits<float>::max()))) return false;
  out = static_cast<float>(v);
  return true;
}

uint16_t to_ring(double v) {
  return (v >= 0.0 && v <= 65535.0) ? static_cast<uint16_t>(v) : uint16_t{0};
}

/// Reads x, y, z; false when a coordinate is not finite.
[[gnu::always_inline]] inline bool read_xyz(const uint8_t* p, const Layout& l, Eigen::Vector3f& out) {
  if (l.xyz_float32) {
    std::memcpy(&out[0], p + l.x.offset, 4);
    std::memcpy(&out[1], p + l.y.offset, 4);
    std::memcpy(&out[2], p + l.z.offset, 4);
    return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
  }
  return to_float(read_value(p + l.x.offset, l.x.type, l.swap), out[0]) &&
         to_float(read_value(p + l.y.offset, l.y.type, l.swap), out[1]) &&
         to_float(read_value(p + l.z.offset, l.z.type, l.swap), out[2]) && out.allFinite();
}

double time_scale(const Layout& l, double first_value) {
  switch (l.time_kind) {
    case TimeKind::kRelativeNanoseconds:
      return 1e-9;
    case TimeKind::kAbsoluteSeconds:
      return std::abs(first_value) > 1e14 ? 1e-9 : 1.0;
    default:
      return 1.0;
  }
}

/// Uniform-sweep time of a point (see the file comment): fraction of a clockwise turn since `azimuth0`.
float uniform_dt(const Eigen::Vector3f& p, double azimuth0, double period) {
  double turn = azimuth0 - std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
  if (turn < 0.0) turn += 2.0 * M_PI;
  return static_cast<float>(period * turn / (2.0 * M_PI));
}

/// Running state of one decode: the time reference and the range of dt seen so far.
struct DecodeState {
  bool have_ref = false;
  double t_ref = 0.0;  ///< absolute time that dt values are relative to while decoding
  double scale = 1.0;  ///< time field value -> seconds
  double azimuth0 = 0.0;
  double sec_ref = 0.0, nsec_ref = 0.0;  ///< kSplitSeconds: the first point's two fields
  float min_dt = std::numeric_limits<float>::infinity();
  float max_dt = -std::numeric_limits<float>::infinity();
};

/// A point's time relative to the sweep reference [s]; the first point sets the reference. NaN when not finite.
/// time_value(p) reads the raw time field (a typed load in the common layouts, read_value otherwise).
template <class TimeValue>
[[gnu::always_inline]] inline double point_time(const uint8_t* p, const PointCloud2View& cloud, const Layout& l,
                                                DecodeState& s, TimeValue time_value) {
  if (l.time_kind == TimeKind::kSplitSeconds) {
    const double sec = read_value(p + l.time.offset, l.time.type, l.swap);
    const double nsec = read_value(p + l.time_nsec.offset, l.time_nsec.type, l.swap);
    if (!std::isfinite(sec) || !std::isfinite(nsec)) return std::numeric_limits<double>::quiet_NaN();
    if (!s.have_ref) {
      s.sec_ref = sec, s.nsec_ref = nsec;
      s.t_ref = sec + 1e-9 * nsec;
      s.have_ref = true;
    }
    return (sec - s.sec_ref) + 1e-9 * (nsec - s.nsec_ref);  // exact integer differences, then one rounding
  }
  const double value = time_value(p + l.time.offset);
  if (!std::isfinite(value)) return value;
  if (!s.have_ref) {
    s.scale = time_scale(l, value);
    s.t_ref = l.time_kind == TimeKind::kAbsoluteSeconds ? value * s.scale : cloud.stamp;
    s.have_ref = true;
  }
  return l.time_kind == TimeKind::kAbsoluteSeconds ? value * s.scale - s.t_ref : value * s.scale;
}

/// Decodes one point; false when it is dropped (non-finite).
template <class TimeValue>
[[gnu::always_inline]] inline bool decode_point(const uint8_t* p, const PointCloud2View& cloud, const Layout& l,
                                                const DecodeOptions& options, DecodeState& s, LidarPoint& out,
                                                TimeValue time_value) {
  if (!read_xyz(p, l, out.p_L)) return false;
  if (l.time.present) {
    const bool first = !s.have_ref;
    const double t = point_time(p, cloud, l, s, time_value);
    if (!std::isfinite(t)) return false;
    if (first && !(std::abs(s.t_ref) < kMaxTime)) {
      throw DecodeError("PointCloud2 field '" + l.time.name + "': time " + std::to_string(s.t_ref) +
                        " s is out of range");
    }
    if (!(std::abs(t) <= kMaxSweep)) {
      throw DecodeError("PointCloud2 field '" + l.time.name + "': a point time lies " + std::to_string(t) +
                        " s from the sweep reference (more than " + std::to_string(kMaxSweep) +
                        " s): corrupt time field or wrong unit");
    }
    out.dt = static_cast<float>(t);
  } else {
    if (!s.have_ref) {
      s.azimuth0 = std::atan2(static_cast<double>(out.p_L.y()), static_cast<double>(out.p_L.x()));
      s.t_ref = cloud.stamp;
      s.have_ref = true;
    }
    out.dt = uniform_dt(out.p_L, s.azimuth0, options.scan_period);
  }
  out.intensity = 0.0f;
  out.ring = 0;
  if (options.intensity_and_ring) {
    if (l.intensity.present && !to_float(read_value(p + l.intensity.offset, l.intensity.type, l.swap), out.intensity)) {
      out.intensity = 0.0f;
    }
    if (l.ring.present) out.ring = to_ring(read_value(p + l.ring.offset, l.ring.type, l.swap));
  }
  s.min_dt = std::min(s.min_dt, out.dt);
  s.max_dt = std::max(s.max_dt, out.dt);
  return true;
}

}  // namespace

LidarScan decode_pointcloud2(const PointCloud2View& cloud, const DecodeOptions& options) {
  LidarScan scan;
  decode_pointcloud2(cloud, options, scan);
  return scan;
}

void decode_pointcloud2(const PointCloud2View& cloud, const DecodeOptions& options, LidarScan& scan) {
  scan.points.clear();
  scan.t_start = scan.t_end = cloud.stamp;
  if (!(std::abs(cloud.stamp) < kMaxTime)) {
    throw DecodeError("PointCloud2: header.stamp " + std::to_string(cloud.stamp) + " is not finite or out of range");
  }
  if (uint64_t{cloud.width} * cloud.height == 0) return;  // an empty sweep is valid
  const Layout layout = resolve_layout(cloud, options);
  check_sizes(cloud);
  if (options.uniform_time_if_missing && !layout.time.present &&
      !(std::isfinite(options.scan_period) && options.scan_period > 0.0)) {
    throw DecodeError("PointCloud2: uniform sweep time needs scan_period > 0");
  }

  scan.points.reserve(uint64_t{cloud.width} * cloud.height);  // bounded by data_size (check_sizes)
  DecodeState state;
  LidarPoint point;
  // One loop per time datatype of the common layouts (host byte order), so that the time field is a typed load.
  auto decode_all = [&](auto time_value) {
    for (uint32_t r = 0; r < cloud.height; ++r) {
      const uint8_t* row = cloud.data + uint64_t{r} * cloud.row_step;
      for (uint32_t c = 0; c < cloud.width; ++c) {
        if (decode_point(row + uint64_t{c} * cloud.point_step, cloud, layout, options, state, point, time_value)) {
          scan.points.push_back(point);
        }
      }
    }
  };
  try {
    const uint8_t time_type = (layout.time.present && !layout.swap) ? layout.time.type : 0;
    if (time_type == kFloat64) {
      decode_all([](const uint8_t* p) { return load<double>(p, false); });  // RoboSense, Hesai, Livox
    } else if (time_type == kFloat32) {
      decode_all([](const uint8_t* p) { return static_cast<double>(load<float>(p, false)); });  // Velodyne
    } else if (time_type == kUint32) {
      decode_all([](const uint8_t* p) { return static_cast<double>(load<uint32_t>(p, false)); });  // Ouster
    } else {
      decode_all([&layout](const uint8_t* p) { return read_value(p, layout.time.type, layout.swap); });
    }
  } catch (const DecodeError&) {
    scan.points.clear();
    throw;
  }
  if (scan.points.empty()) return;
  if (layout.time.present && scan.points.size() >= kMinPointsForConstantCheck && state.min_dt == state.max_dt) {
    const std::string name = layout.time_kind == TimeKind::kSplitSeconds
                                 ? layout.time.name + "' and '" + layout.time_nsec.name
                                 : layout.time.name;
    if (!options.uniform_time_if_missing) {
      scan.points.clear();
      throw DecodeError("PointCloud2 field '" + name +
                        "': every point has the same time (the driver does not fill "
                        "it); set lidar.time_policy: uniform to assume a uniform sweep");
    }
    if (!(std::isfinite(options.scan_period) && options.scan_period > 0.0)) {
      scan.points.clear();
      throw DecodeError("PointCloud2: uniform sweep time needs scan_period > 0");
    }
    // The uniform sweep from the header stamp, as for a cloud without a time field.
    const double azimuth0 =
        std::atan2(static_cast<double>(scan.points.front().p_L.y()), static_cast<double>(scan.points.front().p_L.x()));
    float max_dt = 0.0f;
    for (LidarPoint& p : scan.points) {
      p.dt = uniform_dt(p.p_L, azimuth0, options.scan_period);
      max_dt = std::max(max_dt, p.dt);
    }
    scan.t_start = cloud.stamp;
    scan.t_end = cloud.stamp + static_cast<double>(max_dt);
    return;
  }
  // Shift so that the earliest point has dt = 0 (absolute layouts), or keep header.stamp as t_start when no
  // relative offset is negative.
  const bool absolute = layout.time_kind == TimeKind::kAbsoluteSeconds || layout.time_kind == TimeKind::kSplitSeconds;
  const float shift = absolute ? state.min_dt : std::min(state.min_dt, 0.0f);
  if (static_cast<double>(state.max_dt - shift) > kMaxSweep) {
    scan.points.clear();
    throw DecodeError("PointCloud2 field '" + layout.time.name + "': point times spread over " +
                      std::to_string(state.max_dt - shift) + " s (more than " + std::to_string(kMaxSweep) +
                      " s): corrupt time field or wrong unit");
  }
  if (shift != 0.0f) {
    for (LidarPoint& p : scan.points) p.dt -= shift;
  }
  scan.t_start = state.t_ref + static_cast<double>(shift);
  scan.t_end = scan.t_start + static_cast<double>(state.max_dt - shift);
}

TimeFieldInfo describe_time_field(const PointCloud2View& cloud) {
  TimeFieldInfo info;
  const Layout l = resolve_layout(cloud, DecodeOptions{true, 0.1});
  if (!l.time.present) return info;
  info.present = true;
  info.name = l.time.name;
  info.datatype = datatype_name(l.time.type);
  switch (l.time_kind) {
    case TimeKind::kAbsoluteSeconds: {
      info.reference = "absolute";
      info.unit = "s";
      if (uint64_t{cloud.width} * cloud.height > 0 && cloud.data != nullptr &&
          cloud.data_size >= uint64_t{l.time.offset} + datatype_size(l.time.type)) {
        const double v = read_value(cloud.data + l.time.offset, l.time.type, l.swap);
        if (std::abs(v) > 1e14) info.unit = "ns";
      }
      break;
    }
    case TimeKind::kRelativeSeconds:
      info.reference = "relative to header.stamp";
      info.unit = "s";
      break;
    case TimeKind::kRelativeNanoseconds:
      info.reference = "relative to header.stamp";
      info.unit = "ns";
      break;
    case TimeKind::kSplitSeconds:
      info.name += " + " + l.time_nsec.name;
      info.datatype += std::string(" + ") + datatype_name(l.time_nsec.type);
      info.reference = "absolute";
      info.unit = "s + ns";
      break;
    default:
      break;
  }
  return info;
}

const char* datatype_name(uint8_t datatype) {
  static const char* names[] = {"?", "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  return datatype >= 1 && datatype <= 8 ? names[datatype] : "unknown";
}

}  // namespace liuw::io
