// ClockGuard against the timelines it must restore: streams of known rates whose clock jumps back.
#include "liuw/core/clock_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace liuw {
namespace {

// Without a jump every stamp passes unchanged, also samples slightly late (below the threshold): the pipeline
// decides what a late sample is.
TEST(ClockGuard, NoJumpIsIdentity) {
  ClockGuard g(1.0);
  std::optional<ClockJump> j;
  for (int k = 0; k < 1000; ++k) {
    const double t = 100.0 + 0.005 * k;
    EXPECT_EQ(g.map(Stream::kImu, t, j), t);
    EXPECT_FALSE(j);
    if (k % 20 == 0) {
      EXPECT_EQ(g.map(Stream::kWheel, t - 0.3, j), t - 0.3);  // late by 0.3 s
    }
  }
  EXPECT_TRUE(g.jumps().empty());
}

// A resync moves every stamp after t = 6 s back by 3 s on all streams. The IMU (200 Hz) shows it first; its size
// is measured from the IMU's interval, and every stream's later stamps come back onto the true time line.
TEST(ClockGuard, JumpBackIsReBasedOnEveryStream) {
  ClockGuard g(1.0);
  std::optional<ClockJump> j;
  int found = 0;
  double max_err = 0.0;
  for (int k = 0; k < 4000; ++k) {  // 20 s, streams interleaved in true-time order
    const double t_true = 0.005 * k;
    const double t_raw = t_true >= 6.0 ? t_true - 3.0 : t_true;
    max_err = std::max(max_err, std::abs(g.map(Stream::kImu, t_raw, j) - t_true));
    if (j) {
      ++found;
      EXPECT_NEAR(j->size, 3.0, 1e-9);
      EXPECT_EQ(j->stream, Stream::kImu);
      EXPECT_NEAR(j->t_mapped, 6.0, 1e-9);
      EXPECT_NE(describe(*j).find("jumped back 3.000 s"), std::string::npos) << describe(*j);
    }
    if (k % 20 == 0) {  // the LiDAR (10 Hz) and the wheel
      max_err = std::max(max_err, std::abs(g.map(Stream::kScan, t_raw, j) - t_true));
      EXPECT_FALSE(j) << "the LiDAR shows the same jump: no second one";
      max_err = std::max(max_err, std::abs(g.map(Stream::kWheel, t_raw, j) - t_true));
    }
  }
  EXPECT_EQ(found, 1);
  EXPECT_EQ(g.jumps().size(), 1u);
  EXPECT_LT(max_err, 1e-9);
}

// A stream that starts only after the jump (UWB entering coverage) takes the re-based time line too; a stream that
// started before it takes the jump when its own stamps run back.
TEST(ClockGuard, StreamStartingAfterTheJump) {
  ClockGuard g(0.5);
  std::optional<ClockJump> j;
  for (int k = 0; k < 2000; ++k) {
    const double t_true = 0.005 * k;
    const double t_raw = t_true >= 4.0 ? t_true - 2.0 : t_true;
    g.map(Stream::kImu, t_raw, j);
    if (t_true >= 7.0 && k % 10 == 0) {
      EXPECT_NEAR(g.map(Stream::kUwbRange, t_raw, j), t_true, 1e-9);
    }
  }
}

// Two jumps, and the threshold: a step back below it is not a jump, 0 turns the guard off.
TEST(ClockGuard, TwoJumpsAndThreshold) {
  ClockGuard g(1.0);
  std::optional<ClockJump> j;
  double t_last = 0.0;
  for (int k = 0; k < 6000; ++k) {
    const double t_true = 0.005 * k;
    const double t_raw = t_true - (t_true >= 5.0 ? 2.0 : 0.0) - (t_true >= 15.0 ? 4.0 : 0.0);
    t_last = g.map(Stream::kImu, t_raw, j);
    EXPECT_NEAR(t_last, t_true, 1e-9);
  }
  ASSERT_EQ(g.jumps().size(), 2u);
  EXPECT_NEAR(g.jumps()[0], 2.0, 1e-9);
  EXPECT_NEAR(g.jumps()[1], 4.0, 1e-9);
  ClockGuard small(1.0);
  small.map(Stream::kImu, 10.0, j);
  EXPECT_EQ(small.map(Stream::kImu, 9.2, j), 9.2);  // 0.8 s back: late, not a jump
  EXPECT_FALSE(j);
  ClockGuard off(0.0);
  off.map(Stream::kImu, 10.0, j);
  EXPECT_EQ(off.map(Stream::kImu, 5.0, j), 5.0);
  EXPECT_TRUE(off.jumps().empty());
}

}  // namespace
}  // namespace liuw
