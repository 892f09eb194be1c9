// Fuzz harness: bytes -> a rosbag2 folder (a fuzzed metadata.yaml and a .db3 of fuzzed message blobs on four
// topics) -> the rosbag2 reader and the decoding source, as `liuw run` reads it.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "container.hpp"
#include "harness.hpp"
#include "message_sink.hpp"
#include "msg_encode.hpp"
#include "scan_checks.hpp"

namespace liuw::fuzz {

void run_rosbag2(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path folder = fs::temp_directory_path() / ("liuw_fuzz_rosbag2_" + std::to_string(getpid()));
  const void* zero = std::memchr(data, 0, size);
  const size_t meta_len = zero ? static_cast<size_t>(static_cast<const uint8_t*>(zero) - data) : size;
  size_t written = 0;
  try {
    auto sink = io::detail::open_db3_sink(folder.string());
    const char* types[] = {"sensor_msgs/Imu", "sensor_msgs/PointCloud2", "sensor_msgs/Range", "nav_msgs/Odometry"};
    const char* topics[] = {"/imu/data", "/rslidar_points", "/uwb/range", "/odom"};
    int ids[4];
    for (int i = 0; i < 4; ++i) {
      ids[i] = sink->add_topic(topics[i], io::detail::type_name(types[i], io::detail::Wire::kCdr),
                               io::detail::definition_of(types[i], io::detail::Wire::kCdr));
    }
    size_t i = meta_len + 1;
    uint64_t t = 1700000000000000000ull;
    while (i + 3 <= size) {
      const int topic = data[i] % 4;
      const size_t len = data[i + 1] | (size_t{data[i + 2]} << 8);
      i += 3;
      const size_t n = std::min(len, size - i);
      sink->write(ids[topic], t, data + i, n);
      t += 1000000;
      i += n;
      ++written;
    }
    sink->close();
  } catch (const io::BagWriteError&) {
    return;  // the harness could not build its folder (not the reader's fault)
  }
  if (zero && meta_len > 0) {
    std::ofstream(folder / "metadata.yaml", std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(meta_len));
  }
  try {
    TopicsConfig tc;
    tc.uwb_position.clear();
    auto src = io::detail::make_decoding_source(io::detail::open_rosbag2(folder.string()), tc, LidarConfig{});
    size_t delivered = 0;
    io::BagVisitor v;
    v.on_imu = [&](const ImuSample&) { ++delivered; };
    v.on_scan = [&](LidarScan&& s) {
      check_scan(s);
      ++delivered;
    };
    v.on_wheel = [&](const WheelSample&) { ++delivered; };
    v.on_uwb_range = [&](const UwbRange&) { ++delivered; };
    const io::BagSummary sum = src->read(v);
    if (delivered + sum.skipped > written) std::abort();
  } catch (const io::BagError&) {
    // a clean rejection (bad metadata.yaml, missing topic, corrupt database)
  }
  std::error_code ec;
  fs::remove_all(folder, ec);
}

}  // namespace liuw::fuzz
