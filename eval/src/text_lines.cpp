#include "liuw/eval/text_lines.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "liuw/eval/eval_error.hpp"

namespace liuw::eval {

std::ifstream open_input(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw EvalError(where(path, 0, "cannot open " + what + " (missing or unreadable)"));
  return in;
}

std::vector<std::string> split(const std::string& line, const std::string& separators, bool skip_empty) {
  std::vector<std::string> tokens;
  std::string current;
  for (char c : line) {
    if (separators.find(c) != std::string::npos) {
      if (!skip_empty || !current.empty()) tokens.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!skip_empty || !current.empty()) tokens.push_back(current);
  return tokens;
}

double parse_number(const std::string& token, const std::string& path, int line, const std::string& field) {
  const std::string text = trim(token);
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) {
    throw EvalError(where(path, line, "field '" + field + "' is not a finite number: '" + text + "'"));
  }
  return value;
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

CsvReader::CsvReader(const std::string& path, const std::string& what) : path_(path), in_(open_input(path, what)) {
  std::string line;
  if (!std::getline(in_, line)) throw EvalError(where(path_, 1, "empty file (expected a header)"));
  names_ = split(trim(line), ",", false);
  for (std::size_t i = 0; i < names_.size(); ++i) index_[trim(names_[i])] = i;
}

std::size_t CsvReader::column(const std::string& name, const std::string& hint) const {
  const auto it = index_.find(name);
  if (it == index_.end()) {
    throw EvalError(where(path_, 1, "missing column '" + name + "' in the header" + (hint.empty() ? "" : " (" + hint + ")")));
  }
  return it->second;
}

bool CsvReader::next(std::vector<std::string>& fields) {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    const std::string t = trim(line);
    if (t.empty()) continue;
    fields = split(t, ",", false);
    if (fields.size() < names_.size()) {
      throw EvalError(where(path_, line_, "expected " + std::to_string(names_.size()) + " fields, got " +
                                              std::to_string(fields.size())));
    }
    return true;
  }
  return false;
}

double CsvReader::number(const std::vector<std::string>& fields, std::size_t col) const {
  return parse_number(fields.at(col), path_, line_, trim(names_.at(col)));
}

}  // namespace liuw::eval
