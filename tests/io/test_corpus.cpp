// Replays every kept fuzz input (seeds and past crashes) in tests/io/corpus/ through the fuzz harnesses, so a
// fixed crash stays fixed without clang or libFuzzer. A broken invariant aborts, which fails the test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "harness.hpp"

namespace {

std::vector<std::filesystem::path> inputs(const std::string& target) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(LIUW_SOURCE_DIR) + "/tests/io/corpus/" + target)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  return files;
}

std::vector<uint8_t> bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(FuzzCorpus, PointCloud2InputsDecodeOrFailCleanly) {
  const auto files = inputs("pointcloud2");
  ASSERT_GE(files.size(), 5u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto b = bytes_of(f);
    liuw::fuzz::run_pointcloud2(b.data(), b.size());
  }
}

TEST(FuzzCorpus, ConfigInputsParseOrFailCleanly) {
  const auto files = inputs("config");
  ASSERT_GE(files.size(), 3u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto b = bytes_of(f);
    liuw::fuzz::run_config(b.data(), b.size());
  }
}

}  // namespace
