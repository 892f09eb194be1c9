// The key reference of docs/config.md: the documenting visitor of the key table, run on the defaults.
#include <sstream>
#include <string>
#include <vector>

#include "config_table.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::io {
namespace {

std::string vec(const Eigen::Vector3d& v) {
  return "[" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) + "]";
}

std::string escape(const std::string& s) {
  std::string out;
  for (const char ch : s) out += (ch == '|') ? std::string("\\|") : std::string(1, ch);
  return out;
}

/// One markdown table per section (nested sections get their dotted path), a row per key.
class DocWriter {
 public:
  template <class F>
  void section(const char* key, const char* doc, F&& body) {
    path_.push_back(key);
    std::string path;
    for (const auto& p : path_) path += (path.empty() ? "" : ".") + p;
    out_ << "### `" << path << "`\n\n" << doc << "\n\n";
    header_pending_ = true;
    body();
    out_ << "\n";
    path_.pop_back();
  }
  void number(const char* key, const double& v, const Spec& s, const char* doc) {
    row(key, "number", "`" + format_number(v) + "`", s, doc);
  }
  void number(const char* key, const std::optional<double>& v, const Spec& s, const char* doc) {
    row(key, "number", v ? "`" + format_number(*v) + "`" : "absent", s, doc);
  }
  template <class I>
  void integer(const char* key, const I& v, const Spec& s, const char* doc) {
    row(key, "integer", "`" + std::to_string(v) + "`", s, doc);
  }
  void flag(const char* key, const bool& v, const char* doc) { row(key, "bool", v ? "`true`" : "`false`", Spec{}, doc); }
  void text(const char* key, const std::string& v, const Spec& s, const char* doc) {
    row(key, "string", "`\"" + v + "\"`", s, doc);
  }
  void vec3(const char* key, const Eigen::Vector3d& v, const Spec& s, const char* doc) {
    row(key, "[x, y, z]", "`" + vec(v) + "`", s, doc);
  }
  void vec3(const char* key, const std::optional<Eigen::Vector3d>& v, const Spec& s, const char* doc) {
    row(key, "[x, y, z]", v ? "`" + vec(*v) + "`" : "absent", s, doc);
  }
  void numbers(const char* key, const std::vector<double>& v, const Spec& s, const char* doc) {
    std::string d;
    for (double x : v) d += (d.empty() ? "" : ", ") + format_number(x);
    row(key, "[numbers]", "`[" + d + "]`", s, doc);
  }
  void rotation(const Eigen::Quaterniond& q, const char* doc) {
    row("rpy_deg` or `quaternion_xyzw", "[r, p, y] / [x, y, z, w]",
        "`[" + format_number(q.x()) + ", " + format_number(q.y()) + ", " + format_number(q.z()) + ", " +
            format_number(q.w()) + "]`",
        any("deg / -"), doc);
  }
  template <class E>
  void choice(const char* key, const E& v, const Choices<E>& choices, const char* doc) {
    row(key, "one of " + choice_names(choices, "`"), std::string("`") + choice_name(v, choices) + "`", Spec{}, doc);
  }
  template <class T, class F>
  void list(const char* key, const std::vector<T>& items, const char* doc, F&& item) {
    row(key, "list", items.empty() ? "`[]`" : std::to_string(items.size()) + " items", Spec{}, doc);
    prefix_ = std::string(key) + "[].";
    const T example{};
    item(*this, example);
    prefix_.clear();
  }
  std::string text() const { return out_.str(); }

 private:
  void row(const std::string& key, const std::string& type, const std::string& def, const Spec& s, const char* doc) {
    if (header_pending_) {
      out_ << "| key | type | default | unit | allowed | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
      header_pending_ = false;
    }
    std::string allowed = s.describe();
    if (s.required) allowed = "required" + (allowed.empty() ? std::string() : ", " + allowed);
    if (s.non_empty) allowed = "not empty";
    out_ << "| `" << prefix_ << key << "` | " << escape(type) << " | " << (prefix_.empty() ? def : "-") << " | "
         << s.unit << " | " << escape(allowed) << " | " << escape(doc) << " |\n";
  }
  std::ostringstream out_;
  std::vector<std::string> path_;
  std::string prefix_;
  bool header_pending_ = false;
};

}  // namespace

std::string config_reference_markdown() {
  DocWriter w;
  const Config defaults;
  detail::visit_config(w, defaults);
  return w.text();
}

}  // namespace liuw::io
