// Fuzz harness: bytes -> a file "#ROSBAG V2.0\n" + bytes -> BagSalvage scan and replay.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "bag_salvage.hpp"
#include "harness.hpp"
#include "liuw/io/source.hpp"  // BagError

namespace liuw::fuzz {

void run_bag_salvage(const uint8_t* data, size_t size) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("liuw_fuzz_bag_" + std::to_string(getpid()) + ".bag")).string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << "#ROSBAG V2.0\n";
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const io::detail::BagSalvage salvage(path);
    size_t total = 0, expected = 0;
    for (const auto& kv : salvage.topic_types()) expected += salvage.count(kv.first);
    salvage.for_each([&](const io::detail::SalvagedMessage& m) {
      if (m.topic == nullptr || (m.size > 0 && m.data == nullptr) || m.size > size) std::abort();
      volatile uint8_t sink = 0;
      for (size_t i = 0; i < m.size; ++i) sink = static_cast<uint8_t>(sink ^ m.data[i]);  // ASan checks bounds
      ++total;
    });
    if (total != expected) std::abort();  // replay sees exactly the messages the scan counted
  } catch (const io::BagError&) {
    // a clean rejection
  }
  std::remove(path.c_str());
}

}  // namespace liuw::fuzz
