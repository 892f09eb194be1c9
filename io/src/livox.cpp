// Livox CustomMsg -> LidarScan through the message's own definition (msg_schema.hpp).
#include "livox.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace liuw::io::detail {
namespace {

constexpr double kMaxSweep = 10.0;  ///< [s] as for PointCloud2: a wider spread is a corrupt time field
constexpr size_t kMinPointsForConstantCheck = 10;

double load_prim(const uint8_t* p, Prim prim, bool swap) {
  switch (prim) {
    case Prim::kBool:
    case Prim::kUint8:
      return p[0];
    case Prim::kInt8:
      return static_cast<int8_t>(p[0]);
    case Prim::kInt16:
      return load<int16_t>(p, swap);
    case Prim::kUint16:
      return load<uint16_t>(p, swap);
    case Prim::kInt32:
      return load<int32_t>(p, swap);
    case Prim::kUint32:
      return load<uint32_t>(p, swap);
    case Prim::kInt64:
      return static_cast<double>(load<int64_t>(p, swap));
    case Prim::kUint64:
      return static_cast<double>(load<uint64_t>(p, swap));
    case Prim::kFloat32:
      return load<float>(p, swap);
    case Prim::kFloat64:
      return load<double>(p, swap);
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

const char* prim_name(Prim p) {
  switch (p) {
    case Prim::kBool:
      return "bool";
    case Prim::kInt8:
      return "int8";
    case Prim::kUint8:
      return "uint8";
    case Prim::kInt16:
      return "int16";
    case Prim::kUint16:
      return "uint16";
    case Prim::kInt32:
      return "int32";
    case Prim::kUint32:
      return "uint32";
    case Prim::kInt64:
      return "int64";
    case Prim::kUint64:
      return "uint64";
    case Prim::kFloat32:
      return "float32";
    case Prim::kFloat64:
      return "float64";
    case Prim::kString:
      return "string";
    case Prim::kTime:
      return "time";
    case Prim::kDuration:
      return "duration";
    default:
      return "nested";
  }
}

bool numeric(const MsgField& f) {
  return f.array == MsgField::Array::kScalar && f.prim != Prim::kString && f.prim != Prim::kNested &&
         f.prim != Prim::kTime && f.prim != Prim::kDuration;
}

/// Seconds of an integer nanosecond time, as ros::Time::toSec() computes it.
double ns_to_sec(uint64_t ns) {
  return static_cast<double>(ns / 1000000000ull) + 1e-9 * static_cast<double>(ns % 1000000000ull);
}

}  // namespace

bool is_livox_type(const std::string& type) {
  return type == "livox_ros_driver/CustomMsg" || type == "livox_ros_driver2/CustomMsg" ||
         type == "livox_ros_driver/msg/CustomMsg" || type == "livox_ros_driver2/msg/CustomMsg";
}

std::string livox_builtin_definition(const std::string& type, Wire wire) {
  const std::string pkg = type.substr(0, type.find('/'));
  const std::string header = wire == Wire::kRos1 ? "Header header\n" : "std_msgs/Header header\n";
  return header +
         "uint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\nCustomPoint[] points\n"
         "================================================================================\n"
         "MSG: " +
         pkg +
         "/CustomPoint\n"
         "uint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\nuint8 line\n";
}

LivoxDecoder::LivoxDecoder(const std::string& type, const std::string& definition, Wire wire)
    : schema_(MsgSchema::parse(type, definition.empty() ? livox_builtin_definition(type, wire) : definition, wire)),
      wire_(wire),
      from_bag_(!definition.empty()) {
  const MsgField* points = schema_.root().field("points");
  if (!points || points->prim != Prim::kNested || points->array != MsgField::Array::kSequence) {
    throw DecodeError(type + " definition has no points[] sequence of point structs");
  }
  point_type_ = points->nested;
  const MsgType& pt = schema_.type(point_type_);
  auto index = [&](const char* name, bool required) {
    for (size_t i = 0; i < pt.fields.size(); ++i) {
      if (pt.fields[i].name != name) continue;
      if (!numeric(pt.fields[i])) throw DecodeError(type + " point field '" + name + "' is not a number");
      return static_cast<int>(i);
    }
    if (required) throw DecodeError(type + " definition: the point type " + pt.name + " has no field '" + name + "'");
    return -1;
  };
  f_offset_ = index("offset_time", true);
  f_x_ = index("x", true);
  f_y_ = index("y", true);
  f_z_ = index("z", true);
  f_reflectivity_ = index("reflectivity", false);
  f_line_ = index("line", false);
  if (!schema_.root().field("timebase")) throw DecodeError(type + " definition has no timebase field");
}

std::string LivoxDecoder::point_fields() const {
  std::string out;
  for (const MsgField& f : schema_.type(point_type_).fields) {
    out += (out.empty() ? "" : " ") + f.name + ":" + prim_name(f.prim);
  }
  return out;
}

void LivoxDecoder::decode(const uint8_t* data, size_t size, const DecodeOptions& options, LidarScan& scan,
                          LivoxFrameInfo* info) const {
  scan.points.clear();
  WireReader r = WireReader::make(wire_, data, size);
  double stamp = 0.0;
  bool have_stamp = false;
  uint64_t timebase = 0;
  LivoxFrameInfo fi;
  const MsgType& pt = schema_.type(point_type_);
  std::vector<double> offsets;  // offset_time of every kept point [ns]
  for (const MsgField& f : schema_.root().fields) {
    if (f.name == "header" && f.prim == Prim::kNested && f.array == MsgField::Array::kScalar) {
      for (const MsgField& h : schema_.type(f.nested).fields) {
        if (h.name == "stamp" && schema_.read_stamp(r, h, stamp)) {
          have_stamp = true;
        } else if (h.name != "stamp") {
          schema_.skip(r, h);
        } else {
          throw DecodeError("Livox CustomMsg header.stamp is not a time");
        }
      }
    } else if (f.name == "timebase" && f.array == MsgField::Array::kScalar &&
               (f.prim == Prim::kUint64 || f.prim == Prim::kInt64)) {
      timebase = r.read<uint64_t>("timebase");
    } else if ((f.name == "point_num" || f.name == "lidar_id") && numeric(f)) {
      double v = 0.0;
      MsgSchema::read_number(r, f, v);
      const double clamped = v >= 0.0 && v <= 4294967295.0 ? v : 0.0;  // informational only; NaN and wide types
      (f.name == "point_num" ? fi.point_num : fi.lidar_id) = static_cast<uint32_t>(clamped);
    } else if (&f == schema_.root().field("points")) {
      const size_t first_align = schema_.first_alignment(point_type_, wire_);
      const uint32_t n = r.read_count("points", schema_.min_size(point_type_));
      scan.points.reserve(n);
      offsets.reserve(n);
      const bool swap = r.swapped();
      // One point from its field values (value(i) = field i of the point type).
      auto take_point = [&](const auto& value) {
        LidarPoint p;
        p.p_L = Eigen::Vector3f(static_cast<float>(value(f_x_)), static_cast<float>(value(f_y_)),
                                static_cast<float>(value(f_z_)));
        const double off = value(f_offset_);
        if (!p.p_L.allFinite() || !std::isfinite(off)) return;
        p.intensity = f_reflectivity_ >= 0 ? static_cast<float>(value(f_reflectivity_)) : 0.0f;
        const double line = f_line_ >= 0 ? value(f_line_) : 0.0;
        p.ring = line >= 0.0 && line <= 65535.0 ? static_cast<uint16_t>(line) : uint16_t{0};
        scan.points.push_back(p);
        offsets.push_back(off);
      };
      auto at_offsets = [&](const uint8_t* e, const ElementLayout& l) {
        return [e, &l, &pt, swap](int idx) {
          const auto k = static_cast<size_t>(idx);
          return load_prim(e + l.offsets[k], pt.fields[k].prim, swap);
        };
      };
      std::vector<double> values(pt.fields.size(), 0.0);
      for (uint32_t i = 0; i < n; ++i) {
        r.align(first_align, "points");
        const size_t start = r.position() - r.origin();
        const ElementLayout l = schema_.element_layout(point_type_, wire_, start);
        if (l.constant) {
          // The same layout for every element: read the rest without walking the schema.
          r.need(uint64_t{l.stride} * (n - i - 1) + l.size, "points");
          const uint8_t* e = r.data() + r.position();
          for (uint32_t k = i; k < n; ++k, e += l.stride) take_point(at_offsets(e, l));
          r.skip(uint64_t{l.stride} * (n - i - 1), "points");
          schema_.skip_type(r, point_type_);
          break;
        }
        if (!l.offsets.empty()) {  // primitives only, but the padding differs from element to element
          const uint8_t* e = r.data() + r.position();
          schema_.skip_type(r, point_type_);  // bounds-checks the element before it is read
          take_point(at_offsets(e, l));
          continue;
        }
        // The point type holds strings, sequences or nested types: walk it field by field.
        for (size_t k = 0; k < pt.fields.size(); ++k) {
          if (!numeric(pt.fields[k]) || !MsgSchema::read_number(r, pt.fields[k], values[k]))
            schema_.skip(r, pt.fields[k]);
        }
        take_point([&values](int idx) { return values[static_cast<size_t>(idx)]; });
      }
    } else {
      schema_.skip(r, f);
    }
  }
  if (!have_stamp) throw DecodeError("Livox CustomMsg has no header.stamp");
  fi.header_stamp = stamp;
  fi.timebase = ns_to_sec(timebase);
  fi.timebase_on_header_clock = std::abs(fi.timebase - stamp) < 1.0;
  fi.points = scan.points.size();
  if (info) *info = fi;
  scan.t_start = scan.t_end = stamp;
  if (scan.points.empty()) return;

  const auto [lo, hi] = std::minmax_element(offsets.begin(), offsets.end());
  const double min_off = *lo, spread = (*hi - *lo) * 1e-9;
  if (spread > kMaxSweep) {
    scan.points.clear();
    throw DecodeError("Livox CustomMsg field 'offset_time': point times spread over " + std::to_string(spread) +
                      " s (more than 10 s): corrupt time field");
  }
  if (scan.points.size() >= kMinPointsForConstantCheck && spread == 0.0) {
    if (!options.uniform_time_if_missing) {
      scan.points.clear();
      throw DecodeError(
          "Livox CustomMsg field 'offset_time': every point has the same time (the driver does not "
          "fill it); set lidar.time_policy: uniform to assume a uniform sweep");
    }
    const double n = static_cast<double>(scan.points.size());
    for (size_t i = 0; i < scan.points.size(); ++i) {
      scan.points[i].dt = static_cast<float>(options.scan_period * static_cast<double>(i) / n);
    }
    scan.t_start = stamp;
    scan.t_end = stamp + static_cast<double>(scan.points.back().dt);
    return;
  }
  const double base =
      fi.timebase_on_header_clock ? ns_to_sec(timebase + static_cast<uint64_t>(min_off)) : stamp + 1e-9 * min_off;
  float max_dt = 0.0f;
  for (size_t i = 0; i < scan.points.size(); ++i) {
    scan.points[i].dt = static_cast<float>((offsets[i] - min_off) * 1e-9);
    max_dt = std::max(max_dt, scan.points[i].dt);
  }
  scan.t_start = base;
  scan.t_end = base + static_cast<double>(max_dt);
}

}  // namespace liuw::io::detail
