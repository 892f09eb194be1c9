// The YAML machinery shared by the configuration (io/src/config_table.hpp) and the simulator's scenarios: a
// struct is described once as a list of fields (key, member, unit and range, doc) in a visit function, and
// visitors read, write, check or document it. `YamlReader` is the reading visitor: it rejects unknown and duplicate
// keys, wrong types and values out of range, each as a ConfigError "<file>:<line>: <key.path>: <why>".
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace liuw::io {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A field's unit and rules: the allowed interval of a number (each element of a vector), and for keys of list
/// items or strings whether they must be given / non-empty.
struct Spec {
  const char* unit = "";
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool required = false;   ///< the key must be present (keys of list items)
  bool non_empty = false;  ///< strings: must not be empty
  /// "" when v satisfies the rule (numbers must also be finite), else why not: "must be > 0, got -1".
  std::string check(double v) const;
  /// The rule in words: "> 0", ">= 1", "in (0, 1]", "" when any finite number is allowed.
  std::string describe() const;
};
Spec any(const char* unit = "");
Spec positive(const char* unit = "");
Spec non_negative(const char* unit = "");
Spec at_least(double lo, const char* unit = "");
Spec in_range(double lo, double hi, bool lo_open, bool hi_open, const char* unit = "");
Spec required(Spec s);
Spec non_empty();

/// One value of an enum and its YAML name.
template <class E>
struct Choice {
  E value;
  const char* name;
};

template <class E>
using Choices = std::vector<Choice<E>>;

/// "a, b, c" of the names.
template <class E>
std::string choice_names(const Choices<E>& choices, const char* quote = "\"") {
  std::string s;
  for (const auto& c : choices) s += (s.empty() ? "" : ", ") + std::string(quote) + c.name + quote;
  return s;
}
template <class E>
const char* choice_name(const E& v, const Choices<E>& choices) {
  for (const auto& c : choices)
    if (c.value == v) return c.name;
  return "?";
}

/// The fewest digits that read back to the same double ("0.1", "1e-07", "9.81"; integers get ".0").
std::string format_number(double v);

/// Full key path ("uwb.anchors[2].position") -> 1-based line in the source.
using KeyLines = std::map<std::string, int>;

/// Throws ConfigError "<source>:<line>: <key>: <why>" (the line is omitted when unknown, i.e. <= 0).
[[noreturn]] void config_fail(const std::string& source, int line, const std::string& key, const std::string& why);

/// Reads a YAML document through visit functions. Absent keys keep the value the struct already has.
class YamlReader {
 public:
  /// Parses `text` (a syntax error is a ConfigError with its line); `source` names the file in errors.
  YamlReader(const std::string& text, std::string source);
  ~YamlReader();
  YamlReader(const YamlReader&) = delete;
  YamlReader& operator=(const YamlReader&) = delete;

  template <class F>
  void section(const char* key, const char* /*doc*/, F&& body) {
    if (enter(key)) {
      body();
      leave();
    }
  }
  void number(const char* key, double& v, const Spec& spec, const char* doc);
  void number(const char* key, std::optional<double>& v, const Spec& spec, const char* doc);
  void integer(const char* key, int& v, const Spec& spec, const char* doc);
  void integer(const char* key, uint64_t& v, const Spec& spec, const char* doc);
  void flag(const char* key, bool& v, const char* doc);
  void text(const char* key, std::string& v, const Spec& spec, const char* doc);
  void vec3(const char* key, Eigen::Vector3d& v, const Spec& spec, const char* doc);
  void vec3(const char* key, std::optional<Eigen::Vector3d>& v, const Spec& spec, const char* doc);
  /// A list of numbers (integers) of any length.
  void numbers(const char* key, std::vector<double>& v, const Spec& spec, const char* doc);
  void integers(const char* key, std::vector<int>& v, const Spec& spec, const char* doc);
  /// A rotation given as `rpy_deg: [r, p, y]` (R = Rz(y) Ry(p) Rx(r)) or `quaternion_xyzw` (not both).
  void rotation(Eigen::Quaterniond& q, const char* doc);
  template <class E>
  void choice(const char* key, E& v, const Choices<E>& choices, const char* /*doc*/) {
    std::string name;
    if (!read_text(key, name)) return;
    for (const auto& c : choices) {
      if (name == c.name) {
        v = c.value;
        return;
      }
    }
    fail_key(key, "\"" + name + "\" is not one of " + choice_names(choices));
  }
  /// A list of mappings, each read by item(*this, T&). Given, it replaces the whole vector.
  template <class T, class F>
  void list(const char* key, std::vector<T>& items, const char* /*doc*/, F&& item) {
    const long n = enter_list(key);
    if (n < 0) return;
    items.assign(static_cast<size_t>(n), T{});
    for (long i = 0; i < n; ++i) {
      enter_item(i);
      item(*this, items[static_cast<size_t>(i)]);
      leave();
    }
    leave_list();
  }

  /// Checks the root for unknown keys; call once after visiting.
  void finish();
  /// Whether `key` is given in the current mapping.
  bool has(const char* key) const;
  /// Fails at `key` of the current mapping (or the mapping itself for an empty key).
  [[noreturn]] void fail_key(const std::string& key, const std::string& why) const;
  const KeyLines& lines() const;
  const std::string& source() const;

 private:
  struct Impl;
  bool enter(const char* key);
  void leave();
  long enter_list(const char* key);
  void enter_item(long i);
  void leave_list();
  bool read_text(const char* key, std::string& out);
  std::unique_ptr<Impl> impl_;
};

}  // namespace liuw::io
