// Helpers of the end-to-end tests of the `liuw` binary: run a shell command and capture its output and exit code,
// read a file whole.
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace liuw::test {

inline const std::string kLiuw = std::string(LIUW_BINARY_DIR) + "/apps/liuw";

struct Result {
  int code;            ///< the exit code (-1 when the command could not be started)
  std::string output;  ///< stdout and stderr, merged
};

/// Runs `cmd` through /bin/sh with stderr merged into stdout.
inline Result sh(const std::string& cmd) {
  std::array<char, 4096> buf{};
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, ""};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WEXITSTATUS(st), out};
}

/// The bytes of a file ("" when it cannot be read).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  std::string s(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

}  // namespace liuw::test
