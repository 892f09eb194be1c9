// Replays every kept fuzz input (seeds and past crashes) in tests/io/corpus/ through the fuzz harnesses, so a
// fixed crash stays fixed without clang or libFuzzer. A broken invariant aborts, which fails the test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "bag_salvage.hpp"
#include "harness.hpp"
#include "liuw/io/source.hpp"
#include "temp_dir.hpp"

namespace {

std::vector<std::filesystem::path> inputs(const std::string& target) {
  std::vector<std::filesystem::path> files;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(LIUW_SOURCE_DIR) + "/tests/io/corpus/" + target)) {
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

TEST(FuzzCorpus, BagSalvageInputsReadOrFailCleanly) {
  const auto files = inputs("bag_salvage");
  ASSERT_GE(files.size(), 3u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto b = bytes_of(f);
    liuw::fuzz::run_bag_salvage(b.data(), b.size());
  }
}

TEST(FuzzCorpus, McapInputsReadOrFailCleanly) {
  const auto files = inputs("mcap");
  ASSERT_GE(files.size(), 4u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto b = bytes_of(f);
    liuw::fuzz::run_mcap(b.data(), b.size());
  }
}

TEST(FuzzCorpus, CdrInputsDecodeOrFailCleanly) {
  const auto files = inputs("cdr");
  ASSERT_GE(files.size(), 8u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto b = bytes_of(f);
    liuw::fuzz::run_cdr(b.data(), b.size());
  }
}

TEST(FuzzCorpus, Rosbag2InputsReadOrFailCleanly) {
  const auto files = inputs("rosbag2");
  ASSERT_GE(files.size(), 2u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto b = bytes_of(f);
    liuw::fuzz::run_rosbag2(b.data(), b.size());
  }
}

TEST(FuzzCorpus, HandBuiltSeedBagIsReadByTheSalvageReader) {
  // seed_two_chunks: two uncompressed chunks, each with an Imu connection and 3 messages at t = 10 s + i us.
  liuw::test::TempDir dir;
  const auto b = bytes_of(std::string(LIUW_SOURCE_DIR) + "/tests/io/corpus/bag_salvage/seed_two_chunks");
  {
    std::ofstream out(dir.file("s.bag"), std::ios::binary);
    out << "#ROSBAG V2.0\n";
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  const liuw::io::detail::BagSalvage salvage(dir.file("s.bag"));
  EXPECT_EQ(salvage.topic_types().at("/imu/data"), "sensor_msgs/Imu");
  EXPECT_EQ(salvage.count("/imu/data"), 6u);
  EXPECT_TRUE(salvage.stop_reason().empty()) << salvage.stop_reason();
  std::vector<double> times;
  salvage.for_each([&](const liuw::io::detail::SalvagedMessage& m) {
    times.push_back(m.t);
    EXPECT_EQ(m.size, 40u);
  });
  ASSERT_EQ(times.size(), 6u);
  EXPECT_NEAR(times[2], 10.000002, 1e-9);
  EXPECT_NEAR(salvage.t_end(), 10.000002, 1e-9);
}

}  // namespace
