// PointCloud2 decoding: each vendor layout with known points and times, and every rejected layout.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>

#include "cloud_builder.hpp"
#include "liuw/io/pointcloud2.hpp"

namespace liuw::io {
namespace {

using test::CloudBuilder;
using namespace liuw::test;  // datatype codes

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Point i of the test sweeps: distinct coordinates, intensity and ring.
std::vector<double> xyz_of(int i) {
  return {1.0 + i, -2.0 + 0.5 * i, 0.25 * i};
}

void expect_point(const LidarPoint& p, int i, double dt, uint16_t ring, double intensity, double dt_tol = 1e-7) {
  SCOPED_TRACE("point " + std::to_string(i));
  const auto xyz = xyz_of(i);
  EXPECT_FLOAT_EQ(p.p_L.x(), static_cast<float>(xyz[0]));
  EXPECT_FLOAT_EQ(p.p_L.y(), static_cast<float>(xyz[1]));
  EXPECT_FLOAT_EQ(p.p_L.z(), static_cast<float>(xyz[2]));
  EXPECT_NEAR(p.dt, dt, dt_tol);
  EXPECT_EQ(p.ring, ring);
  EXPECT_FLOAT_EQ(p.intensity, static_cast<float>(intensity));
}

TEST(PointCloud2, RoboSenseAbsoluteTimestamp) {
  CloudBuilder b({{"x", 0, FLOAT32, 1},
                  {"y", 4, FLOAT32, 1},
                  {"z", 8, FLOAT32, 1},
                  {"intensity", 12, FLOAT32, 1},
                  {"ring", 16, UINT16, 1},
                  {"timestamp", 18, FLOAT64, 1}},
                 26);
  // Out of order times: the earliest (point 2) defines t_start.
  const double times[] = {1650000000.03, 1650000000.05, 1650000000.01, 1650000000.09};
  for (int i = 0; i < 4; ++i) {
    auto v = xyz_of(i);
    v.insert(v.end(), {10.0 * i, double(i + 3), times[i]});
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(1650000000.1));
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_NEAR(s.t_start, 1650000000.01, 1e-6);
  EXPECT_NEAR(s.t_end, 1650000000.09, 1e-6);
  for (int i = 0; i < 4; ++i) expect_point(s.points[i], i, times[i] - 1650000000.01, uint16_t(i + 3), 10.0 * i);
  // Position and time only (what the bag reader decodes for the odometry): the same points, no intensity/ring.
  DecodeOptions xyzt;
  xyzt.intensity_and_ring = false;
  const LidarScan s2 = decode_pointcloud2(b.view(1650000000.1), xyzt);
  ASSERT_EQ(s2.points.size(), 4u);
  EXPECT_EQ(s2.t_start, s.t_start);
  EXPECT_EQ(s2.t_end, s.t_end);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s2.points[i].p_L, s.points[i].p_L);
    EXPECT_EQ(s2.points[i].dt, s.points[i].dt);
    EXPECT_EQ(s2.points[i].ring, 0);
    EXPECT_EQ(s2.points[i].intensity, 0.0f);
  }
}

TEST(PointCloud2, VelodyneRelativeSeconds) {
  CloudBuilder b({{"x", 0, FLOAT32, 1},
                  {"y", 4, FLOAT32, 1},
                  {"z", 8, FLOAT32, 1},
                  {"intensity", 16, FLOAT32, 1},
                  {"ring", 20, UINT16, 1},
                  {"time", 24, FLOAT32, 1}},
                 32);
  for (int i = 0; i < 5; ++i) {
    auto v = xyz_of(i);
    v.insert(v.end(), {5.0, double(i), 0.02 * i});
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(42.5));
  ASSERT_EQ(s.points.size(), 5u);
  EXPECT_DOUBLE_EQ(s.t_start, 42.5);
  EXPECT_NEAR(s.t_end, 42.5 + 0.08, 1e-7);
  for (int i = 0; i < 5; ++i) expect_point(s.points[i], i, 0.02 * i, uint16_t(i), 5.0);
}

TEST(PointCloud2, VelodyneNegativeOffsetsStartEarlier) {
  // Some drivers stamp the sweep end and write times <= 0: t_start moves back so that every dt >= 0.
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"time", 12, FLOAT32, 1}}, 16);
  for (int i = 0; i < 3; ++i) {
    auto v = xyz_of(i);
    v.push_back(-0.1 + 0.05 * i);
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(10.0));
  EXPECT_NEAR(s.t_start, 9.9, 1e-7);
  EXPECT_NEAR(s.t_end, 10.0, 1e-7);
  EXPECT_NEAR(s.points[1].dt, 0.05, 1e-7);
}

TEST(PointCloud2, OusterRelativeNanoseconds) {
  CloudBuilder b({{"x", 0, FLOAT32, 1},
                  {"y", 4, FLOAT32, 1},
                  {"z", 8, FLOAT32, 1},
                  {"intensity", 16, FLOAT32, 1},
                  {"t", 20, UINT32, 1},
                  {"reflectivity", 24, UINT16, 1},
                  {"ring", 26, UINT8, 1},
                  {"ambient", 28, UINT16, 1},
                  {"range", 32, UINT32, 1}},
                 48);
  for (int i = 0; i < 4; ++i) {
    auto v = xyz_of(i);
    v.insert(v.end(), {7.0, 25000000.0 * i, 0.0, double(60 + i), 0.0, 0.0});
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(100.0));
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_DOUBLE_EQ(s.t_start, 100.0);
  EXPECT_NEAR(s.t_end, 100.075, 1e-7);
  for (int i = 0; i < 4; ++i) expect_point(s.points[i], i, 0.025 * i, uint16_t(60 + i), 7.0);
}

TEST(PointCloud2, HesaiAbsoluteTimestamp) {
  CloudBuilder b({{"x", 0, FLOAT32, 1},
                  {"y", 4, FLOAT32, 1},
                  {"z", 8, FLOAT32, 1},
                  {"intensity", 12, FLOAT32, 1},
                  {"timestamp", 16, FLOAT64, 1},
                  {"ring", 24, UINT16, 1}},
                 32);
  for (int i = 0; i < 3; ++i) {
    auto v = xyz_of(i);
    v.insert(v.end(), {1.0, 200.0 + 0.03 * i, double(i)});
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(0.0));
  EXPECT_NEAR(s.t_start, 200.0, 1e-9);
  EXPECT_NEAR(s.t_end, 200.06, 1e-7);
  for (int i = 0; i < 3; ++i) expect_point(s.points[i], i, 0.03 * i, uint16_t(i), 1.0);
}

TEST(PointCloud2, LivoxTimestampSecondsAndNanosecondsAndLine) {
  const std::vector<PointFieldView> fields = {
      {"x", 0, FLOAT32, 1},  {"y", 4, FLOAT32, 1},   {"z", 8, FLOAT32, 1},         {"intensity", 12, FLOAT32, 1},
      {"tag", 16, UINT8, 1}, {"line", 17, UINT8, 1}, {"timestamp", 18, FLOAT64, 1}};
  for (const double unit : {1.0, 1e9}) {  // livox_ros_driver2 writes nanoseconds into the float64 field
    CloudBuilder b(fields, 26);
    for (int i = 0; i < 3; ++i) {
      auto v = xyz_of(i);
      v.insert(v.end(), {2.0, 0.0, double(i), (1700000000.0 + 0.01 * i) * unit});
      b.add(v);
    }
    const LidarScan s = decode_pointcloud2(b.view(1.0));
    SCOPED_TRACE(unit);
    EXPECT_NEAR(s.t_start, 1700000000.0, 1e-6);
    // float64 nanoseconds near 1.7e18 resolve 256 ns: the data's own precision.
    for (int i = 0; i < 3; ++i) expect_point(s.points[i], i, 0.01 * i, uint16_t(i), 2.0, unit > 1.0 ? 5e-7 : 1e-7);
  }
}

TEST(PointCloud2, LivoxOffsetTimeNanoseconds) {
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"offset_time", 12, UINT32, 1}},
                 16);
  for (int i = 0; i < 3; ++i) {
    auto v = xyz_of(i);
    v.push_back(1000000.0 * i);
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(5.0));
  EXPECT_DOUBLE_EQ(s.t_start, 5.0);
  EXPECT_NEAR(s.t_end, 5.002, 1e-7);
  for (int i = 0; i < 3; ++i) expect_point(s.points[i], i, 0.001 * i, 0, 0.0);
}

TEST(PointCloud2, OtherDatatypesAndBigEndian) {
  for (const bool big : {false, true}) {
    // x float64, y int32, z int16, intensity uint8, ring int8, time float64 at odd offsets.
    CloudBuilder b({{"z", 0, INT16, 1},
                    {"x", 2, FLOAT64, 1},
                    {"intensity", 10, UINT8, 1},
                    {"y", 11, INT32, 1},
                    {"ring", 15, INT8, 1},
                    {"time", 16, FLOAT64, 1}},
                   24, big);
    b.add({3.0, 1.5, 200.0, -7.0, 5.0, 0.0125});
    const LidarScan s = decode_pointcloud2(b.view(1.0));
    SCOPED_TRACE(big);
    ASSERT_EQ(s.points.size(), 1u);
    EXPECT_EQ(s.points[0].p_L, Eigen::Vector3f(1.5f, -7.0f, 3.0f));
    EXPECT_FLOAT_EQ(s.points[0].intensity, 200.0f);
    EXPECT_EQ(s.points[0].ring, 5);
    EXPECT_DOUBLE_EQ(s.t_start, 1.0);  // relative layout: t_start = header.stamp
    EXPECT_NEAR(s.points[0].dt, 0.0125, 1e-9);
    EXPECT_NEAR(s.t_end, 1.0125, 1e-9);
  }
}

TEST(PointCloud2, OrganisedCloudWithRowPadding) {
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"t", 12, UINT32, 1}}, 16);
  for (int i = 0; i < 6; ++i) {
    auto v = xyz_of(i);
    v.push_back(1e6 * i);
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(3.0, 2, 8));
  ASSERT_EQ(s.points.size(), 6u);
  for (int i = 0; i < 6; ++i) expect_point(s.points[i], i, 0.001 * i, 0, 0.0);
}

TEST(PointCloud2, DropsNonFinitePointsAndAcceptsEmpty) {
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"time", 12, FLOAT32, 1}}, 16);
  b.add({kNaN, 0, 0, 0.0});
  b.add({1, 2, 3, 0.01});
  b.add({1, std::numeric_limits<double>::infinity(), 3, 0.02});
  b.add({4, 5, 6, kNaN});
  b.add({7, 8, 9, 0.03});
  const LidarScan s = decode_pointcloud2(b.view(1.0));
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0].p_L, Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(s.points[1].p_L, Eigen::Vector3f(7, 8, 9));

  CloudBuilder all_nan({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"time", 12, FLOAT32, 1}},
                       16);
  all_nan.add({kNaN, kNaN, kNaN, 0.0});
  EXPECT_TRUE(decode_pointcloud2(all_nan.view(2.0)).points.empty());

  PointCloud2View empty;
  empty.stamp = 7.0;
  const LidarScan e = decode_pointcloud2(empty);
  EXPECT_TRUE(e.points.empty());
  EXPECT_DOUBLE_EQ(e.t_start, 7.0);
  EXPECT_DOUBLE_EQ(e.t_end, 7.0);
}

TEST(PointCloud2, UniformTimeFromAzimuthWhenAllowed) {
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}}, 12);
  // Clockwise from +x: azimuth 0, -90, 180, +90 degrees -> a quarter turn each.
  b.add({2, 0, 0});
  b.add({0, -2, 0});
  b.add({-2, 0, 0});
  b.add({0, 2, 0});
  EXPECT_THROW(decode_pointcloud2(b.view(1.0)), DecodeError);
  DecodeOptions opt;
  opt.uniform_time_if_missing = true;
  opt.scan_period = 0.1;
  const LidarScan s = decode_pointcloud2(b.view(1.0), opt);
  ASSERT_EQ(s.points.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.points[i].dt, 0.025 * i, 1e-6) << i;
  EXPECT_DOUBLE_EQ(s.t_start, 1.0);
  EXPECT_NEAR(s.t_end, 1.075, 1e-6);
}

/// Expects a DecodeError whose message contains `part`.
void expect_decode_error(const PointCloud2View& v, const std::string& part, const DecodeOptions& o = {}) {
  try {
    decode_pointcloud2(v, o);
    ADD_FAILURE() << "no DecodeError, expected '" << part << "'";
  } catch (const DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

CloudBuilder xyzt_cloud() {
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"time", 12, FLOAT32, 1}}, 16);
  b.add({1, 2, 3, 0.0});
  b.add({4, 5, 6, 0.05});
  return b;
}

TEST(PointCloud2, LayoutErrorsNameTheField) {
  {
    CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"time", 8, FLOAT32, 1}}, 12);
    b.add({1, 2, 0});
    expect_decode_error(b.view(0), "x, y and z");
  }
  {
    CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}}, 12);
    b.add({1, 2, 3});
    expect_decode_error(b.view(0), "time_policy: uniform");
  }
  {
    CloudBuilder b = xyzt_cloud();
    PointCloud2View v = b.view(0);
    v.fields[1].datatype = 9;
    expect_decode_error(v, "field 'y': unknown datatype 9");
    v.fields[1].datatype = 0;
    expect_decode_error(v, "field 'y': unknown datatype 0");
  }
  {
    CloudBuilder b = xyzt_cloud();
    PointCloud2View v = b.view(0);
    v.fields[3].offset = 13;  // time would end at byte 17 > point_step 16
    expect_decode_error(v, "field 'time': ends at byte 17, beyond point_step 16");
    v.fields[3].offset = 0xFFFFFFFFu;  // no 32-bit wrap-around
    expect_decode_error(v, "field 'time'");
  }
  {
    CloudBuilder b = xyzt_cloud();
    PointCloud2View v = b.view(0);
    v.row_step = 31;
    expect_decode_error(v, "row_step 31 < width * point_step = 32");
  }
  {
    CloudBuilder b = xyzt_cloud();
    PointCloud2View v = b.view(0);
    v.data_size = 31;
    expect_decode_error(v, "data size 31 < height * row_step = 32");
    v.data_size = 32;
    v.height = 2;
    expect_decode_error(v, "data size 32 < height * row_step = 64");
  }
  {
    CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"timestamp", 12, FLOAT64, 1}},
                   20);
    b.add({1, 2, 3, 100.0});
    b.add({1, 2, 3, 100.0 + 3600.0});  // an hour-long sweep: corrupt times
    expect_decode_error(b.view(0), "field 'timestamp'");
  }
  {
    CloudBuilder b = xyzt_cloud();
    expect_decode_error(b.view(kNaN), "header.stamp");
    expect_decode_error(b.view(1e97), "header.stamp");  // found by fuzz_pointcloud2 (corpus/crash_huge_stamp_uniform)
  }
}

TEST(PointCloud2, LuminarSplitSecondsAndNanoseconds) {
  // embag's Luminar layout: intensity @16, time_sec and time_nsec uint32 @20/24, laser_id uint16 @28; the header
  // stamps the sweep end. The split time is exact to the nanosecond (no float64 rounding near 1.6e9 s).
  CloudBuilder b({{"x", 0, FLOAT32, 1},
                  {"y", 4, FLOAT32, 1},
                  {"z", 8, FLOAT32, 1},
                  {"intensity", 16, FLOAT32, 1},
                  {"time_sec", 20, UINT32, 1},
                  {"time_nsec", 24, UINT32, 1},
                  {"laser_id", 28, UINT16, 1}},
                 32);
  // Point times 1583971569.927535642 s, then across the second boundary, then one earlier (not time-ordered).
  const double sec[] = {1583971569, 1583971570, 1583971569};
  const double nsec[] = {927535642, 15299642, 990000000};
  for (int i = 0; i < 3; ++i) {
    auto v = xyz_of(i);
    v.insert(v.end(), {3.0, sec[i], nsec[i], double(i + 4)});
    b.add(v);
  }
  const LidarScan s = decode_pointcloud2(b.view(1583971570.015299642));
  EXPECT_NEAR(s.t_start, 1583971569.927535642, 1e-6);
  EXPECT_NEAR(s.t_end - s.t_start, 0.087764, 1e-7);
  expect_point(s.points[0], 0, 0.0, 4, 3.0);
  expect_point(s.points[1], 1, 0.087764, 5, 3.0);
  expect_point(s.points[2], 2, 0.062464358, 6, 3.0);
  const TimeFieldInfo info = describe_time_field(b.view(0.0));
  EXPECT_EQ(info.name, "time_sec + time_nsec");
  EXPECT_EQ(info.reference, "absolute");
  EXPECT_EQ(info.unit, "s + ns");
}

TEST(PointCloud2, ConstantTimeFieldIsAnErrorUnderRequireAndUniformOtherwise) {
  // An Ouster-like cloud whose driver leaves t at 0 for every point: under require the error names the field
  // and suggests uniform; under uniform the points get the azimuth sweep (a quarter turn clockwise = period / 4).
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"t", 12, UINT32, 1}}, 16);
  for (int i = 0; i < 12; ++i) {
    const double a = -0.5 * M_PI * i / 11.0;  // from azimuth 0 to -90 degrees
    b.add({10.0 * std::cos(a), 10.0 * std::sin(a), 0.0, 0.0});
  }
  expect_decode_error(b.view(3.0), "field 't': every point has the same time");
  expect_decode_error(b.view(3.0), "time_policy: uniform");
  const LidarScan s = decode_pointcloud2(b.view(3.0), DecodeOptions{true, 0.1});
  ASSERT_EQ(s.points.size(), 12u);
  EXPECT_DOUBLE_EQ(s.t_start, 3.0);
  EXPECT_NEAR(s.points.back().dt, 0.025, 1e-6);
  EXPECT_NEAR(s.t_end, 3.025, 1e-6);
  // Fewer than 10 points with one time is a plausible tiny cloud, not a driver that fills zeros.
  CloudBuilder few({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"t", 12, UINT32, 1}}, 16);
  for (int i = 0; i < 3; ++i) few.add({1.0 + i, 0.0, 0.0, 5.0});
  EXPECT_EQ(decode_pointcloud2(few.view(1.0)).points.size(), 3u);
}

TEST(PointCloud2, DecodeIntoReusedScan) {
  CloudBuilder big = xyzt_cloud();
  big.add({7, 8, 9, 0.07});
  const PointCloud2View v3 = big.view(2.0);
  CloudBuilder small = xyzt_cloud();
  const PointCloud2View v2 = small.view(3.0);
  LidarScan scan;
  decode_pointcloud2(v3, {}, scan);
  ASSERT_EQ(scan.points.size(), 3u);
  const LidarPoint* buffer = scan.points.data();
  decode_pointcloud2(v2, {}, scan);
  ASSERT_EQ(scan.points.size(), 2u);
  EXPECT_EQ(scan.points.data(), buffer);  // no new allocation
  EXPECT_DOUBLE_EQ(scan.t_start, 3.0);
  EXPECT_NEAR(scan.t_end, 3.05, 1e-7);
  EXPECT_EQ(scan.points[1].p_L, Eigen::Vector3f(4, 5, 6));
  // A time beyond the sweep limit in the middle of the loop: the error leaves no partial scan behind.
  CloudBuilder bad = xyzt_cloud();
  bad.add({1, 1, 1, 50.0});
  EXPECT_THROW(decode_pointcloud2(bad.view(1.0), {}, scan), DecodeError);
  EXPECT_TRUE(scan.points.empty());
}

TEST(PointCloud2, DecodesThirtyThousandPointsCorrectlyAndReportsTheTime) {
  // A measurement, not a timed test: the time is printed for the report; what is asserted is the decoded values.
  CloudBuilder b({{"x", 0, FLOAT32, 1},
                  {"y", 4, FLOAT32, 1},
                  {"z", 8, FLOAT32, 1},
                  {"intensity", 12, FLOAT32, 1},
                  {"ring", 16, UINT16, 1},
                  {"timestamp", 18, FLOAT64, 1}},
                 26);
  const int n = 30000;
  for (int i = 0; i < n; ++i)
    b.add({std::cos(i * 1e-3), std::sin(i * 1e-3), 0.1 * (i % 32), 1.0, double(i % 32), 50.0 + i * 3e-6});
  const PointCloud2View v = b.view(50.0);
  const int reps = 50;
  size_t total = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  LidarScan scan;  // reused, as the ROS node can
  for (int r = 0; r < reps; ++r) {
    decode_pointcloud2(v, {}, scan);
    total += scan.points.size();
  }
  const double cpu_ms = 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / reps;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / reps;
  const auto t1 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) total += decode_pointcloud2(v).points.size();  // a new scan each time
  const double ms_new = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count() / reps;
  EXPECT_EQ(total, size_t(n) * reps * 2);
  // Every decoded value against what was written: x, y, z, intensity, ring, and the time relative to the earliest.
  ASSERT_EQ(scan.points.size(), size_t(n));
  EXPECT_NEAR(scan.t_start, 50.0, 1e-9);
  EXPECT_NEAR(scan.t_end, 50.0 + (n - 1) * 3e-6, 1e-7);
  for (int i = 0; i < n; i += 997) {
    const LidarPoint& p = scan.points[static_cast<size_t>(i)];
    EXPECT_EQ(p.p_L, Eigen::Vector3f(static_cast<float>(std::cos(i * 1e-3)), static_cast<float>(std::sin(i * 1e-3)),
                                     static_cast<float>(0.1 * (i % 32))));
    EXPECT_EQ(p.intensity, 1.0f);
    EXPECT_EQ(p.ring, i % 32);
    EXPECT_NEAR(p.dt, i * 3e-6, 2e-8);  // dt is a float
  }
  std::printf(
      "[ measure  ] decode_pointcloud2: %d points (XYZIRT float32/float64): %.3f ms wall (%.3f ms CPU) "
      "into a reused scan, %.3f ms wall into a new one\n",
      n, ms, cpu_ms, ms_new);
  RecordProperty("decode_30k_ms", std::to_string(ms));
}

}  // namespace
}  // namespace liuw::io
