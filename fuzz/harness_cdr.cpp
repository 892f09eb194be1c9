// Fuzz harness: bytes -> one message of a type liuw reads, in CDR or ROS1 serialisation, or a Livox CustomMsg with
// a fuzzed message definition.
#include <cstring>
#include <string>

#include "harness.hpp"
#include "livox.hpp"
#include "msg_decode.hpp"
#include "scan_checks.hpp"

namespace liuw::fuzz {
namespace {

using io::detail::Wire;
using io::detail::WireReader;

void decode_cloud(WireReader& r) {
  io::PointCloud2View v;
  io::detail::decode_pointcloud2_view(r, v);
  if (v.data_size > 0 && v.data == nullptr) std::abort();
  for (const bool uniform : {false, true}) {
    try {
      check_scan(io::decode_pointcloud2(v, io::DecodeOptions{uniform, 0.1}));
    } catch (const io::DecodeError&) {
    }
  }
}

void decode_livox(const std::string& type, const std::string& definition, Wire wire, const uint8_t* p, size_t n) {
  const io::detail::LivoxDecoder d(type, definition, wire);
  for (const bool uniform : {false, true}) {
    try {
      LidarScan s;
      d.decode(p, n, io::DecodeOptions{uniform, 0.1}, s);
      check_scan(s);
    } catch (const io::DecodeError&) {
    }
  }
}

}  // namespace

void run_cdr(const uint8_t* data, size_t size) {
  if (size < 1) return;
  const uint8_t kind = data[0];
  const uint8_t* p = data + 1;
  const size_t n = size - 1;
  try {
    if (kind >= 200) {
      const void* zero = std::memchr(p, 0, n);
      if (!zero) return;
      const size_t def_len = static_cast<size_t>(static_cast<const uint8_t*>(zero) - p);
      const std::string definition(reinterpret_cast<const char*>(p), def_len);
      const Wire wire = kind % 2 ? Wire::kRos1 : Wire::kCdr;
      decode_livox(wire == Wire::kRos1 ? "livox_ros_driver/CustomMsg" : "livox_ros_driver2/msg/CustomMsg", definition,
                   wire, p + def_len + 1, n - def_len - 1);
      return;
    }
    const Wire wire = (kind / 10) % 2 ? Wire::kRos1 : Wire::kCdr;
    if (kind % 10 == 6) {
      decode_livox(wire == Wire::kRos1 ? "livox_ros_driver/CustomMsg" : "livox_ros_driver2/msg/CustomMsg", "", wire, p,
                   n);
      return;
    }
    WireReader r = WireReader::make(wire, p, n);
    switch (kind % 10) {
      case 0:
        io::detail::decode_imu(r);
        break;
      case 1:
        io::detail::decode_odometry(r);
        break;
      case 2:
        io::detail::decode_twist_stamped(r);
        break;
      case 3:
        io::detail::decode_range(r);
        break;
      case 4:
        io::detail::decode_point_stamped(r);
        break;
      default:
        decode_cloud(r);
    }
    if (r.position() > r.size()) std::abort();
  } catch (const io::DecodeError&) {
    // a clean rejection (short message, bad encapsulation, bad definition)
  }
}

}  // namespace liuw::fuzz
