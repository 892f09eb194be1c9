// The one error type of liuw_eval: bad input (missing file, malformed line, too few poses, no association).
// Messages name the offending file and line, e.g. "est.tum:12: expected 8 numbers, got 7".
#pragma once

#include <stdexcept>
#include <string>

namespace liuw::eval {

class EvalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "path:line: what" (line 0 omits the line).
std::string where(const std::string& path, int line, const std::string& what);

}  // namespace liuw::eval
