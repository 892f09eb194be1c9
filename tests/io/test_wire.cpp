// CDR and ROS1 serialisation (io/src/wire.hpp) against bytes laid out by hand from the rules (XCDR1: alignment
// relative to the byte after the encapsulation header, strings with their NUL; ROS1: packed), the .msg parser
// (io/src/msg_schema.cpp), and every message liuw writes walked through its own definition.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "livox.hpp"
#include "msg_decode.hpp"
#include "msg_encode.hpp"
#include "msg_schema.hpp"
#include "wire.hpp"

namespace liuw::io::detail {
namespace {

/// Appends `v` with the given byte order.
template <class T>
void put(std::vector<uint8_t>& b, T v, bool big) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  if (big) std::reverse(raw, raw + sizeof(T));
  b.insert(b.end(), raw, raw + sizeof(T));
}

/// {u8 7, u32 0x01020304, f64 -2.5, string "ab", u16 513} as CDR, laid out by hand: origin after the 4-byte header;
/// u8 at 0, 3 pad, u32 at 4, f64 at 8, string length at 16 (3 = "ab" + NUL), 'a' 'b' 0 at 20..22, 1 pad, u16 at 24.
std::vector<uint8_t> hand_cdr(bool big) {
  std::vector<uint8_t> b = {0x00, static_cast<uint8_t>(big ? 0x00 : 0x01), 0x00, 0x00};
  b.push_back(7);
  b.insert(b.end(), {0, 0, 0});
  put<uint32_t>(b, 0x01020304u, big);
  put<double>(b, -2.5, big);
  put<uint32_t>(b, 3u, big);
  b.insert(b.end(), {'a', 'b', 0});
  b.push_back(0);
  put<uint16_t>(b, 513, big);
  return b;
}

TEST(Wire, CdrAlignmentAndBothByteOrders) {
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big ? "big-endian" : "little-endian");
    const std::vector<uint8_t> b = hand_cdr(big);
    ASSERT_EQ(b.size(), 4u + 26u);
    WireReader r = WireReader::cdr(b.data(), b.size());
    EXPECT_EQ(r.read<uint8_t>("a"), 7);
    EXPECT_EQ(r.read<uint32_t>("b"), 0x01020304u);
    EXPECT_EQ(r.read<double>("c"), -2.5);
    EXPECT_EQ(r.read_string("d"), "ab");
    EXPECT_EQ(r.read<uint16_t>("e"), 513);
    EXPECT_EQ(r.remaining(), 0u);
  }
}

TEST(Wire, WriterProducesTheHandLayout) {
  WireWriter w(Wire::kCdr);
  w.put<uint8_t>(7);
  w.put<uint32_t>(0x01020304u);
  w.put<double>(-2.5);
  w.put_string("ab");
  w.put<uint16_t>(513);
  EXPECT_EQ(w.bytes(), hand_cdr(false));
}

TEST(Wire, Ros1IsPackedWithoutNul) {
  std::vector<uint8_t> b;
  b.push_back(7);
  put<uint32_t>(b, 0x01020304u, false);
  put<uint32_t>(b, 2u, false);
  b.insert(b.end(), {'a', 'b'});
  put<double>(b, 1.25, false);
  WireReader r = WireReader::ros1(b.data(), b.size());
  EXPECT_EQ(r.read<uint8_t>("a"), 7);
  EXPECT_EQ(r.read<uint32_t>("b"), 0x01020304u);
  EXPECT_EQ(r.read_string("c"), "ab");
  EXPECT_EQ(r.read<double>("d"), 1.25);
  EXPECT_EQ(r.remaining(), 0u);
  WireWriter w(Wire::kRos1);
  w.put<uint8_t>(7);
  w.put<uint32_t>(0x01020304u);
  w.put_string("ab");
  w.put<double>(1.25);
  EXPECT_EQ(w.bytes(), b);
}

void expect_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no DecodeError";
  } catch (const DecodeError& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(Wire, ShortMessagesAndBadHeadersAreErrorsNamingTheField) {
  const std::vector<uint8_t> b = hand_cdr(false);
  expect_error(
      [&] {
        WireReader r = WireReader::cdr(b.data(), 18);
        r.read<uint8_t>("a");
        r.read<uint32_t>("b");
        r.read<double>("linear_acceleration.z");
      },
      {"'linear_acceleration.z'", "needs 8 bytes", "6 left"});
  expect_error([&] { WireReader::cdr(b.data(), 3); }, {"no encapsulation header"});
  const std::vector<uint8_t> pl = {0x00, 0x03, 0x00, 0x00, 1, 2, 3, 4};
  expect_error([&] { WireReader::cdr(pl.data(), pl.size()); }, {"not plain CDR", "0x0003"});
  // A sequence count that cannot fit is refused before anything is allocated.
  std::vector<uint8_t> seq = {0x00, 0x01, 0x00, 0x00};
  put<uint32_t>(seq, 1000000u, false);
  expect_error(
      [&] {
        WireReader r = WireReader::cdr(seq.data(), seq.size());
        r.read_count("points", 19);
      },
      {"'points'", "1000000 elements"});
}

TEST(MsgSchema, ParsesConstantsDefaultsArraysAndNestedTypes) {
  const std::string text =
      "# a comment\n"
      "uint8 MODE_A=1\n"
      "string NAME = some=thing\n"
      "Header header  # trailing comment\n"
      "int32 count 5\n"
      "float64[3] fixed\n"
      "uint8[<=4] bounded\n"
      "string<=10 label\n"
      "Item[] items\n"
      "================================================================================\n"
      "MSG: my_pkg/Item\n"
      "uint32 a\n"
      "other_pkg/msg/Leaf leaf\n"
      "================================================================================\n"
      "MSG: other_pkg/Leaf\n"
      "bool ok\n";
  const MsgSchema s = MsgSchema::parse("my_pkg/msg/Root", text, Wire::kCdr);
  const MsgType& root = s.root();
  EXPECT_EQ(root.name, "my_pkg/Root");
  ASSERT_EQ(root.fields.size(), 6u);
  EXPECT_EQ(root.fields[0].name, "header");
  EXPECT_EQ(s.type(root.fields[0].nested).name, "std_msgs/Header");  // built in for ROS 2
  EXPECT_EQ(root.fields[1].name, "count");
  EXPECT_EQ(root.fields[1].prim, Prim::kInt32);
  EXPECT_EQ(root.fields[2].array, MsgField::Array::kFixed);
  EXPECT_EQ(root.fields[2].length, 3u);
  EXPECT_EQ(root.fields[3].array, MsgField::Array::kSequence);
  EXPECT_EQ(root.fields[4].prim, Prim::kString);
  const MsgType& item = s.type(root.fields[5].nested);
  EXPECT_EQ(item.name, "my_pkg/Item");
  EXPECT_EQ(s.type(item.fields[1].nested).name, "other_pkg/Leaf");

  // Walking a message of this type with the CDR rules ends exactly at its end.
  WireWriter w(Wire::kCdr);
  w.put_header(0, 1500000000ull, "f");
  w.put<int32_t>(-3);
  for (int i = 0; i < 3; ++i) w.put<double>(i);
  w.put<uint32_t>(2);
  w.put<uint8_t>(9);
  w.put<uint8_t>(8);
  w.put_string("lbl");
  w.put<uint32_t>(2);
  for (int i = 0; i < 2; ++i) {
    w.put<uint32_t>(100 + i);
    w.put<uint8_t>(1);
  }
  WireReader r = WireReader::cdr(w.bytes().data(), w.size());
  s.skip_type(r, 0);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(MsgSchema, MissingTypesAndBadLinesAreNamed) {
  expect_error([] { MsgSchema::parse("p/A", "Missing m\n", Wire::kCdr); }, {"p/Missing", "not defined"});
  expect_error([] { MsgSchema::parse("p/A", "uint8[x] bad\n", Wire::kCdr); }, {"line 1", "bad array length"});
  expect_error([] { MsgSchema::parse("p/A", "justonetoken\n", Wire::kCdr); }, {"line 1", "type name"});
  expect_error([] { MsgSchema::parse("p/A", "# nothing\n", Wire::kCdr); }, {"no fields"});
}

TEST(MsgSchema, EveryMessageLiuwWritesMatchesItsDefinition) {
  LidarScan scan;
  scan.t_start = 1700000000.5;
  for (int i = 0; i < 5; ++i) {
    LidarPoint p;
    p.p_L = Eigen::Vector3f(1.0f + i, 2.0f, 3.0f);
    p.dt = 0.01f * i;
    p.intensity = 40.0f;
    p.ring = static_cast<uint16_t>(i);
    scan.points.push_back(p);
  }
  ImuSample imu;
  imu.t = 1700000000.25;
  WheelSample wheel;
  wheel.t = 1700000000.5;
  UwbRange range;
  range.t = 1700000000.75;
  range.anchor_id = 101;
  range.range = 5.0;
  UwbPosition pos;
  pos.t = 1700000001.0;
  for (const Wire wire : {Wire::kCdr, Wire::kRos1}) {
    WireWriter w(wire);
    auto walk = [&](const std::string& type) {
      SCOPED_TRACE(type);
      const MsgSchema s = MsgSchema::parse(type, definition_of(type, wire), wire);
      WireReader r = WireReader::make(wire, w.bytes().data(), w.size());
      s.skip_type(r, 0);
      EXPECT_EQ(r.remaining(), 0u);
    };
    encode_cloud(w, scan, CloudLayout::kLivox, 3, "livox_frame");
    walk(cloud_type(CloudLayout::kLivox, wire));
    if (wire == Wire::kRos1) continue;  // roscpp writes the other ROS1 messages (test_ros1_wire.cpp checks those)
    encode_cloud(w, scan, CloudLayout::kRobosense, 3, "rslidar");
    walk("sensor_msgs/PointCloud2");
    encode_imu(w, imu, 1, "imu_link");
    walk("sensor_msgs/Imu");
    encode_odometry(w, wheel, 1, "odom", "base_link");
    walk("nav_msgs/Odometry");
    encode_range(w, range, 1, RangeLimits{});
    walk("sensor_msgs/Range");
    encode_point_stamped(w, pos, 1, "map");
    walk("geometry_msgs/PointStamped");
  }
}

TEST(MsgDecode, CdrRoundTripOfEveryType) {
  WireWriter w(Wire::kCdr);
  ImuSample imu;
  imu.t = 1700000000.123456789;
  imu.gyro = {0.1, -0.2, 0.3};
  imu.accel = {0.5, 0.25, 9.81};
  encode_imu(w, imu, 7, "imu_link");
  WireReader r = WireReader::cdr(w.bytes().data(), w.size());
  const ImuSample i2 = decode_imu(r);
  EXPECT_EQ(i2.t, static_cast<double>(1700000000) + 1e-9 * 123456789.0);  // as ros::Time::toSec()
  EXPECT_EQ(i2.gyro, imu.gyro);
  EXPECT_EQ(i2.accel, imu.accel);

  WheelSample wheel;
  wheel.t = 10.5;
  wheel.v_W = {0.75, 0.0, 0.0};
  wheel.yaw_rate = -0.125;
  encode_odometry(w, wheel, 1, "odom", "base_link");
  r = WireReader::cdr(w.bytes().data(), w.size());
  const WheelSample w2 = decode_odometry(r);
  EXPECT_EQ(w2.v_W, wheel.v_W);
  EXPECT_EQ(w2.yaw_rate, wheel.yaw_rate);
  EXPECT_EQ(r.remaining(), 0u);

  UwbRange range;
  range.t = 11.0;
  range.anchor_id = 102;
  range.range = 7.25;
  encode_range(w, range, 1, RangeLimits{});
  r = WireReader::cdr(w.bytes().data(), w.size());
  const UwbRange r2 = decode_range(r);
  EXPECT_EQ(r2.anchor_id, 102);
  EXPECT_EQ(r2.range, 7.25);

  // A message cut anywhere before its last field is a DecodeError, never a read past its end.
  encode_imu(w, imu, 7, "imu_link");
  for (size_t n = 0; n < w.size(); ++n) {
    try {
      WireReader cut = WireReader::cdr(w.bytes().data(), n);
      decode_imu(cut);
      ADD_FAILURE() << "decoded " << n << " of " << w.size() << " bytes";
    } catch (const DecodeError&) {
    }
  }
}

TEST(Livox, DecodesFromAnyDefinitionOrderAndBothWires) {
  // A driver fork with the point fields in another order and an extra field: the layout comes from the definition.
  const std::string def =
      "std_msgs/Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\nCustomPoint[] points\n"
      "================================================================================\n"
      "MSG: livox_ros_driver2/CustomPoint\n"
      "float32 x\nfloat32 y\nfloat32 z\nfloat64 extra\nuint8 line\nuint32 offset_time\nuint8 reflectivity\n";
  WireWriter w(Wire::kCdr);
  const uint64_t stamp = 1700000000ull * 1000000000ull + 500000000ull;
  w.put_header(0, stamp, "livox");
  w.put<uint64_t>(stamp);
  w.put<uint32_t>(3);
  w.put<uint8_t>(1);
  for (int i = 0; i < 3; ++i) w.put<uint8_t>(0);
  w.put<uint32_t>(3);
  for (uint32_t i = 0; i < 3; ++i) {
    w.put<float>(1.0f + static_cast<float>(i));
    w.put<float>(2.0f);
    w.put<float>(3.0f);
    w.put<double>(99.0);
    w.put<uint8_t>(static_cast<uint8_t>(10 + i));
    w.put<uint32_t>(1000000u * (i + 1));
    w.put<uint8_t>(static_cast<uint8_t>(50 + i));
  }
  const LivoxDecoder d("livox_ros_driver2/msg/CustomMsg", def, Wire::kCdr);
  EXPECT_TRUE(d.definition_from_bag());
  LidarScan scan;
  d.decode(w.bytes().data(), w.size(), DecodeOptions{}, scan);
  ASSERT_EQ(scan.points.size(), 3u);
  EXPECT_NEAR(scan.t_start, 1700000000.501, 1e-6);  // timebase + the earliest offset (1 ms)
  EXPECT_NEAR(scan.points[2].dt, 0.002, 1e-9);
  EXPECT_FLOAT_EQ(scan.points[1].p_L.x(), 2.0f);
  EXPECT_EQ(scan.points[2].ring, 12);
  EXPECT_FLOAT_EQ(scan.points[0].intensity, 50.0f);

  // The drivers' own layout, ROS1 (with seq) and CDR, from the writer; timebase on another clock falls back to
  // the header stamp.
  LidarScan in;
  in.t_start = 1700000000.25;
  for (int i = 0; i < 20; ++i) {
    LidarPoint p;
    p.p_L = Eigen::Vector3f(1.0f, static_cast<float>(i), 0.5f);
    p.dt = 0.005f * static_cast<float>(i);
    p.intensity = 7.0f;
    p.ring = 3;
    in.points.push_back(p);
  }
  for (const Wire wire : {Wire::kRos1, Wire::kCdr}) {
    WireWriter ww(wire);
    encode_cloud(ww, in, CloudLayout::kLivox, 1, "livox_frame");
    const LivoxDecoder built_in(cloud_type(CloudLayout::kLivox, wire), "", wire);
    EXPECT_FALSE(built_in.definition_from_bag());
    LidarScan out;
    LivoxFrameInfo info;
    built_in.decode(ww.bytes().data(), ww.size(), DecodeOptions{}, out, &info);
    ASSERT_EQ(out.points.size(), 20u);
    EXPECT_TRUE(info.timebase_on_header_clock);
    EXPECT_EQ(info.point_num, 20u);
    EXPECT_NEAR(out.t_start, in.t_start, 3e-7);  // the stamp in integer ns from a double near 1.7e9 s
    for (size_t i = 0; i < 20; ++i) EXPECT_EQ(out.points[i].dt, in.points[i].dt) << i;  // ns offsets round-trip
  }
}

TEST(Livox, ConstantOffsetTimeNeedsUniform) {
  LidarScan in;
  in.t_start = 5.0;
  for (int i = 0; i < 12; ++i) {
    LidarPoint p;
    p.p_L = Eigen::Vector3f(1.0f, static_cast<float>(i), 0.0f);
    in.points.push_back(p);  // dt = 0 for every point
  }
  WireWriter w(Wire::kCdr);
  encode_cloud(w, in, CloudLayout::kLivox, 1, "f");
  const LivoxDecoder d("livox_ros_driver2/msg/CustomMsg", "", Wire::kCdr);
  LidarScan out;
  expect_error([&] { d.decode(w.bytes().data(), w.size(), DecodeOptions{}, out); },
               {"'offset_time'", "same time", "time_policy: uniform"});
  d.decode(w.bytes().data(), w.size(), DecodeOptions{true, 0.1}, out);
  ASSERT_EQ(out.points.size(), 12u);
  EXPECT_NEAR(out.points[6].dt, 0.05, 1e-7);
}

}  // namespace
}  // namespace liuw::io::detail
