// `liuw inspect`'s measurements against data of known properties, built record by record: an IMU at rest that
// reports in g with white noise of a known standard deviation, a cloud whose time field the driver leaves at zero,
// a cloud without a time field, and UWB ranges with one malformed frame id.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "liuw/io/config_yaml.hpp"
#include "liuw/io/inspect.hpp"
#include "mcap_builder.hpp"
#include "msg_encode.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

using detail::Wire;
using test::Bytes;
using test::McapBuilder;

constexpr uint64_t kT0 = 1700000000000000000ull;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// A PointCloud2 of 100 points on a circle with x, y, z float32 and, if `time_field`, a uint32 field holding
/// `time_value` for every point.
std::vector<uint8_t> cloud(uint64_t ns, const char* time_field, uint32_t time_value) {
  detail::WireWriter w(Wire::kCdr);
  w.put_header(0, ns, "lidar");
  const uint32_t step = time_field ? 16 : 12, n = 100;
  w.put<uint32_t>(1);
  w.put<uint32_t>(n);
  w.put<uint32_t>(time_field ? 4 : 3);
  const char* names[] = {"x", "y", "z"};
  for (uint32_t i = 0; i < 3; ++i) {
    w.put_string(names[i]);
    w.put<uint32_t>(4 * i);
    w.put<uint8_t>(7);
    w.put<uint32_t>(1);
  }
  if (time_field) {
    w.put_string(time_field);
    w.put<uint32_t>(12);
    w.put<uint8_t>(6);
    w.put<uint32_t>(1);
  }
  w.put<uint8_t>(0);
  w.put<uint32_t>(step);
  w.put<uint32_t>(step * n);
  w.put<uint32_t>(step * n);
  for (uint32_t i = 0; i < n; ++i) {
    const float a = 0.06f * static_cast<float>(i);
    w.put<float>(10.0f * std::cos(a));
    w.put<float>(10.0f * std::sin(a));
    w.put<float>(0.0f);
    if (time_field) w.put<uint32_t>(time_value);
  }
  w.put<uint8_t>(1);
  return w.bytes();
}

TEST(Inspect, ImuInGWithKnownNoiseAndCloudsWithoutUsableTime) {
  test::TempDir dir;
  McapBuilder m;
  Bytes r;
  auto schema = [&](uint16_t id, const char* type) {
    McapBuilder::record(r, 0x03, McapBuilder::schema(id, type, "ros2msg", detail::definition_of(type, Wire::kCdr)));
  };
  schema(1, "sensor_msgs/msg/Imu");
  schema(2, "sensor_msgs/msg/PointCloud2");
  schema(3, "sensor_msgs/msg/Range");
  McapBuilder::record(r, 0x04, McapBuilder::channel(1, 1, "/imu", "cdr"));
  McapBuilder::record(r, 0x04, McapBuilder::channel(2, 2, "/ouster/points", "cdr"));
  McapBuilder::record(r, 0x04, McapBuilder::channel(3, 2, "/old/points", "cdr"));
  McapBuilder::record(r, 0x04, McapBuilder::channel(4, 3, "/uwb", "cdr"));
  // 3 s at 100 Hz at rest, level, in g: gyro noise std 0.002 rad/s per axis, accel std 0.001 g per axis.
  std::mt19937 rng(11);
  std::normal_distribution<double> gyro(0.0, 0.002), accel(0.0, 0.001);
  for (int i = 0; i < 300; ++i) {
    const uint64_t ns = kT0 + 10000000ull * static_cast<uint64_t>(i);
    ImuSample s;
    s.t = 1700000000.0 + 0.01 * i;
    s.gyro = {gyro(rng), gyro(rng), gyro(rng)};
    s.accel = {accel(rng), accel(rng), 1.0 + accel(rng)};
    detail::WireWriter w(Wire::kCdr);
    detail::encode_imu(w, s, 0, "imu");
    McapBuilder::record(r, 0x05, McapBuilder::message(1, ns, w.bytes()));
    if (i % 10 == 0) {
      McapBuilder::record(r, 0x05, McapBuilder::message(2, ns, cloud(ns, "t", 0)));
      McapBuilder::record(r, 0x05, McapBuilder::message(3, ns, cloud(ns, nullptr, 0)));
      detail::WireWriter u(Wire::kCdr);
      UwbRange range;
      range.t = s.t;
      range.anchor_id = 5 + (i / 10) % 2;
      range.range = 3.0 + 0.01 * i;
      detail::encode_range(u, range, 0, RangeLimits{});
      McapBuilder::record(r, 0x05, McapBuilder::message(4, ns, u.bytes()));
    }
  }
  detail::WireWriter bad(Wire::kCdr);
  bad.put_header(0, kT0 + 2990000000ull, "tag_x");  // not "anchor_<id>"
  for (int i = 0; i < 5; ++i) bad.put<float>(1.0f);
  McapBuilder::record(r, 0x05, McapBuilder::message(4, kT0 + 2990000000ull, bad.bytes()));
  m.chunk(r, kT0, kT0 + 2990000000ull, "zstd");
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("i.mcap"));

  const Inspection ins = inspect_bag(dir.file("i.mcap"));
  ASSERT_EQ(ins.imus.size(), 1u);
  const ImuStats& imu = ins.imus[0];
  EXPECT_EQ(imu.samples, 300u);
  EXPECT_NEAR(imu.rate_hz, 100.0, 1e-6);
  EXPECT_TRUE(imu.rest_found);
  EXPECT_EQ(imu.unit, "g");
  EXPECT_NEAR(imu.gravity, 1.0, 0.001);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(imu.gyro_std[k], 0.002, 0.0004) << k;  // 100 samples: ~7 % spread
  EXPECT_NEAR(imu.gyro_density, 0.002 / 10.0, 0.00003);                          // std / sqrt(100 Hz)
  EXPECT_NEAR(imu.accel_std, 0.001 * 9.80665, 0.0025);                           // |a| std in m/s^2 is the z noise
  ASSERT_EQ(ins.clouds.size(), 2u);
  const CloudStats& old_cloud = ins.clouds[0].topic == "/old/points" ? ins.clouds[0] : ins.clouds[1];
  const CloudStats& ouster = ins.clouds[0].topic == "/ouster/points" ? ins.clouds[0] : ins.clouds[1];
  EXPECT_TRUE(ouster.time.present);
  EXPECT_EQ(ouster.time.name, "t");
  EXPECT_TRUE(ouster.time_constant);
  EXPECT_EQ(ouster.failed, 30u);
  EXPECT_EQ(ouster.points_median, 100.0);
  EXPECT_FALSE(old_cloud.time.present);
  EXPECT_NEAR(ouster.period, 0.1, 1e-6);
  ASSERT_EQ(ins.uwb_ranges.size(), 1u);
  EXPECT_EQ(ins.uwb_ranges[0].anchors.size(), 2u);
  EXPECT_EQ(ins.uwb_ranges[0].anchors.at(5), 15u);
  EXPECT_EQ(ins.uwb_ranges[0].failed, 1u);
  EXPECT_TRUE(has(ins.uwb_ranges[0].first_error, "'tag_x'"));

  const std::string text = format_inspection(ins);
  EXPECT_TRUE(has(text, "-> in g: set imu.accel_scale: 9.80665")) << text;
  EXPECT_TRUE(has(text, "time field: t (uint32, relative to header.stamp, ns): CONSTANT")) << text;
  EXPECT_TRUE(has(text, "time field: none: needs lidar.time_policy: uniform")) << text;
  std::vector<std::string> chosen;
  const std::string cfg = starter_config(ins, &chosen);
  EXPECT_TRUE(has(cfg, "time_policy: uniform  # the time field 't' holds one value per cloud")) << cfg;
  EXPECT_TRUE(has(cfg, "scan_period: 0.1")) << cfg;
  EXPECT_TRUE(has(cfg, "reports in g")) << cfg;
  EXPECT_TRUE(has(cfg, "enabled: false  # no wheel odometry in the bag")) << cfg;
  EXPECT_TRUE(has(chosen.front(), "(of 2 cloud topics)")) << chosen.front();
  const Config c = parse_config(cfg);  // whatever was chosen, it reads back
  EXPECT_EQ(c.lidar.time_policy, TimePolicy::kUniform);
  EXPECT_FALSE(c.wheel.enabled);
  EXPECT_FALSE(c.uwb.enabled);
  EXPECT_EQ(c.topics.uwb_range, "/uwb");
}

}  // namespace
}  // namespace liuw::io
