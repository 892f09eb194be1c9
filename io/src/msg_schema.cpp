// .msg text -> MsgSchema. Field lines are "type name [default]"; constants ("type NAME=value") and comments are
// skipped; arrays are "T[]", "T[N]" and ROS 2's bounded "T[<=N]" (a sequence); "string<=N" is a string.
// Nested type names resolve as ROS does: "Header" is std_msgs/Header, a bare "Foo" is in the enclosing package,
// "pkg/Foo" and ROS 2's "pkg/msg/Foo" are the same type.
#include "msg_schema.hpp"

#include <map>
#include <sstream>

namespace liuw::io::detail {
namespace {

constexpr int kMaxDepth = 32;  ///< nesting depth while walking a message (a cyclic definition stops here)

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// "pkg/msg/Type" -> "pkg/Type"; other names unchanged.
std::string canonical(const std::string& name) {
  const size_t a = name.find("/msg/");
  if (a != std::string::npos && name.find('/', a + 5) == std::string::npos)
    return name.substr(0, a) + name.substr(a + 4);
  return name;
}

std::string package_of(const std::string& type) {
  const size_t s = type.find('/');
  return s == std::string::npos ? std::string() : type.substr(0, s);
}

bool is_separator(const std::string& line) {
  const std::string t = trim(line);
  return t.size() >= 3 && t.find_first_not_of('=') == std::string::npos;
}

struct RawField {
  std::string type;  ///< base type as written (no array suffix)
  std::string name;
  MsgField::Array array = MsgField::Array::kScalar;
  uint32_t length = 0;
  int line = 0;
};

struct Section {
  std::string name;
  std::vector<RawField> fields;
};

bool primitive_of(const std::string& base, Prim& p) {
  static const std::map<std::string, Prim> prims = {
      {"bool", Prim::kBool},       {"byte", Prim::kUint8},    {"char", Prim::kUint8},    {"int8", Prim::kInt8},
      {"uint8", Prim::kUint8},     {"int16", Prim::kInt16},   {"uint16", Prim::kUint16}, {"int32", Prim::kInt32},
      {"uint32", Prim::kUint32},   {"int64", Prim::kInt64},   {"uint64", Prim::kUint64}, {"float32", Prim::kFloat32},
      {"float64", Prim::kFloat64}, {"string", Prim::kString}, {"time", Prim::kTime},     {"duration", Prim::kDuration}};
  const std::string b = base.rfind("string<=", 0) == 0 ? std::string("string") : base;
  const auto it = prims.find(b);
  if (it == prims.end()) return false;
  p = it->second;
  return true;
}

[[noreturn]] void fail_line(const std::string& section, int line_no, const std::string& why) {
  throw DecodeError("message definition of " + section + ", line " + std::to_string(line_no) + ": " + why);
}

RawField parse_field(const std::string& section, const std::string& line, int line_no) {
  std::istringstream in(line);
  std::string type, name;
  in >> type >> name;
  if (name.empty()) fail_line(section, line_no, "'" + line + "' is not \"type name\"");
  RawField f;
  f.line = line_no;
  f.name = name;
  const size_t br = type.find('[');
  if (br != std::string::npos) {
    const size_t close = type.find(']', br);
    if (close == std::string::npos || close != type.size() - 1)
      fail_line(section, line_no, "bad array type '" + type + "'");
    const std::string inside = type.substr(br + 1, close - br - 1);
    if (inside.empty() || inside.rfind("<=", 0) == 0) {
      f.array = MsgField::Array::kSequence;
    } else {
      if (inside.find_first_not_of("0123456789") != std::string::npos || inside.size() > 6) {
        fail_line(section, line_no, "bad array length in '" + type + "'");
      }
      f.array = MsgField::Array::kFixed;
      f.length = static_cast<uint32_t>(std::stoul(inside));
    }
    type = type.substr(0, br);
  }
  if (type.empty()) fail_line(section, line_no, "empty type in '" + line + "'");
  f.type = type;
  return f;
}

std::vector<Section> split_sections(const std::string& root, const std::string& text) {
  std::vector<Section> out(1);
  out[0].name = canonical(root);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool expect_name = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_separator(line)) {
      expect_name = true;
      continue;
    }
    std::string t = trim(line);
    if (expect_name) {
      if (t.empty()) continue;
      if (t.rfind("MSG:", 0) != 0)
        fail_line(out[0].name, line_no, "expected \"MSG: pkg/Type\" after a separator, got '" + t + "'");
      out.push_back({canonical(trim(t.substr(4))), {}});
      expect_name = false;
      continue;
    }
    const size_t hash = t.find('#');
    if (hash != std::string::npos) t = trim(t.substr(0, hash));
    if (t.empty()) continue;
    // A constant has '=' right after its name: "uint8 FOO=1", "string NAME = x" (a ROS 2 default value follows
    // the name after a space: "int32 x 5").
    const size_t space = t.find_first_of(" \t");
    if (space != std::string::npos) {
      const std::string rest = trim(t.substr(space));
      const size_t name_end = rest.find_first_of(" \t=");
      if (name_end != std::string::npos && trim(rest.substr(name_end)).rfind('=', 0) == 0) continue;
    }
    out.back().fields.push_back(parse_field(out.back().name, t, line_no));
  }
  return out;
}

/// Built-in definitions of the types ROS defines for every message (used when the text does not carry them).
const char* builtin_text(const std::string& name, Wire wire) {
  if (name == "std_msgs/Header") {
    return wire == Wire::kRos1 ? "uint32 seq\ntime stamp\nstring frame_id\n"
                               : "builtin_interfaces/Time stamp\nstring frame_id\n";
  }
  if (name == "builtin_interfaces/Time") return "int32 sec\nuint32 nanosec\n";
  if (name == "builtin_interfaces/Duration") return "int32 sec\nuint32 nanosec\n";
  return nullptr;
}

class Resolver {
 public:
  Resolver(std::vector<Section> sections, Wire wire, std::vector<MsgType>& out)
      : sections_(std::move(sections)), wire_(wire), out_(out) {
    for (size_t i = 0; i < sections_.size(); ++i) by_name_.emplace(sections_[i].name, i);
  }

  int resolve(const std::string& name, int depth) {
    const auto done = index_.find(name);
    if (done != index_.end()) return done->second;
    if (depth > kMaxDepth) throw DecodeError("message definition: types nested deeper than 32 at " + name);
    const Section* sec = nullptr;
    Section builtin;
    const auto it = by_name_.find(name);
    if (it != by_name_.end()) {
      sec = &sections_[it->second];
    } else if (const char* text = builtin_text(name, wire_)) {
      builtin = split_sections(name, text).front();
      sec = &builtin;
    } else {
      throw DecodeError("message definition of " + sections_[0].name + ": type " + name +
                        " is used but not defined (no \"MSG: " + name + "\" section)");
    }
    const int id = static_cast<int>(out_.size());
    index_[name] = id;
    out_.push_back({name, {}});
    const Section copy = *sec;  // `out_` may grow during recursion; keep our own copy of the fields
    std::vector<MsgField> fields;
    for (const RawField& rf : copy.fields) {
      MsgField f;
      f.name = rf.name;
      f.array = rf.array;
      f.length = rf.length;
      if (!primitive_of(rf.type, f.prim)) {
        if (rf.type == "wstring" || rf.type.rfind("wstring<=", 0) == 0) {
          fail_line(name, rf.line, "wstring is not supported");
        }
        f.prim = Prim::kNested;
        f.nested = resolve(nested_name(rf.type, name), depth + 1);
      }
      fields.push_back(f);
    }
    out_[static_cast<size_t>(id)].fields = std::move(fields);
    return id;
  }

 private:
  static std::string nested_name(const std::string& written, const std::string& enclosing) {
    if (written == "Header") return "std_msgs/Header";
    if (written.find('/') == std::string::npos) return package_of(enclosing) + "/" + written;
    return canonical(written);
  }

  std::vector<Section> sections_;
  Wire wire_;
  std::vector<MsgType>& out_;
  std::map<std::string, size_t> by_name_;
  std::map<std::string, int> index_;
};

size_t align_up(size_t v, size_t n) {
  return n <= 1 ? v : (v + n - 1) / n * n;
}

/// Alignment of one primitive element in CDR (time/duration are two 4-byte integers).
size_t prim_alignment(Prim p) {
  if (p == Prim::kTime || p == Prim::kDuration) return 4;
  return prim_size(p);
}

size_t min_element_bytes(const MsgSchema& s, const MsgField& f, int depth = 0) {
  if (f.prim == Prim::kString) return 4;
  if (f.prim != Prim::kNested) return prim_size(f.prim);
  if (depth > 4) return 1;
  size_t sum = 0;
  for (const MsgField& g : s.type(f.nested).fields) {
    if (g.array == MsgField::Array::kSequence) {
      sum += 4;
    } else {
      sum += min_element_bytes(s, g, depth + 1) * (g.array == MsgField::Array::kFixed ? g.length : 1);
    }
  }
  return std::max<size_t>(1, sum);
}

void skip_nested(const MsgSchema& s, WireReader& r, int type, int depth);

/// Skips one element of field `f` (the field itself when it is not an array).
void skip_element(const MsgSchema& s, WireReader& r, const MsgField& f, int depth);

/// Skips field `f` with all its elements.
void skip_field(const MsgSchema& s, WireReader& r, const MsgField& f, int depth) {
  if (f.array == MsgField::Array::kScalar) {
    skip_element(s, r, f, depth);
    return;
  }
  const char* name = f.name.c_str();
  const uint32_t n = f.array == MsgField::Array::kFixed ? f.length : r.read_count(name, min_element_bytes(s, f));
  const bool plain =
      f.prim != Prim::kNested && f.prim != Prim::kString && f.prim != Prim::kTime && f.prim != Prim::kDuration;
  if (plain) {
    const size_t size = prim_size(f.prim);
    if (n > 0) r.align(size, name);
    r.skip(size * n, name);
    return;
  }
  for (uint32_t i = 0; i < n; ++i) skip_element(s, r, f, depth);
}

void skip_nested(const MsgSchema& s, WireReader& r, int type, int depth) {
  if (depth > kMaxDepth) throw DecodeError("message nests deeper than 32 levels");
  for (const MsgField& f : s.type(type).fields) skip_field(s, r, f, depth);
}

void skip_element(const MsgSchema& s, WireReader& r, const MsgField& f, int depth) {
  const char* name = f.name.c_str();
  switch (f.prim) {
    case Prim::kString:
      r.skip_string(name);
      return;
    case Prim::kNested:
      skip_nested(s, r, f.nested, depth + 1);
      return;
    case Prim::kTime:
    case Prim::kDuration:
      r.read<uint32_t>(name);
      r.read<uint32_t>(name);
      return;
    default:
      r.align(prim_size(f.prim), name);
      r.skip(prim_size(f.prim), name);
  }
}

}  // namespace

size_t prim_size(Prim p) {
  switch (p) {
    case Prim::kBool:
    case Prim::kInt8:
    case Prim::kUint8:
      return 1;
    case Prim::kInt16:
    case Prim::kUint16:
      return 2;
    case Prim::kInt32:
    case Prim::kUint32:
    case Prim::kFloat32:
      return 4;
    case Prim::kInt64:
    case Prim::kUint64:
    case Prim::kFloat64:
    case Prim::kTime:
    case Prim::kDuration:
      return 8;
    default:
      return 0;
  }
}

MsgSchema MsgSchema::parse(const std::string& root_type, const std::string& text, Wire wire) {
  MsgSchema s;
  std::vector<Section> sections = split_sections(root_type, text);
  if (sections.front().fields.empty()) {
    throw DecodeError("message definition of " + sections.front().name + " has no fields");
  }
  Resolver resolver(std::move(sections), wire, s.types_);
  resolver.resolve(canonical(root_type), 0);
  return s;
}

void MsgSchema::skip(WireReader& r, const MsgField& f) const {
  skip_field(*this, r, f, 0);
}

void MsgSchema::skip_type(WireReader& r, int type) const {
  skip_nested(*this, r, type, 0);
}

size_t MsgSchema::min_size(int type_index) const {
  MsgField f;
  f.prim = Prim::kNested;
  f.nested = type_index;
  return min_element_bytes(*this, f);
}

bool MsgSchema::read_number(WireReader& r, const MsgField& f, double& out) {
  if (f.array != MsgField::Array::kScalar) return false;
  const char* n = f.name.c_str();
  switch (f.prim) {
    case Prim::kBool:
    case Prim::kUint8:
      out = r.read<uint8_t>(n);
      return true;
    case Prim::kInt8:
      out = r.read<int8_t>(n);
      return true;
    case Prim::kInt16:
      out = r.read<int16_t>(n);
      return true;
    case Prim::kUint16:
      out = r.read<uint16_t>(n);
      return true;
    case Prim::kInt32:
      out = r.read<int32_t>(n);
      return true;
    case Prim::kUint32:
      out = r.read<uint32_t>(n);
      return true;
    case Prim::kInt64:
      out = static_cast<double>(r.read<int64_t>(n));
      return true;
    case Prim::kUint64:
      out = static_cast<double>(r.read<uint64_t>(n));
      return true;
    case Prim::kFloat32:
      out = r.read<float>(n);
      return true;
    case Prim::kFloat64:
      out = r.read<double>(n);
      return true;
    default:
      return false;
  }
}

bool MsgSchema::read_stamp(WireReader& r, const MsgField& f, double& out) const {
  if (f.array != MsgField::Array::kScalar) return false;
  if (f.prim == Prim::kTime) {
    const uint32_t sec = r.read<uint32_t>(f.name.c_str());
    const uint32_t nsec = r.read<uint32_t>(f.name.c_str());
    out = static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
    return true;
  }
  if (f.prim != Prim::kNested) return false;
  const MsgType& t = type(f.nested);
  double sec = 0.0, nsec = 0.0;
  bool have_sec = false, have_nsec = false;
  for (const MsgField& g : t.fields) {
    if (g.name == "sec" || g.name == "secs") {
      have_sec = read_number(r, g, sec);
      if (!have_sec) return false;
    } else if (g.name == "nanosec" || g.name == "nsec" || g.name == "nsecs") {
      have_nsec = read_number(r, g, nsec);
      if (!have_nsec) return false;
    } else {
      skip(r, g);
    }
  }
  if (!have_sec || !have_nsec) return false;
  out = sec + 1e-9 * nsec;
  return true;
}

size_t MsgSchema::first_alignment(int type_index, Wire wire) const {
  if (wire != Wire::kCdr) return 1;
  const MsgType& t = type(type_index);
  if (t.fields.empty()) return 1;
  const MsgField& f = t.fields.front();
  if (f.array == MsgField::Array::kSequence || f.prim == Prim::kString) return 4;
  if (f.prim == Prim::kNested) return first_alignment(f.nested, wire);
  return prim_alignment(f.prim);
}

ElementLayout MsgSchema::element_layout(int type_index, Wire wire, size_t start) const {
  ElementLayout l;
  const MsgType& t = type(type_index);
  size_t pos = start, max_align = 1;
  for (const MsgField& f : t.fields) {
    if (f.prim == Prim::kNested || f.prim == Prim::kString || f.array == MsgField::Array::kSequence) return {};
    const size_t a = wire == Wire::kCdr ? prim_alignment(f.prim) : 1;
    max_align = std::max(max_align, a);
    pos = align_up(pos, a);
    l.offsets.push_back(pos - start);
    pos += prim_size(f.prim) * (f.array == MsgField::Array::kFixed ? f.length : 1);
  }
  const size_t next = align_up(pos, first_alignment(type_index, wire));
  l.size = pos - start;
  l.stride = next - start;
  l.constant = l.stride > 0 && (next % max_align) == (start % max_align);
  return l;
}

}  // namespace liuw::io::detail
