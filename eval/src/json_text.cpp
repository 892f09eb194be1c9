#include "liuw/eval/json_text.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/text_lines.hpp"

namespace liuw::eval {
namespace {

/// Recursive-descent reader of one flat object.
class FlatJsonParser {
 public:
  FlatJsonParser(const std::string& content, const std::string& source) : s_(content), source_(source) {}

  std::map<std::string, JsonValue> parse() {
    std::map<std::string, JsonValue> object;
    expect('{');
    skip_space();
    if (peek() == '}') {
      ++pos_;
      return finish(object);
    }
    while (true) {
      skip_space();
      const std::string key = parse_string();
      expect(':');
      object[key] = parse_value();
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      expect('}');
      return finish(object);
    }
  }

 private:
  std::map<std::string, JsonValue> finish(std::map<std::string, JsonValue>& object) {
    skip_space();
    if (pos_ != s_.size()) fail("unexpected text after the closing '}'");
    return object;
  }

  [[noreturn]] void fail(const std::string& what) const {
    int line = 1;
    for (std::size_t i = 0; i < pos_ && i < s_.size(); ++i) line += (s_[i] == '\n') ? 1 : 0;
    throw EvalError(where(source_, line, "invalid JSON: " + what));
  }

  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }

  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }

  void expect(char c) {
    skip_space();
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }

  std::string parse_string() {
    if (peek() != '"') fail("expected a string");
    ++pos_;
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != '"') {
      char c = s_[pos_++];
      if (c == '\\') {
        if (pos_ >= s_.size()) fail("unterminated escape");
        const char e = s_[pos_++];
        switch (e) {
          case 'n': c = '\n'; break;
          case 't': c = '\t'; break;
          case 'r': c = '\r'; break;
          case 'b': c = '\b'; break;
          case 'f': c = '\f'; break;
          case 'u': fail("\\u escapes are not supported");
          default: c = e;  // \" \\ \/
        }
      }
      out.push_back(c);
    }
    if (pos_ >= s_.size()) fail("unterminated string");
    ++pos_;
    return out;
  }

  JsonValue parse_value() {
    skip_space();
    JsonValue v;
    const char c = peek();
    if (c == '"') {
      v.kind = JsonValue::Kind::kString;
      v.text = parse_string();
    } else if (c == '{' || c == '[') {
      fail("nested objects and arrays are not supported in this flat file");
    } else if (s_.compare(pos_, 4, "true") == 0 || s_.compare(pos_, 5, "false") == 0) {
      v.kind = JsonValue::Kind::kBool;
      v.boolean = (c == 't');
      pos_ += v.boolean ? 4 : 5;
    } else if (s_.compare(pos_, 4, "null") == 0) {
      pos_ += 4;
    } else {
      const std::size_t start = pos_;
      while (pos_ < s_.size() && std::string("+-.eE0123456789").find(s_[pos_]) != std::string::npos) ++pos_;
      if (start == pos_) fail("expected a value");
      v.kind = JsonValue::Kind::kNumber;
      v.text = s_.substr(start, pos_ - start);
      char* end = nullptr;
      v.number = std::strtod(v.text.c_str(), &end);
      if (end != v.text.c_str() + v.text.size()) fail("malformed number '" + v.text + "'");
    }
    return v;
  }

  const std::string& s_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

std::map<std::string, JsonValue> parse_flat_json(const std::string& content, const std::string& source) {
  return FlatJsonParser(content, source).parse();
}

std::map<std::string, JsonValue> read_flat_json(const std::string& path) {
  std::ifstream in = open_input(path, "JSON file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_flat_json(buffer.str(), path);
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out.push_back(c);
        }
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace liuw::eval
