// ROS message definitions (.msg text, as a ROS1 bag's connection header, an MCAP `ros1msg` / `ros2msg` schema or
// a rosbag2 `message_definitions` row carries it) parsed into types that can walk a serialised message: the root
// type's fields first, then one section per nested type after a line of '=' and "MSG: pkg/Type".
// Internal to io/ (used for the Livox CustomMsg, whose layout is taken from the bag's own definition).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wire.hpp"

namespace liuw::io::detail {

enum class Prim : uint8_t {
  kBool,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,    ///< string, bounded string<=N
  kTime,      ///< ROS1 time: uint32 sec, uint32 nsec
  kDuration,  ///< ROS1 duration: int32 sec, int32 nsec
  kNested,    ///< another message type
};

/// Bytes of one primitive (0 for string and nested; 8 for time and duration).
size_t prim_size(Prim p);

struct MsgField {
  std::string name;
  Prim prim = Prim::kUint8;
  int nested = -1;  ///< index into MsgSchema::types() for kNested
  enum class Array : uint8_t { kScalar, kFixed, kSequence } array = Array::kScalar;
  uint32_t length = 0;  ///< element count of a fixed array
};

struct MsgType {
  std::string name;  ///< "pkg/Type" (ROS 2's "/msg/" removed)
  std::vector<MsgField> fields;
  const MsgField* field(const std::string& field_name) const {
    for (const MsgField& f : fields) {
      if (f.name == field_name) return &f;
    }
    return nullptr;
  }
};

/// Offsets of the primitive fields of one element of a sequence of fixed-size structs.
struct ElementLayout {
  bool constant = false;        ///< every element has the same layout and `stride`
  size_t stride = 0;            ///< from one element's start to the next one's
  size_t size = 0;              ///< bytes of one element without trailing padding
  std::vector<size_t> offsets;  ///< per field of the element type, from the element start
};

class MsgSchema {
 public:
  /// Parses `text` for `root_type` (e.g. "livox_ros_driver/CustomMsg" or "livox_ros_driver2/msg/CustomMsg").
  /// Types that the text does not define but ROS does (std_msgs/Header, builtin_interfaces/Time and Duration)
  /// are built in for `wire`'s ROS version. Throws DecodeError naming the line of an unparsable field or the
  /// missing type.
  static MsgSchema parse(const std::string& root_type, const std::string& text, Wire wire);

  const MsgType& root() const { return types_.front(); }
  const MsgType& type(int i) const { return types_[static_cast<size_t>(i)]; }
  const std::vector<MsgType>& types() const { return types_; }

  /// Skips one field (all its elements) in `r`.
  void skip(WireReader& r, const MsgField& f) const;
  void skip_type(WireReader& r, int type) const;
  /// Reads a scalar integer or float field as double (false when the field is of another kind).
  static bool read_number(WireReader& r, const MsgField& f, double& out);
  /// Reads a ROS1 `time` field or a nested builtin_interfaces/Time-like type {sec, nanosec|nsec} as seconds.
  bool read_stamp(WireReader& r, const MsgField& f, double& out) const;

  /// Layout of a sequence element of `type` starting at reader position `start` (alignment depends on it in CDR);
  /// `constant` is false when the type holds strings, sequences or nested types.
  ElementLayout element_layout(int type, Wire wire, size_t start_from_origin) const;
  /// The fewest bytes an element of `type` can take (no padding; strings and sequences empty), at least 1.
  size_t min_size(int type) const;
  /// The alignment of the first primitive of `type` (1 for ROS1).
  size_t first_alignment(int type, Wire wire) const;

 private:
  std::vector<MsgType> types_;
};

}  // namespace liuw::io::detail
