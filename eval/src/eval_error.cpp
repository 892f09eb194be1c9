#include "liuw/eval/eval_error.hpp"

namespace liuw::eval {

std::string where(const std::string& path, int line, const std::string& what) {
  if (line <= 0) return path + ": " + what;
  return path + ":" + std::to_string(line) + ": " + what;
}

}  // namespace liuw::eval
