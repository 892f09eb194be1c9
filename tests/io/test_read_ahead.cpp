// Read-ahead (io/read_ahead.hpp) against a sequential read: the same callbacks with the same values in the same
// order (messages, warnings, progress), the source's errors after what was read before them, the visitor's errors
// stopping the reading thread, and the queue bound. TSan runs this file (scripts/test.sh).
#include <gtest/gtest.h>
#ifdef LIUW_TEST_WITH_ROS1
#include <rosbag/bag.h>
#endif

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cloud_builder.hpp"
#include "liuw/io/read_ahead.hpp"
#include "liuw/io/sensor_writer.hpp"
#include "liuw/io/source.hpp"
#ifdef LIUW_TEST_WITH_ROS1
#include "liuw/io/bag_reader.hpp"
#include "liuw/io/ros_convert.hpp"
#endif
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

using namespace liuw::test;

/// Every callback as one line of text, in delivery order.
struct Log {
  std::vector<std::string> lines;
  BagVisitor visitor() {
    BagVisitor v;
    v.on_imu = [this](const ImuSample& s) { add("imu", s.t, s.gyro.z(), s.accel.x()); };
    v.on_scan = [this](LidarScan&& s) {
      std::ostringstream o;
      o << "scan " << s.t_start << " " << s.t_end << " " << s.points.size();
      for (const auto& p : s.points) o << " " << p.p_L.transpose() << " " << p.dt;
      lines.push_back(o.str());
    };
    v.on_wheel = [this](const WheelSample& s) { add("wheel", s.t, s.v_W.x(), s.yaw_rate); };
    v.on_uwb_range = [this](const UwbRange& s) { add("range", s.t, s.anchor_id, s.range); };
    v.on_uwb_position = [this](const UwbPosition& s) { add("pos", s.t, s.p_G_U.x(), s.p_G_U.y()); };
    v.on_progress = [this](double f) { add("progress", f, 0, 0); };
    return v;
  }
  std::function<void(const std::string&)> warnings() {
    return [this](const std::string& w) { lines.push_back("warning " + w); };
  }
  void add(const char* what, double a, double b, double c) {
    std::ostringstream o;
    o.precision(17);
    o << what << " " << a << " " << b << " " << c;
    lines.push_back(o.str());
  }
};

/// A source of n steps, each an IMU sample, every 10th a scan of `points` points, every 7th a warning, every
/// 3rd a wheel sample, with progress; throws a BagError after the last step when `fail_at_end`.
struct FakeSource {
  int steps = 1000;
  size_t points = 1000;
  bool fail_at_end = false;
  std::function<void(const std::string&)> on_warning;
  std::atomic<int> scans_made{0};

  BagSummary read(const BagVisitor& v) {
    BagSummary sum;
    for (int i = 0; i < steps; ++i) {
      ImuSample s;
      s.t = 0.005 * i;
      if (s.t < v.t_from || s.t > v.t_to) continue;  // the visitor's time window, as every io::Source keeps it
      s.accel.x() = i;
      if (v.on_imu) v.on_imu(s);
      ++sum.imu;
      if (i % 3 == 0 && v.on_wheel) {
        WheelSample w;
        w.t = s.t;
        w.v_W.x() = 0.1 * i;
        v.on_wheel(w);
      }
      if (i % 7 == 0 && on_warning) on_warning("step " + std::to_string(i));
      if (i % 10 == 0) {
        LidarScan scan;
        scan.t_start = s.t;
        scan.t_end = s.t + 0.1;
        scan.points.resize(points);
        for (size_t k = 0; k < points; ++k) scan.points[k].p_L.x() = static_cast<float>(i + k);
        ++scans_made;
        if (v.on_scan) v.on_scan(std::move(scan));
        ++sum.scans;
      }
      if (v.on_progress) v.on_progress(static_cast<double>(i) / steps);
    }
    if (fail_at_end) throw BagError("fake: truncated after " + std::to_string(steps) + " steps");
    return sum;
  }
};

TEST(ReadAhead, SameSequenceAsSequentialRead) {
  for (const size_t max_bytes : {size_t{1}, size_t{100000}, size_t{2} << 20}) {
    FakeSource src;
    Log seq, ahead;
    src.on_warning = seq.warnings();
    const BagSummary s1 = src.read(seq.visitor());
    src.on_warning = ahead.warnings();
    ReadAheadOptions opt;
    opt.max_queued_bytes = max_bytes;
    const BagSummary s2 = read_ahead(src, ahead.visitor(), opt);
    EXPECT_EQ(s1.imu, s2.imu);
    EXPECT_EQ(s1.scans, s2.scans);
    ASSERT_EQ(seq.lines.size(), ahead.lines.size()) << max_bytes;
    for (size_t i = 0; i < seq.lines.size(); ++i) ASSERT_EQ(seq.lines[i], ahead.lines[i]) << i;
    // The hook is the consumer's again afterwards.
    src.on_warning("after");
    EXPECT_EQ(ahead.lines.back(), "warning after");
  }
}

TEST(ReadAhead, PassesTheTimeWindowToTheSource) {
  FakeSource src;
  Log seq, ahead, all;
  BagVisitor v_seq = seq.visitor(), v_ahead = ahead.visitor();
  v_seq.t_from = v_ahead.t_from = 0.9975;  // steps 200 .. 400 of 1000 (the bounds midway between steps)
  v_seq.t_to = v_ahead.t_to = 2.0025;
  const BagSummary s1 = src.read(v_seq);
  const BagSummary s2 = read_ahead(src, v_ahead);
  const BagSummary s3 = src.read(all.visitor());
  EXPECT_EQ(s1.imu, 201u);  // 0.005 s steps
  EXPECT_EQ(s2.imu, s1.imu);
  EXPECT_EQ(s3.imu, 1000u);
  ASSERT_EQ(seq.lines.size(), ahead.lines.size());
  for (size_t i = 0; i < seq.lines.size(); ++i) ASSERT_EQ(seq.lines[i], ahead.lines[i]) << i;
}

TEST(ReadAhead, QueueIsBoundedByBytes) {
  FakeSource src;
  src.points = 20000;  // 480 kB per scan
  ReadAheadOptions opt;
  opt.max_queued_bytes = 1'200'000;  // two scans
  int consumed = 0, worst_lead = 0;
  bool ran_ahead = false;
  BagVisitor v;
  v.on_scan = [&](LidarScan&&) {
    ++consumed;
    if (consumed == 1) {  // wait (at most 20 s) until the reader has filled the queue: it reads ahead
      for (int i = 0; i < 20000 && src.scans_made.load() - consumed < 2; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ran_ahead = src.scans_made.load() - consumed >= 2;
    }
    worst_lead = std::max(worst_lead, src.scans_made.load() - consumed);
  };
  read_ahead(src, v, opt);
  EXPECT_EQ(consumed, 100);
  EXPECT_TRUE(ran_ahead);
  // At most two scans queued, one being built by the reader and the one being consumed.
  EXPECT_LE(worst_lead, 3);
}

TEST(ReadAhead, SourceErrorComesAfterEverythingReadBeforeIt) {
  FakeSource src;
  src.fail_at_end = true;
  Log seq, ahead;
  src.on_warning = seq.warnings();
  EXPECT_THROW(src.read(seq.visitor()), BagError);
  src.on_warning = ahead.warnings();
  try {
    read_ahead(src, ahead.visitor());
    ADD_FAILURE() << "no BagError";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated after 1000 steps"), std::string::npos) << e.what();
  }
  EXPECT_EQ(seq.lines, ahead.lines);
}

TEST(ReadAhead, VisitorErrorStopsTheReader) {
  FakeSource src;
  src.steps = 100000;
  src.points = 10000;
  int scans = 0;
  BagVisitor v;
  v.on_scan = [&](LidarScan&&) {
    if (++scans == 5) throw std::runtime_error("consumer failed");
  };
  try {
    read_ahead(src, v);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "consumer failed");
  }
  EXPECT_EQ(scans, 5);
  EXPECT_LT(src.scans_made.load(), 100);  // stopped, not read to the end (10,000 scans)
}

// ---- an MCAP file through open_source, with a time window (also in builds without ROS1) ----

std::vector<std::string> read_source(const std::string& path, bool ahead, double t_from, double t_to) {
  Log log;
  const std::unique_ptr<Source> src = open_source(path, TopicsConfig{}, LidarConfig{});
  src->on_warning = log.warnings();
  BagVisitor v = log.visitor();
  v.t_from = t_from;
  v.t_to = t_to;
  if (ahead) {
    read_ahead(*src, v);
  } else {
    src->read(v);
  }
  return log.lines;
}

TEST(ReadAhead, McapSourceWithATimeWindow) {
  TempDir dir;
  WriterOptions opt;
  opt.format = BagFormat::kMcap;
  opt.chunk_bytes = 8192;  // many chunks: the window is seeked through the chunk index
  {
    const std::unique_ptr<SensorWriter> w = open_writer(dir.file("a.mcap"), opt);
    for (int i = 0; i < 1500; ++i) {
      ImuSample s;
      s.t = 1.0 + 0.005 * i;
      s.gyro.z() = 0.1;
      s.accel = Eigen::Vector3d(0.001 * i, 0.0, 9.81);
      w->write_imu(s);
      if (i % 20 == 0) {
        LidarScan scan;
        scan.t_start = s.t;
        for (int k = 0; k < 300; ++k) {
          LidarPoint p;
          p.p_L = Eigen::Vector3f(1.0f + k, 2.0f - 0.1f * k, 3.0f);
          p.dt = 0.0001f * k;
          scan.points.push_back(p);
        }
        scan.t_end = scan.t_start + scan.points.back().dt;
        w->write_scan(scan);
      }
    }
    w->close();
  }
  const double inf = std::numeric_limits<double>::infinity();
  const auto all = read_source(dir.file("a.mcap"), false, -inf, inf);
  EXPECT_GT(all.size(), 1500u);
  EXPECT_EQ(read_source(dir.file("a.mcap"), true, -inf, inf), all);
  const auto window = read_source(dir.file("a.mcap"), false, 3.0025, 5.0025);  // 400 IMU samples, 20 scans
  EXPECT_GT(window.size(), 400u);
  EXPECT_LT(window.size(), all.size() / 2);
  EXPECT_EQ(read_source(dir.file("a.mcap"), true, 3.0025, 5.0025), window);
}

#ifdef LIUW_TEST_WITH_ROS1
// ---- a real bag through BagReader: sequential and read-ahead agree, also on a truncated bag ----

sensor_msgs::Imu imu(double t, double gz) {
  sensor_msgs::Imu m;
  m.header.stamp = ros::Time(t);
  m.angular_velocity.z = gz;
  m.linear_acceleration.x = t;
  m.linear_acceleration.z = 9.81;
  return m;
}

sensor_msgs::PointCloud2 cloud(double t, int n) {
  CloudBuilder b({{"x", 0, FLOAT32, 1}, {"y", 4, FLOAT32, 1}, {"z", 8, FLOAT32, 1}, {"time", 12, FLOAT32, 1}}, 16);
  for (int i = 0; i < n; ++i) b.add({1.0 + i, 2.0 - 0.1 * i, 3.0, 0.0001 * i});
  const PointCloud2View v = b.view(t);
  sensor_msgs::PointCloud2 m;
  m.header.stamp = ros::Time(t);
  m.height = v.height;
  m.width = v.width;
  m.point_step = v.point_step;
  m.row_step = v.row_step;
  for (const auto& f : v.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    m.fields.push_back(pf);
  }
  m.data.assign(v.data, v.data + v.data_size);
  return m;
}

std::vector<std::string> read_bag(const std::string& path, bool ahead, bool expect_error) {
  const TopicsConfig topics;
  Log log;
  try {
    BagReader reader(path, topics, LidarConfig{});
    reader.on_warning = log.warnings();
    if (ahead) {
      read_ahead(reader, log.visitor());
    } else {
      reader.read(log.visitor());
    }
    EXPECT_FALSE(expect_error) << path;
  } catch (const BagError& e) {
    EXPECT_TRUE(expect_error) << e.what();
    log.lines.push_back(std::string("error ") + e.what());
  }
  return log.lines;
}

TEST(ReadAhead, RealBagFullAndTruncated) {
  TempDir dir;
  const TopicsConfig t;
  {
    rosbag::Bag bag(dir.file("a.bag"), rosbag::bagmode::Write);
    bag.setChunkThreshold(8192);
    for (int i = 0; i < 1500; ++i) {
      const double ti = 1.0 + 0.005 * i;
      // Every 100th IMU message is not finite: skipped with a warning.
      bag.write(t.imu, ros::Time(ti), imu(ti, i % 100 == 50 ? std::numeric_limits<double>::quiet_NaN() : 0.1));
      if (i % 20 == 0) bag.write(t.lidar, ros::Time(ti), cloud(ti, 300));
    }
  }
  const auto seq = read_bag(dir.file("a.bag"), false, false);
  EXPECT_GT(seq.size(), 1500u);
  EXPECT_EQ(read_bag(dir.file("a.bag"), true, false), seq);
  std::filesystem::copy_file(dir.file("a.bag"), dir.file("cut.bag"));
  std::filesystem::resize_file(dir.file("cut.bag"), std::filesystem::file_size(dir.file("a.bag")) * 2 / 3);
  const auto cut = read_bag(dir.file("cut.bag"), false, true);
  EXPECT_GT(cut.size(), 500u);
  EXPECT_EQ(read_bag(dir.file("cut.bag"), true, true), cut);
}

#endif  // LIUW_TEST_WITH_ROS1

}  // namespace
}  // namespace liuw::io
