// The MCAP reader on files built record by record (mcap_builder.hpp) and on files of liuw's own writer: every
// layout the specification allows, and every cut, corrupt or unknown part giving a clean error or warning.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "container.hpp"
#include "liuw/io/sensor_writer.hpp"
#include "liuw/io/source.hpp"
#include "mcap_builder.hpp"
#include "msg_decode.hpp"
#include "msg_encode.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

using detail::Wire;
using test::Bytes;
using test::McapBuilder;

constexpr uint64_t kT0 = 1700000000000000000ull;  ///< [ns]

std::vector<uint8_t> imu_cdr(uint64_t ns, Wire wire = Wire::kCdr) {
  detail::WireWriter w(wire);
  ImuSample s;
  s.t = static_cast<double>(ns / 1000000000ull) + 1e-9 * static_cast<double>(ns % 1000000000ull);
  s.accel = {static_cast<double>(ns - kT0) * 1e-9, 0.0, 9.81};  // the message's own time offset, to check order
  detail::encode_imu(w, s, 0, "imu_link");
  return w.bytes();
}

Bytes imu_schema_and_channel() {
  Bytes b;
  McapBuilder::record(
      b, 0x03,
      McapBuilder::schema(1, "sensor_msgs/msg/Imu", "ros2msg", detail::definition_of("sensor_msgs/Imu", Wire::kCdr)));
  McapBuilder::record(b, 0x04, McapBuilder::channel(1, 1, "/imu/data", "cdr"));
  return b;
}

/// Records of `n` IMU messages at kT0 + (first + i) * 10 ms.
Bytes imu_messages(int first, int n) {
  Bytes b;
  for (int i = first; i < first + n; ++i) {
    const uint64_t t = kT0 + 10000000ull * static_cast<uint64_t>(i);
    McapBuilder::record(b, 0x05, McapBuilder::message(1, t, imu_cdr(t)));
  }
  return b;
}

uint64_t at(int i) {
  return kT0 + 10000000ull * static_cast<uint64_t>(i);
}

/// The accel.x of every message read: the time offset [s] the message was written with, in delivery order.
std::vector<double> read_offsets(const std::string& path, std::vector<std::string>* warnings = nullptr,
                                 const detail::TimeWindow& window = {}) {
  std::vector<double> out;
  auto c = detail::open_mcap(path);
  c->on_warning = [&](const std::string& w) {
    if (warnings) warnings->push_back(w);
  };
  c->read({}, window, [&](const detail::RawMessage& m) {
    detail::WireReader r = detail::WireReader::make(m.wire, m.data, m.size);
    out.push_back(detail::decode_imu(r).accel.x());
  });
  return out;
}

std::vector<double> offsets(int first, int n) {
  std::vector<double> v;
  for (int i = first; i < first + n; ++i) v.push_back(0.01 * i);
  return v;
}

void expect_near(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << i;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Mcap, UnchunkedWithoutSummary) {
  test::TempDir dir;
  McapBuilder m;
  m.add(0x03,
        McapBuilder::schema(1, "sensor_msgs/msg/Imu", "ros2msg", detail::definition_of("sensor_msgs/Imu", Wire::kCdr)));
  m.add(0x04, McapBuilder::channel(1, 1, "/imu/data", "cdr"));
  for (int i = 0; i < 3; ++i) m.add(0x05, McapBuilder::message(1, at(i), imu_cdr(at(i))));
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("a.mcap"));
  const auto c = detail::open_mcap(dir.file("a.mcap"));
  EXPECT_FALSE(c->info().indexed);
  EXPECT_TRUE(has(c->info().details, "no summary section")) << c->info().details;
  ASSERT_EQ(c->info().topics.size(), 1u);
  EXPECT_EQ(c->info().topics[0].count, 3u);
  EXPECT_EQ(c->info().topics[0].type, "sensor_msgs/msg/Imu");
  EXPECT_NEAR(c->info().t_end - c->info().t_begin, 0.02, 1e-6);  // doubles near 1.7e9 s
  expect_near(read_offsets(dir.file("a.mcap")), offsets(0, 3));
}

TEST(Mcap, ChunksOfEveryCompressionWithPaddingAttachmentsAndMetadataBetween) {
  test::TempDir dir;
  McapBuilder m;
  Bytes first = imu_schema_and_channel();
  // Records inside the chunk may carry fields of later format versions: a padded channel record.
  McapBuilder::record(first, 0x04, McapBuilder::channel(2, 1, "/imu/other", "cdr"), 7);
  first.raw(imu_messages(0, 3).b);
  m.chunk(first, at(0), at(2), "", 0, 11);  // 11 unknown bytes after the records field
  Bytes index;
  index.put<uint16_t>(1).put<uint32_t>(0);
  m.add(0x07, index);  // an (empty) message index after the chunk
  Bytes attachment;
  attachment.put<uint64_t>(at(2)).put<uint64_t>(0).str("calib.yaml").str("text/yaml");
  attachment.put<uint64_t>(5).raw({'a', ':', ' ', '1', '\n'}).put<uint32_t>(0);
  m.add(0x09, attachment);
  Bytes metadata;
  metadata.str("robot").put<uint32_t>(4 + 2 + 4 + 3).str("id").str("r42");
  m.add(0x0C, metadata, 3);
  m.chunk(imu_messages(3, 3), at(3), at(5), "zstd");
  m.add(0x0C, metadata);
  m.chunk(imu_messages(6, 3), at(6), at(8), "lz4");
  m.data_end();
  const std::map<uint16_t, uint64_t> counts = {{1, 9}, {2, 0}};
  Bytes sc = imu_schema_and_channel();
  McapBuilder::record(sc, 0x04, McapBuilder::channel(2, 1, "/imu/other", "cdr"));
  m.summary(sc, &counts, true, at(0), at(8));
  McapBuilder::save(m.finish(), dir.file("b.mcap"));
  const auto c = detail::open_mcap(dir.file("b.mcap"));
  EXPECT_TRUE(c->info().indexed);
  EXPECT_TRUE(has(c->info().details, "summary section with chunk index")) << c->info().details;
  EXPECT_TRUE(has(c->info().details, "uncompressed x 1, lz4 x 1, zstd x 1")) << c->info().details;
  EXPECT_FALSE(c->info().truncated);
  expect_near(read_offsets(dir.file("b.mcap")), offsets(0, 9));
}

TEST(Mcap, SummaryWithoutStatisticsIsScanned) {
  test::TempDir dir;
  McapBuilder m;
  Bytes first = imu_schema_and_channel();
  first.raw(imu_messages(0, 2).b);
  m.chunk(first, at(0), at(1), "zstd");
  m.chunk(imu_messages(2, 2), at(2), at(3), "");
  m.data_end();
  m.summary(imu_schema_and_channel(), nullptr, false, 0, 0);  // schemas and channels only: no chunk index
  McapBuilder::save(m.finish(), dir.file("c.mcap"));
  const auto c = detail::open_mcap(dir.file("c.mcap"));
  EXPECT_FALSE(c->info().indexed);
  EXPECT_TRUE(has(c->info().details, "without chunk index")) << c->info().details;
  EXPECT_EQ(c->info().topics.at(0).count, 4u);
  expect_near(read_offsets(dir.file("c.mcap")), offsets(0, 4));
}

TEST(Mcap, OverlappingChunksAreDeliveredInTimeOrder) {
  test::TempDir dir;
  McapBuilder m;
  auto msgs = [](std::vector<int> idx) {
    Bytes b;
    for (int i : idx) McapBuilder::record(b, 0x05, McapBuilder::message(1, at(i), imu_cdr(at(i))));
    return b;
  };
  Bytes first = imu_schema_and_channel();
  first.raw(msgs({0, 4, 2}).b);  // not sorted inside the chunk either
  m.chunk(first, at(0), at(4), "");
  m.chunk(msgs({1, 3, 6}), at(1), at(6), "lz4");
  m.chunk(msgs({5, 7}), at(5), at(7), "zstd");
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("d.mcap"));
  expect_near(read_offsets(dir.file("d.mcap")), offsets(0, 8));
}

TEST(Mcap, CutAnywhereDeliversWhatCameBeforeThenFailsNamingTheFile) {
  test::TempDir dir;
  McapBuilder m;
  Bytes first = imu_schema_and_channel();
  first.raw(imu_messages(0, 3).b);
  m.chunk(first, at(0), at(2), "");
  m.chunk(imu_messages(3, 3), at(3), at(5), "zstd");
  m.chunk(imu_messages(6, 3), at(6), at(8), "");
  m.data_end();
  m.summary(imu_schema_and_channel(), nullptr, true, 0, 0);
  const std::vector<uint8_t> full = m.finish();
  const std::vector<double> all = offsets(0, 9);
  size_t tries = 0, opened = 0, partial = 0;
  for (size_t n = 1; n < full.size(); n += 7) {
    ++tries;  // every 7th byte: record headers, fields and chunk data alike
    const std::string path = dir.file("cut.mcap");
    McapBuilder::save(std::vector<uint8_t>(full.begin(), full.begin() + static_cast<long>(n)), path);
    std::vector<double> got;
    try {
      auto c = detail::open_mcap(path);
      ++opened;
      c->read({}, detail::TimeWindow{}, [&](const detail::RawMessage& msg) {
        detail::WireReader r = detail::WireReader::make(msg.wire, msg.data, msg.size);
        got.push_back(detail::decode_imu(r).accel.x());
      });
      ADD_FAILURE() << "a file cut at byte " << n << " of " << full.size() << " read without an error";
    } catch (const BagError& e) {
      EXPECT_TRUE(has(e.what(), path)) << e.what();
      ASSERT_LE(got.size(), all.size());
      for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], all[i], 1e-12) << "cut at " << n;
      if (!got.empty()) ++partial;
    }
  }
  EXPECT_GT(opened, tries / 2);
  EXPECT_GT(partial, tries / 3);
}

TEST(Mcap, UnknownCompressionNamesTheChunk) {
  test::TempDir dir;
  McapBuilder m;
  Bytes first = imu_schema_and_channel();
  first.raw(imu_messages(0, 2).b);
  m.chunk(first, at(0), at(1), "");
  const uint64_t bad = m.chunk(imu_messages(2, 2), at(2), at(3), "brotli");
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("e.mcap"));
  std::vector<double> got;
  try {
    auto c = detail::open_mcap(dir.file("e.mcap"));
    c->read({}, detail::TimeWindow{}, [&](const detail::RawMessage&) { got.push_back(0); });
    ADD_FAILURE() << "no error";
  } catch (const BagError& e) {
    EXPECT_TRUE(has(e.what(), dir.file("e.mcap"))) << e.what();
    EXPECT_TRUE(has(e.what(), "chunk at byte " + std::to_string(bad))) << e.what();
    EXPECT_TRUE(has(e.what(), "'brotli'")) << e.what();
  }
}

TEST(Mcap, ChunkFailingItsCrcIsSkippedWithAWarning) {
  test::TempDir dir;
  McapBuilder m;
  Bytes first = imu_schema_and_channel();
  first.raw(imu_messages(0, 2).b);
  m.chunk(first, at(0), at(1), "");
  const uint64_t bad = m.chunk(imu_messages(2, 2), at(2), at(3), "zstd", 1);
  m.chunk(imu_messages(4, 2), at(4), at(5), "lz4");
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("f.mcap"));
  std::vector<std::string> warnings;
  const std::vector<double> got = read_offsets(dir.file("f.mcap"), &warnings);
  expect_near(got, {0.0, 0.01, 0.04, 0.05});
  // Without a summary the file is scanned at open: the problem is found then (notes) or while reading (warnings).
  const auto again = detail::open_mcap(dir.file("f.mcap"));
  for (const std::string& n : again->info().notes) warnings.push_back(n);
  bool named = false;
  for (const auto& w : warnings) named = named || (has(w, "chunk at byte " + std::to_string(bad)) && has(w, "CRC"));
  EXPECT_TRUE(named);
}

// A time window: with a chunk index only the chunks overlapping it are read (a corrupt chunk outside it is never
// decompressed, so it gives no warning); without one the file is read and filtered. Both ends are included.
TEST(Mcap, TimeWindowReadsOnlyTheChunksAndMessagesInIt) {
  test::TempDir dir;
  auto build = [&](bool summary) {
    McapBuilder m;
    Bytes first = imu_schema_and_channel();
    first.raw(imu_messages(0, 3).b);
    m.chunk(first, at(0), at(2), "");
    m.chunk(imu_messages(3, 3), at(3), at(5), "zstd");
    const uint64_t bad = m.chunk(imu_messages(6, 3), at(6), at(8), "lz4", 1);  // fails its CRC
    m.data_end();
    const std::map<uint16_t, uint64_t> counts = {{1, 9}};
    if (summary) m.summary(imu_schema_and_channel(), &counts, true, at(0), at(8));
    McapBuilder::save(m.finish(), dir.file(summary ? "indexed.mcap" : "plain.mcap"));
    return bad;
  };
  const auto sec = [](uint64_t ns) {  // as every reader computes a message's time
    return static_cast<double>(ns / 1000000000ull) + 1e-9 * static_cast<double>(ns % 1000000000ull);
  };
  const uint64_t bad = build(true);
  build(false);
  auto crc_warned = [&](const std::vector<std::string>& w) {
    return std::any_of(w.begin(), w.end(), [&](const std::string& s) {
      return has(s, "chunk at byte " + std::to_string(bad)) && has(s, "CRC");
    });
  };
  std::vector<std::string> warnings;
  const std::vector<double> all = read_offsets(dir.file("indexed.mcap"), &warnings);
  expect_near(all, offsets(0, 6));
  EXPECT_TRUE(crc_warned(warnings));  // the whole file: the corrupt chunk is found
  warnings.clear();
  const detail::TimeWindow window{sec(at(1)), sec(at(4))};
  expect_near(read_offsets(dir.file("indexed.mcap"), &warnings, window), offsets(1, 4));
  EXPECT_FALSE(crc_warned(warnings)) << "the chunk outside the window was read";
  // Without a summary the file was scanned at open (which found the corrupt chunk); the read filters.
  expect_near(read_offsets(dir.file("plain.mcap"), nullptr, window), offsets(1, 4));
  // A window holding no message, and one past the end.
  EXPECT_TRUE(read_offsets(dir.file("indexed.mcap"), nullptr, {sec(at(2)) + 0.001, sec(at(3)) - 0.001}).empty());
  EXPECT_TRUE(read_offsets(dir.file("indexed.mcap"), nullptr, {sec(at(9)), sec(at(9)) + 1.0}).empty());
  EXPECT_TRUE(read_offsets(dir.file("plain.mcap"), nullptr, {sec(at(9)), sec(at(9)) + 1.0}).empty());
}

TEST(Mcap, Ros1EncodedChannels) {
  test::TempDir dir;
  McapBuilder m;
  Bytes first;
  McapBuilder::record(first, 0x03, McapBuilder::schema(1, "sensor_msgs/Imu", "ros1msg", "Header header\n"));
  McapBuilder::record(first, 0x04, McapBuilder::channel(1, 1, "/imu/data", "ros1"));
  for (int i = 0; i < 2; ++i)
    McapBuilder::record(first, 0x05, McapBuilder::message(1, at(i), imu_cdr(at(i), Wire::kRos1)));
  m.chunk(first, at(0), at(1), "lz4");
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("g.mcap"));
  expect_near(read_offsets(dir.file("g.mcap")), offsets(0, 2));
}

/// An MCAP with the default topics of a config: one cloud, and the IMU messages `imu` (bytes).
std::string small_bag(const test::TempDir& dir, const std::vector<std::vector<uint8_t>>& imu,
                      const std::string& cloud_encoding = "cdr") {
  McapBuilder m;
  Bytes first = imu_schema_and_channel();
  McapBuilder::record(first, 0x03,
                      McapBuilder::schema(2, "sensor_msgs/msg/PointCloud2", "ros2msg",
                                          detail::definition_of("sensor_msgs/PointCloud2", Wire::kCdr)));
  McapBuilder::record(first, 0x04, McapBuilder::channel(2, 2, "/rslidar_points", cloud_encoding));
  LidarScan scan;
  scan.t_start = 1700000000.0;
  scan.points.resize(10);
  for (size_t i = 0; i < scan.points.size(); ++i) scan.points[i].dt = 0.001f * static_cast<float>(i);
  detail::WireWriter w(Wire::kCdr);
  detail::encode_cloud(w, scan, CloudLayout::kRobosense, 0, "rslidar");
  McapBuilder::record(first, 0x05, McapBuilder::message(2, at(0), w.bytes()));
  for (size_t i = 0; i < imu.size(); ++i)
    McapBuilder::record(first, 0x05, McapBuilder::message(1, at(1 + static_cast<int>(i)), imu[i]));
  m.chunk(first, at(0), at(static_cast<int>(imu.size())), "zstd");
  m.data_end();
  McapBuilder::save(m.finish(), dir.file("s.mcap"));
  return dir.file("s.mcap");
}

TEST(Mcap, CdrMessageShorterThanItsFieldsIsSkippedNamingFileTopicAndRecord) {
  test::TempDir dir;
  std::vector<uint8_t> cut = imu_cdr(at(2));
  cut.resize(40);
  const std::string path = small_bag(dir, {imu_cdr(at(1)), cut, imu_cdr(at(3))});
  TopicsConfig topics;
  topics.wheel.clear(), topics.uwb_range.clear(), topics.uwb_position.clear();
  auto src = open_source(path, topics, LidarConfig{});
  std::vector<std::string> warnings;
  src->on_warning = [&](const std::string& w) { warnings.push_back(w); };
  size_t imu = 0, scans = 0;
  BagVisitor v;
  v.on_imu = [&](const ImuSample&) { ++imu; };
  v.on_scan = [&](LidarScan&&) { ++scans; };
  const BagSummary s = src->read(v);
  EXPECT_EQ(imu, 2u);
  EXPECT_EQ(scans, 1u);
  EXPECT_EQ(s.skipped, 1u);
  ASSERT_EQ(warnings.size(), 1u);
  const std::string& w = warnings[0];
  EXPECT_TRUE(has(w, path) && has(w, "/imu/data") && has(w, "message 3 of the chunk at byte") && has(w, "skipped") &&
              has(w, "message ends at byte 40"))
      << w;
}

TEST(Mcap, TopicsOfAnotherEncodingAreRefused) {
  test::TempDir dir;
  const std::string path = small_bag(dir, {imu_cdr(at(1))}, "json");
  TopicsConfig topics;
  topics.wheel.clear(), topics.uwb_range.clear(), topics.uwb_position.clear();
  try {
    open_source(path, topics, LidarConfig{});
    ADD_FAILURE() << "no error";
  } catch (const BagError& e) {
    EXPECT_TRUE(has(e.what(), "'/rslidar_points' is serialised as 'json'")) << e.what();
  }
}

TEST(Mcap, WriterRoundTripInEveryCompression) {
  for (const McapCompression c : {McapCompression::kZstd, McapCompression::kLz4, McapCompression::kNone}) {
    test::TempDir dir;
    WriterOptions o;
    o.format = BagFormat::kMcap;
    o.compression = c;
    o.chunk_bytes = 4096;  // many chunks
    {
      auto w = open_writer(dir.file("w.mcap"), o);
      for (int i = 0; i < 50; ++i) {
        ImuSample s;
        s.t = 1700000000.0 + 0.005 * i;
        s.gyro = {0.001 * i, 0.0, 0.0};
        w->write_imu(s);
        if (i % 10 == 0) {
          LidarScan scan;
          scan.t_start = s.t;
          for (int k = 0; k < 100; ++k) {
            LidarPoint p;
            p.p_L = Eigen::Vector3f(1.0f + k, 0.5f, 0.0f);
            p.dt = 0.0005f * k;
            scan.points.push_back(p);
          }
          w->write_scan(scan);
        }
        if (i % 5 == 0) {
          UwbRange r;
          r.t = s.t;
          r.anchor_id = 100 + i;
          r.range = 3.0;
          w->write_uwb_range(r);
        }
      }
      w->close();
    }
    TopicsConfig topics;
    topics.wheel.clear(), topics.uwb_position.clear();
    auto src = open_source(dir.file("w.mcap"), topics, LidarConfig{});
    EXPECT_TRUE(has(src->info().details, "summary section with chunk index")) << src->info().details;
    std::vector<double> gyro;
    size_t scans = 0, ranges = 0;
    BagVisitor v;
    v.on_imu = [&](const ImuSample& s) { gyro.push_back(s.gyro.x()); };
    v.on_scan = [&](LidarScan&& s) {
      EXPECT_EQ(s.points.size(), 100u);
      EXPECT_NEAR(s.points[99].dt, 0.0495, 1e-7);
      ++scans;
    };
    v.on_uwb_range = [&](const UwbRange&) { ++ranges; };
    src->read(v);
    ASSERT_EQ(gyro.size(), 50u);
    for (int i = 0; i < 50; ++i) EXPECT_EQ(gyro[static_cast<size_t>(i)], 0.001 * i);
    EXPECT_EQ(scans, 5u);
    EXPECT_EQ(ranges, 10u);
  }
}

}  // namespace
}  // namespace liuw::io
