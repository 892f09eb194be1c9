// liuw::Config -> YAML text: the writing visitor of the key table. Every field is written (absent optional keys
// are omitted), numbers with the fewest digits that read back to the same double, so that
// parse_config(to_yaml(c)) == c exactly.
#include <sstream>
#include <string>

#include "config_table.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::io {
namespace {

std::string num(double v) { return format_number(v); }

std::string str(const std::string& v) {
  std::string out = "\"";
  for (const char ch : v) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::string vec(const Eigen::Vector3d& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

/// Block mappings for sections, one flow mapping per list item ("- {id: 100, position: [...]}").
class YamlWriter {
 public:
  template <class F>
  void section(const char* key, const char* /*doc*/, F&& body) {
    line(std::string(key) + ":");
    indent_ += 2;
    body();
    indent_ -= 2;
  }
  void number(const char* key, const double& v, const Spec&, const char*) { put(key, num(v)); }
  void number(const char* key, const std::optional<double>& v, const Spec&, const char*) {
    if (v) put(key, num(*v));
  }
  template <class I>
  void integer(const char* key, const I& v, const Spec&, const char*) {
    put(key, std::to_string(v));
  }
  void flag(const char* key, const bool& v, const char*) { put(key, v ? "true" : "false"); }
  void text(const char* key, const std::string& v, const Spec&, const char*) { put(key, str(v)); }
  void vec3(const char* key, const Eigen::Vector3d& v, const Spec&, const char*) { put(key, vec(v)); }
  void vec3(const char* key, const std::optional<Eigen::Vector3d>& v, const Spec&, const char*) {
    if (v) put(key, vec(*v));
  }
  void numbers(const char* key, const std::vector<double>& v, const Spec&, const char*) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ", ") + num(x);
    put(key, "[" + s + "]");
  }
  void rotation(const Eigen::Quaterniond& q, const char*) {
    put("quaternion_xyzw", "[" + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + ", " + num(q.w()) + "]");
  }
  template <class E>
  void choice(const char* key, const E& v, const Choices<E>& choices, const char*) {
    put(key, choice_name(v, choices));
  }
  template <class T, class F>
  void list(const char* key, const std::vector<T>& items, const char*, F&& item) {
    if (items.empty()) {
      put(key, "[]");
      return;
    }
    line(std::string(key) + ":");
    for (const T& t : items) {
      flow_.clear();
      in_flow_ = true;
      item(*this, t);
      in_flow_ = false;
      line("  - {" + flow_ + "}");
    }
  }
  std::string text() const { return out_.str(); }

 private:
  void line(const std::string& s) { out_ << std::string(static_cast<size_t>(indent_), ' ') << s << "\n"; }
  void put(const char* key, const std::string& value) {
    if (in_flow_) {
      flow_ += (flow_.empty() ? "" : ", ") + std::string(key) + ": " + value;
    } else {
      line(std::string(key) + ": " + value);
    }
  }
  std::ostringstream out_;
  int indent_ = 0;
  bool in_flow_ = false;
  std::string flow_;
};

}  // namespace

std::string to_yaml(const Config& c) {
  YamlWriter w;
  detail::visit_config(w, c);
  return "# liuw configuration; docs/config.md documents every key.\n" + w.text();
}

}  // namespace liuw::io
