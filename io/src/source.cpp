// open_source / open_container: the reader for what a path is (folder, magic bytes, extension).
#include "liuw/io/source.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "container.hpp"

namespace liuw::io {
namespace detail {
namespace {

namespace fs = std::filesystem;

enum class Format { kRos1, kMcap, kRosbag2 };

Format detect(const std::string& path) {
  auto fail = [&](const std::string& why) -> void { throw BagError(path + ": " + why); };
  std::error_code ec;
  if (!fs::exists(path, ec)) fail("no such file or folder");
  if (fs::is_directory(path, ec)) return Format::kRosbag2;
  if (fs::file_size(path, ec) == 0 && !ec) fail("empty file (0 bytes), not a bag");
  char head[16] = {};
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot be opened for reading");
  in.read(head, sizeof head);
  const auto got = static_cast<size_t>(in.gcount());
  const std::string ext = fs::path(path).extension().string();
  if (got >= 7 && std::memcmp(head, "#ROSBAG", 7) == 0) return Format::kRos1;
  if (got >= 8 && static_cast<unsigned char>(head[0]) == 0x89 && std::memcmp(head + 1, "MCAP", 4) == 0) {
    return Format::kMcap;
  }
  if (got >= 16 && std::memcmp(head, "SQLite format 3", 16) == 0) return Format::kRosbag2;
  if (ext == ".bag" && ros1_built_in()) return Format::kRos1;  // librosbag names what is wrong with it
  if (ext == ".bag") fail("not a ROS1 bag (no \"#ROSBAG V2.0\" version line)");
  if (ext == ".mcap") fail("not an MCAP file (no magic bytes)");
  if (ext == ".db3") fail("not an SQLite database, so not a rosbag2 .db3 file");
  fail("not a bag: neither a ROS1 bag, an MCAP file, a rosbag2 .db3 file nor a rosbag2 folder");
  return Format::kMcap;  // not reached
}

}  // namespace

std::unique_ptr<Container> open_container(const std::string& path) {
  switch (detect(path)) {
    case Format::kRos1:
      return open_ros1(path);
    case Format::kMcap:
      return open_mcap(path);
    default:
      return open_rosbag2(path);
  }
}

}  // namespace detail

std::unique_ptr<Source> open_source(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar) {
  switch (detail::detect(path)) {
    case detail::Format::kRos1:
      return detail::open_ros1_source(path, topics, lidar);
    case detail::Format::kMcap:
      return detail::make_decoding_source(detail::open_mcap(path), topics, lidar);
    default:
      return detail::make_decoding_source(detail::open_rosbag2(path), topics, lidar);
  }
}

bool ros1_supported() {
  return detail::ros1_built_in();
}

}  // namespace liuw::io
