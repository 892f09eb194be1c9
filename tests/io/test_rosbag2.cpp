// rosbag2 sqlite3 bags: liuw's writer read back as a folder and as a .db3 file, messages compressed one by one,
// and every bad folder, metadata.yaml and database giving a clean error naming the file and the record.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <zstd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "liuw/io/sensor_writer.hpp"
#include "liuw/io/source.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string text(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  return text;
}

/// A rosbag2 folder `dir/name` of 20 IMU samples, 2 clouds and 4 ranges, from liuw's writer.
std::string write_bag(const test::TempDir& dir, const std::string& name = "bag") {
  WriterOptions o;
  o.format = BagFormat::kDb3;
  auto w = open_writer(dir.file(name), o);
  for (int i = 0; i < 20; ++i) {
    ImuSample s;
    s.t = 1700000000.0 + 0.005 * i;
    s.accel = {0.1 * i, 0.0, 9.81};
    w->write_imu(s);
    if (i % 10 == 0) {
      LidarScan scan;
      scan.t_start = s.t;
      for (int k = 0; k < 30; ++k) {
        LidarPoint p;
        p.p_L = Eigen::Vector3f(2.0f, 0.1f * k, 0.0f);
        p.dt = 0.001f * k;
        scan.points.push_back(p);
      }
      w->write_scan(scan);
    }
    if (i % 5 == 0) {
      UwbRange r;
      r.t = s.t;
      r.anchor_id = 7;
      r.range = 2.5;
      w->write_uwb_range(r);
    }
  }
  w->close();
  return dir.file(name);
}

TopicsConfig topics_without_wheel() {
  TopicsConfig t;
  t.wheel.clear();
  t.uwb_position.clear();
  return t;
}

struct Read {
  std::vector<double> accel_x;
  size_t scans = 0, ranges = 0;
  std::vector<std::string> warnings;
  BagSummary summary;
};

Read read_all(const std::string& path) {
  auto src = open_source(path, topics_without_wheel(), LidarConfig{});
  Read out;
  src->on_warning = [&](const std::string& w) { out.warnings.push_back(w); };
  BagVisitor v;
  v.on_imu = [&](const ImuSample& s) { out.accel_x.push_back(s.accel.x()); };
  v.on_scan = [&](LidarScan&& s) {
    EXPECT_EQ(s.points.size(), 30u);
    ++out.scans;
  };
  v.on_uwb_range = [&](const UwbRange& r) {
    EXPECT_EQ(r.anchor_id, 7);
    ++out.ranges;
  };
  out.summary = src->read(v);
  return out;
}

void expect_bag_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no BagError";
  } catch (const BagError& e) {
    for (const auto& p : parts) EXPECT_TRUE(has(e.what(), p)) << "'" << p << "' not in: " << e.what();
  }
}

TEST(Rosbag2, WriterFolderAndItsDb3ReadTheSame) {
  test::TempDir dir;
  const std::string folder = write_bag(dir);
  EXPECT_TRUE(fs::exists(fs::path(folder) / "metadata.yaml"));
  EXPECT_TRUE(fs::exists(fs::path(folder) / "bag_0.db3"));
  for (const std::string& path : {folder, folder + "/bag_0.db3"}) {
    SCOPED_TRACE(path);
    auto src = open_source(path, topics_without_wheel(), LidarConfig{});
    EXPECT_EQ(src->info().format, "rosbag2 sqlite3");
    EXPECT_TRUE(has(src->info().details, "schema version 4")) << src->info().details;
    EXPECT_TRUE(has(src->info().details, "message definitions stored for 3 types")) << src->info().details;
    EXPECT_TRUE(has(src->info().details, "metadata.yaml version 5")) << src->info().details;
    EXPECT_NEAR(src->duration(), 0.095, 1e-6);  // doubles near 1.7e9 s
    const Read r = read_all(path);
    ASSERT_EQ(r.accel_x.size(), 20u);
    for (size_t i = 0; i < 20; ++i) EXPECT_EQ(r.accel_x[i], 0.1 * static_cast<double>(i));
    EXPECT_EQ(r.scans, 2u);
    EXPECT_EQ(r.ranges, 4u);
    EXPECT_TRUE(r.warnings.empty());
  }
}

// A time window is a range query on the timestamp index: exactly the messages whose bag time lies in it (both
// ends included, at the times the reader gives them), progress from the window's start to its end.
TEST(Rosbag2, TimeWindowReadsOnlyItsMessages) {
  test::TempDir dir;
  const std::string folder = write_bag(dir);
  std::vector<double> t_imu;
  {
    auto src = open_source(folder, topics_without_wheel(), LidarConfig{});
    BagVisitor all;
    all.on_imu = [&](const ImuSample& s) { t_imu.push_back(s.t); };
    src->read(all);
  }
  ASSERT_EQ(t_imu.size(), 20u);
  auto src = open_source(folder, topics_without_wheel(), LidarConfig{});
  EXPECT_EQ(src->t_begin(), t_imu.front());
  EXPECT_EQ(src->t_end(), t_imu.back());
  std::vector<double> accel_x, progress;
  size_t scans = 0, ranges = 0;
  BagVisitor v;
  v.on_imu = [&](const ImuSample& s) { accel_x.push_back(s.accel.x()); };
  v.on_scan = [&](LidarScan&&) { ++scans; };
  v.on_uwb_range = [&](const UwbRange&) { ++ranges; };
  v.on_progress = [&](double f) { progress.push_back(f); };
  v.t_from = t_imu[3];
  v.t_to = t_imu[12];
  const BagSummary sum = src->read(v);
  ASSERT_EQ(accel_x.size(), 10u);  // samples 3 .. 12
  for (size_t i = 0; i < accel_x.size(); ++i) EXPECT_EQ(accel_x[i], 0.1 * static_cast<double>(i + 3));
  EXPECT_EQ(scans, 1u);   // the scan at sample 10
  EXPECT_EQ(ranges, 2u);  // the ranges at samples 5 and 10
  EXPECT_EQ(sum.imu, 10u);
  EXPECT_EQ(sum.t_begin, t_imu.front());  // the summary keeps the bag's span
  ASSERT_FALSE(progress.empty());
  EXPECT_NEAR(progress.front(), 0.0, 1e-6);
  EXPECT_EQ(progress.back(), 1.0);
  // A window past the end reads nothing and ends the progress.
  progress.clear();
  accel_x.clear();
  v.t_from = t_imu.back() + 1.0;
  v.t_to = t_imu.back() + 2.0;
  src->read(v);
  EXPECT_TRUE(accel_x.empty());
  ASSERT_EQ(progress.size(), 1u);
  EXPECT_EQ(progress.back(), 1.0);
}

TEST(Rosbag2, Db3WithoutMetadataYamlIsReadFolderWithoutOneIsNot) {
  test::TempDir dir;
  const std::string folder = write_bag(dir);
  fs::remove(fs::path(folder) / "metadata.yaml");
  // The folder is no rosbag2 bag without metadata.yaml: the error says so and how to go on.
  expect_bag_error([&] { open_source(folder, topics_without_wheel(), LidarConfig{}); },
                   {folder, "without metadata.yaml", "pass one of them", "ros2 bag reindex"});
  // The .db3 itself holds the topics: it is read, and says it had no metadata.yaml.
  const std::string db3 = folder + "/bag_0.db3";
  auto src = open_source(db3, topics_without_wheel(), LidarConfig{});
  EXPECT_TRUE(has(src->info().details, "no metadata.yaml beside it")) << src->info().details;
  EXPECT_EQ(read_all(db3).accel_x.size(), 20u);
}

TEST(Rosbag2, BadFilesAndMetadataAreErrorsNamingThem) {
  test::TempDir dir;
  std::ofstream(dir.file("notes.db3")) << "this is text, not SQLite\n";
  expect_bag_error([&] { open_source(dir.file("notes.db3"), TopicsConfig{}, LidarConfig{}); },
                   {dir.file("notes.db3"), "not an SQLite database"});
  std::ofstream(dir.file("empty.db3")).close();
  expect_bag_error([&] { open_source(dir.file("empty.db3"), TopicsConfig{}, LidarConfig{}); }, {"empty file"});

  const std::string folder = write_bag(dir);
  const std::string meta = folder + "/metadata.yaml";
  const std::string original = read_text(meta);
  auto with_meta = [&](const std::string& text) { std::ofstream(meta) << text; };
  with_meta("rosbag2_bagfile_information: [unclosed\n");
  expect_bag_error([&] { open_source(folder, TopicsConfig{}, LidarConfig{}); }, {meta, "not readable YAML"});
  with_meta("something_else: 1\n");
  expect_bag_error([&] { open_source(folder, TopicsConfig{}, LidarConfig{}); }, {meta, "rosbag2_bagfile_information"});
  std::string text = original;
  with_meta(std::string(text).replace(text.find("sqlite3"), 7, "foo_db"));
  expect_bag_error([&] { open_source(folder, TopicsConfig{}, LidarConfig{}); }, {meta, "storage_identifier 'foo_db'"});
  with_meta(std::string(text).replace(text.find("    - bag_0.db3"), 15, "    - bag_9.db3"));
  expect_bag_error([&] { open_source(folder, TopicsConfig{}, LidarConfig{}); }, {meta, "bag_9.db3", "not in"});
  with_meta(std::string(text)
                .replace(text.find("compression_format: \"\""), 22, "compression_format: zstd")
                .replace(text.find("compression_mode: \"\"") + 2, 20, "compression_mode: FILE"));
  expect_bag_error([&] { open_source(folder, TopicsConfig{}, LidarConfig{}); }, {meta, "compression_mode FILE"});
}

TEST(Rosbag2, TruncatedDatabaseIsACleanError) {
  test::TempDir dir;
  const std::string folder = write_bag(dir);
  const std::string db3 = folder + "/bag_0.db3";
  const std::string bytes = read_text(db3);
  int errors = 0;
  for (int k = 1; k < 10; ++k) {
    const size_t n = bytes.size() * static_cast<size_t>(k) / 10;
    std::ofstream(dir.file("cut.db3"), std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(n));
    try {
      const Read r = read_all(dir.file("cut.db3"));
      EXPECT_LE(r.accel_x.size(), 20u);
    } catch (const BagError& e) {
      ++errors;
      EXPECT_TRUE(has(e.what(), dir.file("cut.db3"))) << e.what();
    }
  }
  EXPECT_GT(errors, 0);
}

/// Runs `fn(id, blob)` -> new blob on every message of topic `topic` in the database.
void rewrite_messages(const std::string& db3, const std::string& topic,
                      const std::function<std::vector<uint8_t>(int64_t, const std::vector<uint8_t>&)>& fn) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db3.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(db, "SELECT m.id, m.data FROM messages m JOIN topics t ON m.topic_id = t.id WHERE t.name = ?",
                         -1, &q, nullptr),
      SQLITE_OK);
  sqlite3_bind_text(q, 1, topic.c_str(), -1, SQLITE_TRANSIENT);
  std::vector<std::pair<int64_t, std::vector<uint8_t>>> rows;
  while (sqlite3_step(q) == SQLITE_ROW) {
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(q, 1));
    const std::vector<uint8_t> blob(p, p + sqlite3_column_bytes(q, 1));
    rows.emplace_back(sqlite3_column_int64(q, 0), fn(sqlite3_column_int64(q, 0), blob));
  }
  sqlite3_finalize(q);
  sqlite3_stmt* u = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "UPDATE messages SET data = ? WHERE id = ?", -1, &u, nullptr), SQLITE_OK);
  for (const auto& r : rows) {
    sqlite3_bind_blob(u, 1, r.second.data(), static_cast<int>(r.second.size()), SQLITE_TRANSIENT);
    sqlite3_bind_int64(u, 2, r.first);
    ASSERT_EQ(sqlite3_step(u), SQLITE_DONE);
    sqlite3_reset(u);
  }
  sqlite3_finalize(u);
  sqlite3_close(db);
}

TEST(Rosbag2, MessagesCompressedOneByOne) {
  test::TempDir dir;
  const std::string folder = write_bag(dir);
  for (const char* topic : {"/imu/data", "/rslidar_points", "/uwb/range"}) {
    rewrite_messages(folder + "/bag_0.db3", topic, [](int64_t, const std::vector<uint8_t>& b) {
      std::vector<uint8_t> z(ZSTD_compressBound(b.size()));
      z.resize(ZSTD_compress(z.data(), z.size(), b.data(), b.size(), 3));
      return z;
    });
  }
  const std::string meta = folder + "/metadata.yaml";
  std::string t = read_text(meta);
  t.replace(t.find("compression_format: \"\""), 22, "compression_format: zstd");
  t.replace(t.find("compression_mode: \"\""), 20, "compression_mode: MESSAGE");
  std::ofstream(meta) << t;
  const Read r = read_all(folder);
  ASSERT_EQ(r.accel_x.size(), 20u);
  EXPECT_EQ(r.accel_x[19], 0.1 * 19);
  EXPECT_EQ(r.scans, 2u);
}

TEST(Rosbag2, CdrMessageShorterThanItsFieldsNamesTheRow) {
  test::TempDir dir;
  const std::string folder = write_bag(dir);
  int64_t cut_id = -1;
  rewrite_messages(folder + "/bag_0.db3", "/imu/data", [&](int64_t id, const std::vector<uint8_t>& b) {
    if (cut_id >= 0) return b;
    cut_id = id;
    return std::vector<uint8_t>(b.begin(), b.begin() + 40);
  });
  const Read r = read_all(folder);
  EXPECT_EQ(r.accel_x.size(), 19u);
  EXPECT_EQ(r.summary.skipped, 1u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_TRUE(has(r.warnings[0], "messages row id " + std::to_string(cut_id) + " of bag_0.db3") &&
              has(r.warnings[0], "/imu/data") && has(r.warnings[0], "message ends at byte 40"))
      << r.warnings[0];
}

}  // namespace
}  // namespace liuw::io
