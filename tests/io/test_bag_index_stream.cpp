// The streamed indexed-bag reader (io/src/bag_index_stream.hpp, through Ros1Bag) against rosbag::View itself: the
// same messages (topic, time, bytes) in the same order, ties at equal times included (several topics and several
// connections of one topic stamped alike, across chunk boundaries, sparse topics), in time windows, the same
// SourceInfo, and the bags it must leave to rosbag.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "liuw/io/bag_reader.hpp"
#include "ros1_bag.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

using detail::BagIndexStream;
using detail::Ros1Bag;
using detail::TimeWindow;
using liuw::test::TempDir;

struct Seen {
  std::string topic;
  double t;
  std::vector<uint8_t> bytes;
  bool operator==(const Seen& o) const { return topic == o.topic && t == o.t && bytes == o.bytes; }
};

/// Through rosbag: ros1_view, as BagReader and inspect read a bag the stream leaves to rosbag.
std::vector<Seen> by_view(const std::string& path, const std::vector<std::string>& topics, const TimeWindow& w) {
  Ros1Bag bag(path, false);
  EXPECT_FALSE(bag.stream);
  const auto view = detail::ros1_view(bag.bag, topics, w, bag.info);
  std::vector<Seen> out;
  for (const rosbag::MessageInstance& m : *view) {
    Seen s{m.getTopic(), m.getTime().toSec(), std::vector<uint8_t>(m.size())};
    ros::serialization::OStream os(s.bytes.data(), static_cast<uint32_t>(s.bytes.size()));
    m.write(os);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Seen> by_stream(Ros1Bag& bag, const std::vector<std::string>& topics, const TimeWindow& w) {
  std::vector<Seen> out;
  detail::ros1_stream(*bag.stream, topics, w, bag.info, [&](const BagIndexStream::Message& m) {
    out.push_back({m.connection->topic, m.t, std::vector<uint8_t>(m.data, m.data + m.size)});
  });
  return out;
}

sensor_msgs::Imu imu(double t, double a) {
  sensor_msgs::Imu m;
  m.header.stamp = ros::Time(t);
  m.linear_acceleration.x = a;
  return m;
}

sensor_msgs::Range range(double t, float r) {
  sensor_msgs::Range m;
  m.header.stamp = ros::Time(t);
  m.range = r;
  return m;
}

/// IMU at 200 Hz and /range at 50 Hz on the same grid (equal stamps), a sparse topic with a long gap, a second
/// connection of /imu (another callerid) stamped like the first, small chunks. `md5` replaces the MD5 sum of the
/// second /imu connection.
void write_bag(const std::string& path, rosbag::CompressionType compression, bool out_of_order,
               const std::string& md5 = ros::message_traits::MD5Sum<sensor_msgs::Imu>::value()) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setChunkThreshold(2048);
  bag.setCompression(compression);
  boost::shared_ptr<ros::M_string> other(new ros::M_string);
  (*other)["callerid"] = "/second_driver";
  (*other)["type"] = ros::message_traits::DataType<sensor_msgs::Imu>::value();
  (*other)["md5sum"] = md5;
  (*other)["message_definition"] = ros::message_traits::Definition<sensor_msgs::Imu>::value();
  for (int i = 0; i < 1200; ++i) {
    const double t = 100.0 + 0.005 * i;
    bag.write("/imu", ros::Time(t), imu(t, i));
    if (i % 4 == 0) bag.write("/range", ros::Time(t), range(t, 0.01f * i));
    if (i % 7 == 0) bag.write("/imu", ros::Time(t), imu(t, -i), other);
    if ((i < 100 || i > 1000) && i % 9 == 0) bag.write("/sparse", ros::Time(t), range(t, -1.0f * i));
    if (out_of_order && i == 600) bag.write("/range", ros::Time(t - 1.0), range(t - 1.0, 99.0f));
  }
  bag.close();
}

TopicsConfig imu_only() {
  TopicsConfig t;
  t.imu = "/imu";
  t.lidar = t.wheel = t.uwb_range = t.uwb_position = "";
  return t;
}

void expect_same(const std::vector<Seen>& got, const std::vector<Seen>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(got[i] == want[i]) << what << ": message " << i << " " << got[i].topic;
}

const std::vector<std::vector<std::string>> kTopicSets = {
    {"/imu", "/range", "/sparse"}, {"/imu"}, {"/range", "/sparse"}, {"/none"}, {}};

TEST(BagIndexStream, SameMessagesInTheSameOrderAsRosbagView) {
  TempDir dir;
  const std::string path = dir.file("a.bag");
  write_bag(path, rosbag::compression::Uncompressed, false);
  Ros1Bag bag(path);
  ASSERT_TRUE(bag.stream) << "an ordered, uncompressed, indexed bag is streamed";
  EXPECT_GT(bag.stream->connections().size(), 3u);  // two connections of /imu
  for (const auto& topics : kTopicSets) {
    const std::vector<Seen> want = by_view(path, topics, TimeWindow{});
    EXPECT_EQ(want.empty(), topics.size() == 1 && topics[0] == "/none");
    expect_same(by_stream(bag, topics, TimeWindow{}), want, std::to_string(topics.size()) + " topics");
  }
}

TEST(BagIndexStream, TimeWindowsAsRosbagView) {
  TempDir dir;
  const std::string path = dir.file("a.bag");
  write_bag(path, rosbag::compression::Uncompressed, false);
  Ros1Bag bag(path);
  ASSERT_TRUE(bag.stream);
  // Windows on message times (ties at both ends), between them, inside the gap of /sparse, before, after, and
  // half-open.
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<TimeWindow> windows = {{100.5, 101.0}, {100.5025, 100.5075}, {100.6, 104.0}, {99.0, 100.0},
                                           {90.0, 95.0},   {106.0, 110.0},       {103.0, inf},   {-inf, 100.2}};
  for (const TimeWindow& w : windows) {
    for (const auto& topics : kTopicSets) {
      expect_same(by_stream(bag, topics, w), by_view(path, topics, w),
                  "window [" + std::to_string(w.from) + ", " + std::to_string(w.to) + "]");
    }
  }
}

TEST(BagIndexStream, ListsTheTopicsAsRosbag) {
  TempDir dir;
  const std::string path = dir.file("a.bag");
  write_bag(path, rosbag::compression::Uncompressed, false);
  const Ros1Bag streamed(path), viewed(path, false);
  ASSERT_TRUE(streamed.stream);
  EXPECT_EQ(streamed.info.t_begin, viewed.info.t_begin);
  EXPECT_EQ(streamed.info.t_end, viewed.info.t_end);
  EXPECT_EQ(streamed.info.details, viewed.info.details);
  ASSERT_EQ(streamed.info.topics.size(), 3u);
  ASSERT_EQ(viewed.info.topics.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const TopicInfo &a = streamed.info.topics[i], &b = viewed.info.topics[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.count, b.count) << a.name;
    EXPECT_EQ(a.t_begin, b.t_begin) << a.name;
    EXPECT_EQ(a.t_end, b.t_end) << a.name;
    EXPECT_EQ(a.definition, b.definition) << a.name;
  }
}

TEST(BagIndexStream, LeavesOverlappingCompressedAndUnindexedBagsToRosbag) {
  TempDir dir;
  write_bag(dir.file("late.bag"), rosbag::compression::Uncompressed, true);  // a message 1 s late: chunks overlap
  EXPECT_FALSE(Ros1Bag(dir.file("late.bag")).stream);
  write_bag(dir.file("bz2.bag"), rosbag::compression::BZ2, false);
  EXPECT_FALSE(Ros1Bag(dir.file("bz2.bag")).stream);
  write_bag(dir.file("lz4.bag"), rosbag::compression::LZ4, false);
  EXPECT_FALSE(Ros1Bag(dir.file("lz4.bag")).stream);
  write_bag(dir.file("a.bag"), rosbag::compression::Uncompressed, false);
  std::filesystem::copy_file(dir.file("a.bag"), dir.file("cut.bag"));
  std::filesystem::resize_file(dir.file("cut.bag"), std::filesystem::file_size(dir.file("a.bag")) / 2);
  const Ros1Bag cut(dir.file("cut.bag"));  // no index: BagSalvage's case
  EXPECT_FALSE(cut.stream);
  EXPECT_TRUE(cut.salvage);
  std::ofstream(dir.file("text.bag")) << "not a bag\n";
  EXPECT_THROW(Ros1Bag(dir.file("text.bag")), BagError);
  EXPECT_FALSE(BagIndexStream::open(dir.file("text.bag")));
  EXPECT_FALSE(BagIndexStream::open(dir.file("missing.bag")));
}

TEST(BagIndexStream, ConnectionWithAnotherMd5IsReadThroughRosbag) {
  TempDir dir;
  write_bag(dir.file("md5.bag"), rosbag::compression::Uncompressed, false, "0123456789abcdef0123456789abcdef");
  ASSERT_TRUE(Ros1Bag(dir.file("md5.bag")).stream);  // the container streams it: bytes are bytes
  const TopicsConfig t = imu_only();
  BagReader reader(dir.file("md5.bag"), t, LidarConfig{});
  reader.on_warning = [](const std::string&) {};
  BagVisitor v;
  size_t imu = 0;
  v.on_imu = [&imu](const ImuSample&) { ++imu; };
  const BagSummary sum = reader.read(v);
  // rosbag refuses to instantiate the messages of the second connection (1200 / 7 rounded up) as sensor_msgs/Imu.
  EXPECT_EQ(sum.skipped, 172u);
  EXPECT_EQ(imu, 1200u);
}

/// Positions of the index data records (op 0x04) of a bag, in file order.
std::vector<std::streamoff> index_records(std::fstream& f) {
  std::vector<std::streamoff> out;
  f.seekg(0, std::ios::end);
  const std::streamoff end = f.tellg();
  f.seekg(13);
  while (f.tellg() < end) {
    const std::streamoff at = f.tellg();
    uint32_t len = 0;
    f.read(reinterpret_cast<char*>(&len), 4);
    std::string header(len, '\0');
    f.read(header.data(), len);
    if (header.find(std::string("op=\x04", 4)) != std::string::npos) out.push_back(at);
    f.read(reinterpret_cast<char*>(&len), 4);
    f.seekg(len, std::ios::cur);
  }
  return out;
}

TEST(BagIndexStream, CorruptIndexRecordIsABagErrorWhileReading) {
  TempDir dir;
  write_bag(dir.file("a.bag"), rosbag::compression::Uncompressed, false);
  // Break the header length of an index record in the middle of the bag: opening (which reads the index section,
  // the chunk headers and the index records of each connection's first and last chunk) still streams it, reading
  // must fail with a BagError saying where.
  {
    std::fstream f(dir.file("a.bag"), std::ios::in | std::ios::out | std::ios::binary);
    const std::vector<std::streamoff> records = index_records(f);
    ASSERT_GT(records.size(), 40u);
    const uint32_t bad = 0xFFFFFFFFu;
    f.clear();
    f.seekp(records[records.size() / 2]);
    f.write(reinterpret_cast<const char*>(&bad), 4);
  }
  EXPECT_TRUE(Ros1Bag(dir.file("a.bag"), false).salvage) << "librosbag refuses it at open: salvaged, as before";
  Ros1Bag bag(dir.file("a.bag"));
  ASSERT_TRUE(bag.stream);
  EXPECT_THROW(by_stream(bag, {"/imu", "/range", "/sparse"}, TimeWindow{}), detail::BagStreamError);
  const TopicsConfig t = imu_only();
  BagReader reader(dir.file("a.bag"), t, LidarConfig{});
  try {
    reader.read(BagVisitor{});
    ADD_FAILURE() << "no BagError";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("read failed after t=10"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad index record"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace liuw::io
