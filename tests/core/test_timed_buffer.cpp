// TimedBuffer: time order whatever the arrival order, duplicate rejection, windows and pruning against a sorted copy.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "liuw/core/timed_buffer.hpp"

using namespace liuw;

TEST(TimedBuffer, KeepsTimeOrderForShuffledInputAndRejectsDuplicates) {
  std::vector<double> stamps;
  for (int i = 0; i < 200; ++i) stamps.push_back(0.01 * i);
  std::vector<double> shuffled = stamps;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(3));
  TimedBuffer<WheelSample> buf;
  for (double t : shuffled) {
    WheelSample s;
    s.t = t;
    ASSERT_TRUE(buf.insert(s));
  }
  WheelSample dup;
  dup.t = stamps[17];
  EXPECT_FALSE(buf.insert(dup)) << "a second sample with the same stamp is a duplicate";
  ASSERT_EQ(buf.size(), stamps.size());
  size_t i = 0;
  for (const auto& s : buf) EXPECT_EQ(s.t, stamps[i++]);
}

TEST(TimedBuffer, UwbRangesOfDifferentAnchorsAtOneStampAreKept) {
  TimedBuffer<UwbRange> buf;
  EXPECT_TRUE(buf.insert({1.0, 100, 5.0}));
  EXPECT_TRUE(buf.insert({1.0, 101, 6.0}));
  EXPECT_FALSE(buf.insert({1.0, 100, 5.5}));
  EXPECT_EQ(buf.size(), 2u);
}

TEST(TimedBuffer, WindowIsHalfOpenAndPruneDropsThroughTheStamp) {
  TimedBuffer<WheelSample> buf;
  for (int i = 0; i < 10; ++i) {
    WheelSample s;
    s.t = i;
    buf.insert(s);
  }
  const auto [b, e] = buf.window(2.0, 5.0);  // (2, 5]
  std::vector<double> got;
  for (auto it = b; it != e; ++it) got.push_back(it->t);
  EXPECT_EQ(got, (std::vector<double>{3.0, 4.0, 5.0}));
  const auto [b2, e2] = buf.window(2.5, 2.7);
  EXPECT_EQ(b2, e2);
  EXPECT_EQ(buf.prune_through(4.0), 5u);
  EXPECT_EQ(buf.front().t, 5.0);
  EXPECT_EQ(buf.take_front().t, 5.0);
  EXPECT_EQ(buf.size(), 4u);
}

TEST(TimedBuffer, ScansAreOrderedByTheirEnd) {
  TimedBuffer<LidarScan> buf;
  LidarScan a, b;
  a.t_start = 0.0, a.t_end = 0.2;
  b.t_start = 0.05, b.t_end = 0.1;
  buf.insert(a);
  buf.insert(b);
  EXPECT_EQ(buf.front().t_end, 0.1);
}
