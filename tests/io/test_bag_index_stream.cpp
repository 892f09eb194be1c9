// The streamed indexed-bag reader (io/src/bag_index_stream.hpp) against rosbag::View itself: the same messages
// (topic, time, bytes) in the same order, ties at equal times included (several topics and several connections of
// one topic stamped alike, across chunk boundaries, sparse topics), and the bags it must leave to rosbag.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "bag_index_stream.hpp"
#include "liuw/io/bag_reader.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

using liuw::test::TempDir;

struct Seen {
  std::string topic;
  double t;
  std::vector<uint8_t> bytes;
  bool operator==(const Seen& o) const { return topic == o.topic && t == o.t && bytes == o.bytes; }
};

std::vector<Seen> by_view(const std::string& path, const std::vector<std::string>& topics) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::vector<Seen> out;
  for (const rosbag::MessageInstance& m : view) {
    Seen s{m.getTopic(), m.getTime().toSec(), std::vector<uint8_t>(m.size())};
    ros::serialization::OStream os(s.bytes.data(), static_cast<uint32_t>(s.bytes.size()));
    m.write(os);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Seen> by_stream(detail::BagIndexStream& s, const std::vector<std::string>& topics) {
  std::vector<Seen> out;
  s.for_each(std::set<std::string>(topics.begin(), topics.end()), [&](const detail::SalvagedMessage& m) {
    out.push_back({*m.topic, m.t, std::vector<uint8_t>(m.data, m.data + m.size)});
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

/// IMU at 200 Hz and /odom-like second topic at 50 Hz on the same grid (equal stamps), a sparse topic with a long
/// gap, a second connection of /imu (another callerid) stamped like the first, small chunks.
void write_bag(const std::string& path, rosbag::CompressionType compression, bool out_of_order) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setChunkThreshold(2048);
  bag.setCompression(compression);
  boost::shared_ptr<ros::M_string> other(new ros::M_string);
  (*other)["callerid"] = "/second_driver";
  (*other)["type"] = ros::message_traits::DataType<sensor_msgs::Imu>::value();
  (*other)["md5sum"] = ros::message_traits::MD5Sum<sensor_msgs::Imu>::value();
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

TEST(BagIndexStream, SameMessagesInTheSameOrderAsRosbagView) {
  TempDir dir;
  write_bag(dir.file("a.bag"), rosbag::compression::Uncompressed, false);
  auto stream = detail::BagIndexStream::open(dir.file("a.bag"));
  ASSERT_TRUE(stream) << "an ordered, uncompressed, indexed bag is streamed";
  for (const std::vector<std::string>& topics :
       {std::vector<std::string>{"/imu", "/range", "/sparse"}, {"/imu"}, {"/range", "/sparse"}, {"/none"}}) {
    const std::vector<Seen> want = by_view(dir.file("a.bag"), topics);
    const std::vector<Seen> got = by_stream(*stream, topics);
    ASSERT_EQ(got.size(), want.size()) << topics.size();
    for (size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(got[i] == want[i]) << "message " << i << " " << got[i].topic;
  }
  rosbag::Bag bag(dir.file("a.bag"), rosbag::bagmode::Read);
  rosbag::View all(bag);
  EXPECT_EQ(stream->t_begin(), all.getBeginTime().toSec());
  EXPECT_EQ(stream->t_end(), all.getEndTime().toSec());
  for (const std::string topic : {"/imu", "/range", "/sparse"}) {
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    EXPECT_EQ(stream->count(topic), v.size()) << topic;
  }
  std::set<std::string> types;
  for (const auto& kv : stream->connections()) types.insert(kv.second.topic + " " + kv.second.type);
  EXPECT_EQ(types, (std::set<std::string>{"/imu sensor_msgs/Imu", "/range sensor_msgs/Range", "/sparse sensor_msgs/Range"}));
  EXPECT_EQ(stream->connections().size(), 4u);  // two connections of /imu
}

TEST(BagIndexStream, LeavesOverlappingCompressedAndUnindexedBagsToRosbag) {
  TempDir dir;
  write_bag(dir.file("late.bag"), rosbag::compression::Uncompressed, true);  // a message 1 s late: chunks overlap
  EXPECT_FALSE(detail::BagIndexStream::open(dir.file("late.bag")));
  write_bag(dir.file("bz2.bag"), rosbag::compression::BZ2, false);
  EXPECT_FALSE(detail::BagIndexStream::open(dir.file("bz2.bag")));
  write_bag(dir.file("a.bag"), rosbag::compression::Uncompressed, false);
  std::filesystem::copy_file(dir.file("a.bag"), dir.file("cut.bag"));
  std::filesystem::resize_file(dir.file("cut.bag"), std::filesystem::file_size(dir.file("a.bag")) / 2);
  EXPECT_FALSE(detail::BagIndexStream::open(dir.file("cut.bag")));  // no index: BagSalvage's case
  std::ofstream(dir.file("text.bag")) << "not a bag\n";
  EXPECT_FALSE(detail::BagIndexStream::open(dir.file("text.bag")));
  EXPECT_FALSE(detail::BagIndexStream::open(dir.file("missing.bag")));
}

TEST(BagIndexStream, CorruptIndexRecordIsABagErrorWhileReading) {
  TempDir dir;
  write_bag(dir.file("a.bag"), rosbag::compression::Uncompressed, false);
  // The first chunk record follows the bag header record; its index records follow its data. Break the first
  // index record's header length: open() (which reads the index section and the chunk headers) still succeeds,
  // reading must fail with a BagError.
  {
    std::fstream f(dir.file("a.bag"), std::ios::in | std::ios::out | std::ios::binary);
    auto skip_record = [&f] {  // [u32 header length][header][u32 data length][data]
      uint32_t len = 0;
      f.read(reinterpret_cast<char*>(&len), 4);
      f.seekg(len, std::ios::cur);
      f.read(reinterpret_cast<char*>(&len), 4);
      f.seekg(len, std::ios::cur);
    };
    f.seekg(13);
    skip_record();  // bag header
    skip_record();  // first chunk
    const std::streamoff index_record = f.tellg();
    const uint32_t bad = 0xFFFFFFFFu;
    f.seekp(index_record);
    f.write(reinterpret_cast<const char*>(&bad), 4);
  }
  auto stream = detail::BagIndexStream::open(dir.file("a.bag"));
  ASSERT_TRUE(stream);
  EXPECT_THROW(by_stream(*stream, {"/imu", "/range", "/sparse"}), BagError);
}

}  // namespace
}  // namespace liuw::io
