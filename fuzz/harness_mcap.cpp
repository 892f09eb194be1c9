// Fuzz harness: bytes -> an MCAP file -> the MCAP reader -> every message decoded as sensor_msgs/Imu.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "container.hpp"
#include "harness.hpp"
#include "msg_decode.hpp"

namespace liuw::fuzz {

void run_mcap(const uint8_t* data, size_t size) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("liuw_fuzz_mcap_" + std::to_string(getpid()) + ".mcap")).string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  io::detail::set_mcap_chunk_limit(16u << 20);
  try {
    auto c = io::detail::open_mcap(path);
    size_t listed = 0;
    for (const auto& t : c->info().topics) listed += t.count;
    (void)listed;
    c->read({}, io::detail::TimeWindow{}, [&](const io::detail::RawMessage& m) {
      if (m.topic == nullptr || (m.size > 0 && m.data == nullptr) || !std::isfinite(m.t)) std::abort();
      volatile uint8_t sink = 0;
      for (size_t i = 0; i < m.size; ++i) sink = static_cast<uint8_t>(sink ^ m.data[i]);  // ASan checks bounds
      try {
        io::detail::WireReader r = io::detail::WireReader::make(m.wire, m.data, m.size);
        io::detail::decode_imu(r);
      } catch (const io::DecodeError&) {
      }
    });
  } catch (const io::BagError&) {
    // a clean rejection (not an MCAP file, truncated, unknown compression)
  }
  std::remove(path.c_str());
}

}  // namespace liuw::fuzz
