#include "liuw/io/yaml_fields.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <utility>

namespace liuw::io {
namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

}  // namespace

std::string Spec::check(double v) const {
  if (!std::isfinite(v)) return "must be a finite number";
  const bool below = lo_open ? !(v > lo) : !(v >= lo);
  const bool above = hi_open ? !(v < hi) : !(v <= hi);
  if (below || above) return "must be " + describe() + ", got " + fmt(v);
  return "";
}

std::string Spec::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + fmt(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + fmt(hi);
  return "";
}

Spec any(const char* unit) {
  Spec s;
  s.unit = unit;
  return s;
}
Spec positive(const char* unit) { return in_range(0.0, std::numeric_limits<double>::infinity(), true, false, unit); }
Spec non_negative(const char* unit) { return at_least(0.0, unit); }
Spec at_least(double lo, const char* unit) {
  return in_range(lo, std::numeric_limits<double>::infinity(), false, false, unit);
}
Spec in_range(double lo, double hi, bool lo_open, bool hi_open, const char* unit) {
  Spec s;
  s.unit = unit;
  s.lo = lo;
  s.hi = hi;
  s.lo_open = lo_open;
  s.hi_open = hi_open;
  return s;
}
Spec required(Spec s) {
  s.required = true;
  return s;
}
Spec non_empty() {
  Spec s;
  s.non_empty = true;
  return s;
}

std::string format_number(double v) {
  char buf[64];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  // A bare integer such as "1" would read back fine, but "1.0" documents that the key is a real number.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void config_fail(const std::string& source, int line, const std::string& key, const std::string& why) {
  std::string where = source;
  if (line > 0) where += ":" + std::to_string(line);
  throw ConfigError(where + ": " + (key.empty() ? std::string() : key + ": ") + why);
}

/// One YAML mapping being read; `path` is its full key path ("" for the document root). It records the line of
/// every key it reads and, at the end, rejects every key it was not asked for (a typo must not keep a default).
class Section {
 public:
  Section(const YAML::Node& node, std::string path, const std::string& source, KeyLines& lines)
      : path_(std::move(path)), source_(source), lines_(lines), line_(line_of(node)) {
    if (!node || node.IsNull()) return;
    if (!node.IsMap()) fail(line_, path_, "expected a mapping of keys");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(line_of(kv.first), path_, "keys must be plain names");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail(line_of(kv.first), full(key), "duplicate key");
      entries_.push_back({key, kv.second, line_of(kv.first), false});
    }
  }

  std::string full(const std::string& key) const {
    if (key.empty()) return path_;
    return path_.empty() ? key : path_ + "." + key;
  }
  int line() const { return line_; }

  /// The value node of `key` (an undefined node when absent); marks the key as known.
  YAML::Node child(const char* key) {
    known_.push_back(key);
    for (auto& e : entries_) {
      if (e.key == key) {
        e.used = true;
        lines_[full(key)] = e.line;
        return e.value;
      }
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }
  bool has(const char* key) const {
    for (const auto& e : entries_)
      if (e.key == key) return true;
    return false;
  }
  int line_of_key(const std::string& key) const {
    for (const auto& e : entries_)
      if (e.key == key) return e.line;
    return line_;
  }

  /// Rejects every key that was not asked for.
  void finish() const {
    for (const auto& e : entries_) {
      if (e.used) continue;
      std::string known;
      for (const auto& k : known_) known += (known.empty() ? "" : ", ") + k;
      fail(e.line, full(e.key), "unknown key (known keys here: " + known + ")");
    }
  }

  [[noreturn]] void fail(int line, const std::string& key, const std::string& why) const {
    config_fail(source_, line, key, why);
  }

  template <class T>
  T as_scalar(const YAML::Node& n, const std::string& key, const char* what) const {
    if (!n.IsScalar()) fail(line_of(n), key, std::string("expected ") + what);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(line_of(n), key, std::string("expected ") + what + ", got '" + n.Scalar() + "'");
    }
  }
  double as_number(const YAML::Node& n, const std::string& key, const Spec& spec) const {
    const double v = as_scalar<double>(n, key, "a number");
    if (!std::isfinite(v)) fail(line_of(n), key, "must be a finite number, got '" + n.Scalar() + "'");
    const std::string why = spec.check(v);
    if (!why.empty()) fail(line_of(n), key, why);
    return v;
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, size_t count, const Spec& spec) const {
    if (!n.IsSequence() || (count > 0 && n.size() != count)) {
      fail(line_of(n), key,
           count > 0 ? "expected a list of " + std::to_string(count) + " numbers" : "expected a list of numbers");
    }
    std::vector<double> v;
    for (size_t i = 0; i < n.size(); ++i) v.push_back(as_number(n[i], key + "[" + std::to_string(i) + "]", spec));
    return v;
  }

 private:
  struct Entry {
    std::string key;
    YAML::Node value;
    int line;
    bool used;
  };
  std::string path_;
  const std::string& source_;
  KeyLines& lines_;
  int line_;
  std::vector<Entry> entries_;
  std::vector<std::string> known_;
};

struct YamlReader::Impl {
  std::string source;
  KeyLines lines;
  YAML::Node root;
  std::vector<std::unique_ptr<Section>> stack;  // the mappings being read, innermost last
  std::vector<std::pair<YAML::Node, std::string>> lists;  // the lists being read (node, key path)
  Section& top() { return *stack.back(); }
  const Section& top() const { return *stack.back(); }
};

YamlReader::YamlReader(const std::string& text, std::string source) : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source);
  try {
    impl_->root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    config_fail(impl_->source, e.mark.is_null() ? 0 : e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    config_fail(impl_->source, 0, "", std::string("YAML error: ") + e.what());
  }
  impl_->stack.push_back(std::make_unique<Section>(impl_->root, "", impl_->source, impl_->lines));
}

YamlReader::~YamlReader() = default;

bool YamlReader::enter(const char* key) {
  Section& s = impl_->top();
  const YAML::Node n = s.child(key);
  if (!n || n.IsNull()) return false;
  impl_->stack.push_back(std::make_unique<Section>(n, s.full(key), impl_->source, impl_->lines));
  return true;
}

void YamlReader::leave() {
  impl_->top().finish();
  impl_->stack.pop_back();
}

long YamlReader::enter_list(const char* key) {
  Section& s = impl_->top();
  const YAML::Node n = s.child(key);
  if (!n) return -1;
  if (!n.IsSequence()) s.fail(line_of(n), s.full(key), "expected a list");
  impl_->lists.emplace_back(n, s.full(key));
  return static_cast<long>(n.size());
}

void YamlReader::enter_item(long i) {
  const auto& [node, path] = impl_->lists.back();
  const YAML::Node item = node[static_cast<size_t>(i)];
  const std::string key = path + "[" + std::to_string(i) + "]";
  impl_->lines[key] = line_of(item);
  if (!item.IsMap()) impl_->top().fail(line_of(item), key, "expected a mapping of keys");
  impl_->stack.push_back(std::make_unique<Section>(item, key, impl_->source, impl_->lines));
}

void YamlReader::leave_list() { impl_->lists.pop_back(); }

void YamlReader::finish() {
  if (impl_->stack.size() == 1) impl_->top().finish();
}

bool YamlReader::has(const char* key) const { return impl_->top().has(key); }

void YamlReader::fail_key(const std::string& key, const std::string& why) const {
  const Section& s = impl_->top();
  s.fail(key.empty() ? s.line() : s.line_of_key(key), s.full(key), why);
}

const KeyLines& YamlReader::lines() const { return impl_->lines; }
const std::string& YamlReader::source() const { return impl_->source; }

namespace {

/// The value node of a key, or fails when a required key is absent.
YAML::Node value_of(Section& s, const char* key, const Spec& spec) {
  const YAML::Node n = s.child(key);
  if (!n && spec.required) s.fail(s.line(), s.full(key), "missing");
  return n;
}

}  // namespace

void YamlReader::number(const char* key, double& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  if (const YAML::Node n = value_of(s, key, spec)) v = s.as_number(n, s.full(key), spec);
}

void YamlReader::number(const char* key, std::optional<double>& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  if (const YAML::Node n = value_of(s, key, spec)) v = s.as_number(n, s.full(key), spec);
}

void YamlReader::integer(const char* key, int& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  const YAML::Node n = value_of(s, key, spec);
  if (!n) return;
  v = s.as_scalar<int>(n, s.full(key), "an integer");
  const std::string why = spec.check(v);
  if (!why.empty()) s.fail(line_of(n), s.full(key), why);
}

void YamlReader::integer(const char* key, uint64_t& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  const YAML::Node n = value_of(s, key, spec);
  if (!n) return;
  v = s.as_scalar<uint64_t>(n, s.full(key), "a non-negative integer");
}

void YamlReader::flag(const char* key, bool& v, const char*) {
  Section& s = impl_->top();
  if (const YAML::Node n = s.child(key)) v = s.as_scalar<bool>(n, s.full(key), "true or false");
}

bool YamlReader::read_text(const char* key, std::string& out) {
  Section& s = impl_->top();
  const YAML::Node n = s.child(key);
  if (!n) return false;
  out = s.as_scalar<std::string>(n, s.full(key), "a string");
  return true;
}

void YamlReader::text(const char* key, std::string& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  const YAML::Node n = value_of(s, key, spec);
  if (!n) return;
  v = s.as_scalar<std::string>(n, s.full(key), "a string");
  if (spec.non_empty && v.empty()) s.fail(line_of(n), s.full(key), "must not be empty");
}

void YamlReader::vec3(const char* key, Eigen::Vector3d& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  const YAML::Node n = value_of(s, key, spec);
  if (!n) return;
  const std::vector<double> x = s.numbers(n, s.full(key), 3, spec);
  v = Eigen::Vector3d(x[0], x[1], x[2]);
}

void YamlReader::vec3(const char* key, std::optional<Eigen::Vector3d>& v, const Spec& spec, const char* doc) {
  if (!impl_->top().has(key)) {
    impl_->top().child(key);  // known, absent
    return;
  }
  Eigen::Vector3d x;
  vec3(key, x, spec, doc);
  v = x;
}

void YamlReader::numbers(const char* key, std::vector<double>& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  if (const YAML::Node n = value_of(s, key, spec)) v = s.numbers(n, s.full(key), 0, spec);
}

void YamlReader::integers(const char* key, std::vector<int>& v, const Spec& spec, const char*) {
  Section& s = impl_->top();
  const YAML::Node n = value_of(s, key, spec);
  if (!n) return;
  if (!n.IsSequence()) s.fail(line_of(n), s.full(key), "expected a list of integers");
  v.clear();
  for (size_t i = 0; i < n.size(); ++i) v.push_back(s.as_scalar<int>(n[i], s.full(key) + "[" + std::to_string(i) + "]", "an integer"));
}

void YamlReader::rotation(Eigen::Quaterniond& q, const char*) {
  Section& s = impl_->top();
  const YAML::Node rpy = s.child("rpy_deg"), quat = s.child("quaternion_xyzw");
  if (rpy && quat) s.fail(line_of(quat), s.full("quaternion_xyzw"), "give either rpy_deg or quaternion_xyzw, not both");
  if (rpy) {
    const std::vector<double> v = s.numbers(rpy, s.full("rpy_deg"), 3, any());
    const Eigen::Vector3d r = Eigen::Vector3d(v[0], v[1], v[2]) * (M_PI / 180.0);
    q = Eigen::Quaterniond(Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()));
  }
  if (quat) {
    const std::vector<double> v = s.numbers(quat, s.full("quaternion_xyzw"), 4, any());
    Eigen::Quaterniond qq(v[3], v[0], v[1], v[2]);
    const double norm = qq.norm();
    if (std::abs(norm - 1.0) > 1e-2) {
      s.fail(line_of(quat), s.full("quaternion_xyzw"), "not a unit quaternion (norm " + std::to_string(norm) + ")");
    }
    if (std::abs(norm - 1.0) > 1e-12) qq.normalize();  // keeps exact round trips of unit input
    q = qq;
  }
}

}  // namespace liuw::io
