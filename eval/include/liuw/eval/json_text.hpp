// Minimal JSON for liuw's own files: a reader for FLAT objects (string/number/bool/null values, as in
// run_info.json) and writing helpers. No JSON library is installed and none is needed for this.
#pragma once

#include <map>
#include <ostream>
#include <string>

namespace liuw::eval {

/// A flat JSON value: strings keep their text, numbers their parsed value; null is kind kNull.
struct JsonValue {
  enum class Kind { kString, kNumber, kBool, kNull } kind = Kind::kNull;
  std::string text;
  double number = 0.0;
  bool boolean = false;
};

/// Parses one flat JSON object; nested objects/arrays or syntax errors throw EvalError naming `source` and
/// the line.
std::map<std::string, JsonValue> parse_flat_json(const std::string& content, const std::string& source);

/// Reads and parses a file with parse_flat_json.
std::map<std::string, JsonValue> read_flat_json(const std::string& path);

/// `"escaped"` with JSON escapes.
std::string json_string(const std::string& s);

/// Shortest round-trip representation (%.17g); non-finite numbers become null.
std::string json_number(double v);

}  // namespace liuw::eval
