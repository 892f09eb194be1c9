// The slip detector on synthetic epochs (10 Hz, five wheel samples each with white noise, an IMU whose speed
// change per epoch is the true one plus noise): a step and a ramp in the wheel's scale, a stuck wheel, a drive
// with speed changes and clean noise for false alarms, the end at rest and after wheel.slip_max_time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "liuw/core/wheel_slip.hpp"

using namespace liuw;

namespace {

struct Event {
  double t;
  std::string name;
  std::optional<double> scale;
  std::string message;
  double scale_var = 0.0;
  double change = 0.0;
};
// (the message is printed by the assertions that need it)

/// Drives the detector from t = 0 to t_end: `speed(t)` the true forward speed, `factor(t)` the wheel's reading
/// over the truth (its scale times any slip). The scale in use starts at `scale0` and takes every re-learnt value.
struct Drive {
  std::function<double(double)> speed = [](double) { return 0.3; };
  std::function<double(double)> factor = [](double) { return 1.02; };
  std::function<bool(double)> watch = [](double) { return true; };  // the wheel's forward speed fused (LIW)
  std::function<bool(double)> fused = [](double) { return false; };  // fused although not watched (LIO, fuse_in always)
  std::function<double(double)> imu_error = [](double) { return 0.0; };  // IMU acceleration error [m/s^2]
  double wheel_noise = 0.01, imu_noise = 2e-4, scale0 = 1.02;
  unsigned seed = 1;
  WheelConfig cfg = [] {
    WheelConfig c;
    c.noise_std.x() = 0.02;  // a configured noise twice the true one, as the simulator's config.yaml has
    c.slip_detect = true;
    return c;
  }();

  std::vector<Event> run(double t_end, std::vector<WheelHealth>* health = nullptr) {
    WheelSlipDetector det(cfg, 2e-3);
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<Event> events;
    double scale = scale0, v_prev = speed(0.0);
    for (int k = 1; k * 0.1 <= t_end + 1e-9; ++k) {
      const double t = 0.1 * k;
      WheelEpochStats stats;
      for (int j = 4; j >= 0; --j) {
        const double tj = t - 0.02 * j;
        const double v = speed(tj);
        stats.add(v == 0.0 ? 0.0 : factor(tj) * v + wheel_noise * n(rng));  // encoders read 0 at rest
      }
      const double v_true = speed(t);
      const WheelSlipVerdict verdict =
          det.observe(t, stats, v_true - v_prev + imu_error(t) * 0.1 + imu_noise * n(rng), scale, 1e-6, watch(t),
                      fused(t), v_true + 0.01 * std::sin(t));  // the prior's forward speed, 1 cm/s off
      v_prev = v_true;
      if (verdict.event)
        events.push_back({t, verdict.event, verdict.scale, verdict.message, verdict.scale_var, verdict.change});
      if (verdict.scale) scale = *verdict.scale;
      if (health) health->push_back(verdict.health);
    }
    return events;
  }
};

/// Stop-and-go: 0 -> 0.3 -> 1.0 -> 0.3 -> 0 m/s with 3 s ramps, repeated every 120 s.
double stop_and_go(double t) {
  const double c = std::fmod(t, 120.0);
  auto ramp = [](double x) { return std::clamp(x / 3.0, 0.0, 1.0); };
  return 0.3 * ramp(c - 5.0) + 0.7 * ramp(c - 40.0) - 0.7 * ramp(c - 70.0) - 0.3 * ramp(c - 110.0);
}

}  // namespace

TEST(WheelSlip, CleanDriveWithSpeedChangesGivesNoAlarm) {
  Drive d;
  d.speed = stop_and_go;  // the wheel and the IMU agree
  for (unsigned seed = 1; seed <= 5; ++seed) {
    d.seed = seed;
    const std::vector<Event> events = d.run(1200.0);
    EXPECT_TRUE(events.empty()) << "seed " << seed << ": " << events.size() << " alarms, first "
                                << (events.empty() ? "" : events.front().name) << " at t = "
                                << (events.empty() ? 0.0 : events.front().t);
  }
}

TEST(WheelSlip, BrakingWithAScaleAFewPerCentOffIsNoSlip) {
  // 1.2 m/s, then a stop over 4 s (long_tunnel's end), with the scale in use 3 % off the wheel's true factor:
  // D is 3 % of the whole change, more than the learnt 5 sigma at the low speed near the stop.
  Drive d;
  d.speed = [](double t) { return t < 100.0 ? 1.2 : (t < 104.0 ? 1.2 * (104.0 - t) / 4.0 : 0.0); };
  d.scale0 = 1.02 * 1.03;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    d.seed = seed;
    const std::vector<Event> events = d.run(115.0);
    EXPECT_TRUE(events.empty()) << "seed " << seed << ": " << events.front().name << " at t = " << events.front().t
                                << ": " << events.front().message;
  }
}

TEST(WheelSlip, TheTiltLiDarLeftIsNoSlipWhenLiwBegins) {
  // LIW, then LIO for t = 50-100 s (not watched), then LIW again with the IMU's tilt 3 mrad off (0.03 m/s^2),
  // corrected with a 1.5 s time constant once the wheel aids it: the first window after t = 100 s would see
  // 0.03 m/s, beyond the threshold; testing starts slip_settle seconds later.
  Drive d;
  d.watch = [](double t) { return t < 50.0 || t >= 100.0; };
  d.imu_error = [](double t) { return t < 100.0 ? 0.0 : 0.03 * std::exp(-(t - 100.0) / 1.5); };
  for (unsigned seed = 1; seed <= 5; ++seed) {
    d.seed = seed;
    const std::vector<Event> events = d.run(130.0);
    EXPECT_TRUE(events.empty()) << "seed " << seed << ": " << events.front().name << " at t = " << events.front().t
                                << ": " << events.front().message;
  }
  // The same error in the middle of LIW is found (a tilt jump the filter does not explain is a fault).
  d.watch = [](double) { return true; };
  d.seed = 1;
  const std::vector<Event> events = d.run(130.0);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].name, "wheel_slip");
  EXPECT_LT(events[0].t, 104.0);
}

TEST(WheelSlip, AStepInTheScaleIsFoundAndTheNewScaleLearnt) {
  Drive d;
  d.factor = [](double t) { return t >= 100.0 ? 1.02 * 1.2 : 1.02; };
  const std::vector<Event> events = d.run(130.0);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0].name, "wheel_slip");
  EXPECT_GE(events[0].t, 100.0);
  EXPECT_LE(events[0].t, 100.5) << "a 20 % step shows within half a second";
  EXPECT_EQ(events[1].name, "wheel_ok");
  ASSERT_TRUE(events[1].scale.has_value());
  EXPECT_NEAR(*events[1].scale, 1.02 * 1.2, 3.0 * std::sqrt(events[1].scale_var)) << events[1].message;
  EXPECT_LT(std::sqrt(events[1].scale_var), 0.025);
  EXPECT_EQ(events.size(), 2u);
}

TEST(WheelSlip, ARampInTheScaleIsFoundWhileItRises) {
  // +20 % over 1 m at 0.3 m/s (3.3 s), the slip_tunnel's onset; and back down 40 s later.
  Drive d;
  auto slip = [](double t) {
    const double w = std::clamp(std::min(t - 100.0, 140.0 - t) / 3.33, 0.0, 1.0);
    return 1.02 * (1.0 + 0.2 * w);
  };
  d.factor = slip;
  const std::vector<Event> events = d.run(170.0);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].name, "wheel_slip");
  EXPECT_GT(events[0].t, 100.0);
  EXPECT_LT(events[0].t, 102.5) << "found within 2.5 s of the ramp's start";
  EXPECT_EQ(events[1].name, "wheel_ok");
  ASSERT_TRUE(events[1].scale.has_value());
  EXPECT_NEAR(*events[1].scale, 1.02 * 1.2, 3.0 * std::sqrt(events[1].scale_var)) << "re-learnt after the ramp, not in it";
  EXPECT_LT(std::sqrt(events[1].scale_var), 0.025);
  EXPECT_EQ(events[2].name, "wheel_slip");
  EXPECT_GT(events[2].t, 136.6);
  EXPECT_LT(events[2].t, 139.0);
  ASSERT_TRUE(events[3].scale.has_value());
  EXPECT_DOUBLE_EQ(*events[3].scale, 1.02) << "back to the scale before the slip: " << events[3].message;
}

// While a re-learnt scale is in use its end is expected: a change back towards the scale before the slip needs 4
// sigma, not slip_threshold's 5. A +12 % patch that begins as a step and ends in a 1 m ramp at 0.3 m/s (longer than
// the window, so D sees only part of it) with a noisy IMU: the onset is beyond 5 sigma, the end only beyond 4;
// without the lower bar the patch's scale would be kept for the rest of the drive.
TEST(WheelSlip, TheEndOfAPatchNeedsOnlyFourSigma) {
  Drive d;
  d.imu_noise = 7e-4;  // 3.5 times the other tests'
  // (found at 162.6 s; with 5 sigma, as before, not at all with 5e-4 to 1e-3; with 3 sigma a false end at 123 s)
  d.factor = [](double t) {
    const double w = t < 100.0 ? 0.0 : std::clamp((163.33 - t) / 3.33, 0.0, 1.0);
    return 1.02 * (1.0 + 0.12 * w);
  };
  const std::vector<Event> events = d.run(190.0);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].name, "wheel_slip");
  EXPECT_LT(events[0].t, 100.5);
  ASSERT_TRUE(events[1].scale.has_value());
  EXPECT_NEAR(*events[1].scale, 1.02 * 1.12, 0.02);
  EXPECT_EQ(events[2].name, "wheel_slip");
  EXPECT_GT(events[2].t, 160.0);
  EXPECT_LT(events[2].t, 164.0) << "the end found while its ramp falls (measured 162.6 s)";
  ASSERT_TRUE(events[3].scale.has_value());
  EXPECT_DOUBLE_EQ(*events[3].scale, 1.02) << "back to the scale before the patch: " << events[3].message;
}

TEST(WheelSlip, AStuckWheelIsFoundAtOnceAndTheScaleKeptWhenItTurnsAgain) {
  Drive d;
  d.factor = [](double t) { return (t >= 100.0 && t < 103.0) ? 0.0 : 1.02; };
  std::vector<WheelHealth> health;
  const std::vector<Event> events = d.run(120.0, &health);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].name, "wheel_stuck");
  EXPECT_LE(events[0].t, 100.3) << "found within 0.3 s";
  EXPECT_EQ(events[1].name, "wheel_ok");
  EXPECT_FALSE(events[1].scale.has_value()) << "the ratio after the stuck span is the old scale";
  EXPECT_GT(events[1].t, 103.0);
  EXPECT_LT(events[1].t, 106.0);
  EXPECT_EQ(health[1002], WheelHealth::kStuck) << "t = 100.3 s";
}

TEST(WheelSlip, ASlipEndsAtRestAndAfterTheLongestTime) {
  Drive d;
  // The wheel over-reads more and more (never steady); at t = 160 the vehicle stops.
  d.factor = [](double t) { return t >= 100.0 ? 1.02 * (1.0 + 0.05 * (t - 100.0)) : 1.02; };
  d.speed = [](double t) { return t < 160.0 ? 0.3 : (t < 163.0 ? 0.3 * (163.0 - t) / 3.0 : 0.0); };
  d.cfg.slip_max_time = 15.0;
  const std::vector<Event> events = d.run(175.0);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0].name, "wheel_slip");
  EXPECT_EQ(events[1].name, "wheel_ok");
  EXPECT_NEAR(events[1].t - events[0].t, 15.0, 0.25) << "ended by wheel.slip_max_time: " << events[1].message;
  EXPECT_FALSE(events.back().scale.has_value() && events.back().name == "wheel_ok" && events.back().t > 163.0)
      << "a slip that ends at rest keeps the scale";
}

// wheel.slip_watch with slip_detect off: a step up and a step back are each reported once, at the peak of D (the
// whole change), as the relative change of the scale; the wheel stays kOk and its scale is never changed.
TEST(WheelSlip, TheWatchReportsEachChangeOnceAndNeverStopsTheWheel) {
  Drive d;
  d.cfg.slip_detect = false;  // slip_watch stays on (the default)
  d.factor = [](double t) { return (t >= 100.0 && t < 150.0) ? 1.02 * 1.2 : 1.02; };
  std::vector<WheelHealth> health;
  const std::vector<Event> ev = d.run(200.0, &health);
  ASSERT_EQ(ev.size(), 2u) << (ev.empty() ? "" : ev.front().message);
  EXPECT_EQ(ev[0].name, "wheel_change");
  EXPECT_GT(ev[0].t, 100.0);
  EXPECT_LT(ev[0].t, 104.0);
  EXPECT_NEAR(ev[0].change, 0.2, 0.03) << ev[0].message;
  EXPECT_EQ(ev[1].name, "wheel_change");
  EXPECT_GT(ev[1].t, 150.0);
  EXPECT_LT(ev[1].t, 154.0);
  EXPECT_NEAR(ev[1].change, 1.0 / 1.2 - 1.0, 0.03) << ev[1].message;
  for (const Event& e : ev) EXPECT_FALSE(e.scale.has_value());
  EXPECT_TRUE(std::all_of(health.begin(), health.end(), [](WheelHealth h) { return h == WheelHealth::kOk; }));
}

// slip_watch: a wheel that reads zero while the IMU says the vehicle moves is stuck: found in the first epoch that
// reads zero (its samples are then not fused), held while it reads zero, released when it turns again; a stop
// (wheel and IMU at zero together) is no stuck wheel.
TEST(WheelSlip, TheWatchHoldsAStuckWheelUntilItTurnsAgain) {
  Drive d;
  d.cfg.slip_detect = false;
  d.factor = [](double t) { return (t >= 100.0 && t < 103.0) ? 0.0 : 1.02; };
  std::vector<WheelHealth> health;
  const std::vector<Event> ev = d.run(130.0, &health);
  ASSERT_EQ(ev.size(), 2u) << (ev.empty() ? "" : ev.front().message);
  EXPECT_EQ(ev[0].name, "wheel_stuck");
  EXPECT_NEAR(ev[0].t, 100.1, 1e-6) << "the first epoch whose samples read zero";
  EXPECT_EQ(ev[1].name, "wheel_ok");
  EXPECT_NEAR(ev[1].t, 103.1, 1e-6) << "the first epoch that reads again: " << ev[1].message;
  for (size_t k = 0; k < health.size(); ++k) {
    const double t = 0.1 * static_cast<double>(k + 1);
    const bool held = t > 100.05 && t < 103.05;
    EXPECT_EQ(health[k], held ? WheelHealth::kStuck : WheelHealth::kOk) << "t = " << t;
  }
  // A hard stop (0.3 m/s to 0 in 0.3 s) at t = 100 s: the wheel reads zero with the IMU at rest, no stuck wheel and
  // no change (the window's IMU speed still averaged 0.1 m/s at the last epoch's zero reading).
  d.factor = [](double) { return 1.02; };
  d.speed = [](double t) { return 0.3 * std::clamp((100.3 - t) / 0.3, 0.0, 1.0); };
  for (unsigned seed = 1; seed <= 5; ++seed) {
    d.seed = seed;
    const std::vector<Event> stop = d.run(130.0);
    EXPECT_TRUE(stop.empty()) << "seed " << seed << ": " << stop.front().name << " at t = " << stop.front().t << ": "
                              << stop.front().message;
  }
}

// The hold of a stuck wheel also ends when the prior says the vehicle stands (a zero that is right), after
// wheel.slip_max_time, and when LIW ends (LiDAR / UWB hold the speed).
TEST(WheelSlip, TheWatchReleasesAStuckWheelAtRestAfterTheLongestTimeAndOutsideLiw) {
  Drive d;
  d.cfg.slip_detect = false;
  d.factor = [](double t) { return t >= 100.0 ? 0.0 : 1.02; };
  d.speed = [](double t) { return 0.3 * std::clamp((102.0 - t) / 1.0, 0.0, 1.0); };  // stops over t = 101-102 s
  std::vector<Event> ev = d.run(110.0);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].name, "wheel_stuck");
  EXPECT_EQ(ev[1].name, "wheel_ok");
  EXPECT_GT(ev[1].t, 101.5) << ev[1].message;  // the prior's speed below min_speed_for_scale (0.1) from ~101.7 s
  EXPECT_LT(ev[1].t, 102.0) << ev[1].message;
  d.speed = [](double) { return 0.3; };
  ev = d.run(120.0);
  ASSERT_GE(ev.size(), 2u);
  EXPECT_EQ(ev[1].name, "wheel_ok");
  EXPECT_NEAR(ev[1].t - ev[0].t, d.cfg.slip_max_time, 0.15) << ev[1].message;
  d.watch = [](double t) { return t < 102.0; };
  ev = d.run(110.0);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[1].name, "wheel_ok");
  EXPECT_NEAR(ev[1].t, 102.0, 1e-6) << ev[1].message;
  EXPECT_NE(ev[1].message.find("stuck"), std::string::npos) << ev[1].message;
  // Stuck, then slowing to about min_speed_for_scale (0.105 m/s, the prior 1 cm/s about it): held, not released and
  // found again by turns.
  d.watch = [](double) { return true; };
  d.speed = [](double t) { return t < 100.5 ? 0.12 : 0.105; };
  ev = d.run(114.0);
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(ev.size(), 1u) << ev.size() << " events: " << ev[0].t << " " << ev[0].message << " / " << (ev.size() > 1 ? ev[1].message : "");
  EXPECT_EQ(ev[0].name, "wheel_stuck");
}

TEST(WheelSlip, TheWatchGivesNoAlarmOnACleanDriveWithSpeedChanges) {
  Drive d;
  d.cfg.slip_detect = false;
  d.speed = stop_and_go;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    d.seed = seed;
    const std::vector<Event> ev = d.run(600.0);
    EXPECT_TRUE(ev.empty()) << "seed " << seed << ": " << ev.front().message;
  }
}

// The watch's 20 s warm-up counts every epoch the wheel aided the IMU: fused in LIO (fuse_in: always) although not
// watched there, it counts; not fused (fuse_in: liw), it does not. A drive that enters LIW at t = 60 s with a +20 %
// step at t = 70 s: found in the first case (testing starts slip_settle + a window after LIW begins), not in the
// second (the warm-up then ends at t = 80 s, after the step's window).
TEST(WheelSlip, TheWatchWarmUpCountsTheEpochsTheWheelWasFused) {
  for (const bool fused_in_lio : {true, false}) {
    Drive d;
    d.cfg.slip_detect = false;
    d.watch = [](double t) { return t >= 60.0; };
    d.fused = [&](double t) { return fused_in_lio && t < 60.0; };
    d.factor = [](double t) { return t >= 70.0 ? 1.02 * 1.2 : 1.02; };
    const std::vector<Event> ev = d.run(76.0);
    if (fused_in_lio) {
      ASSERT_EQ(ev.size(), 1u) << "the warm-up was done in LIO";
      EXPECT_GT(ev[0].t, 70.0);
      EXPECT_LT(ev[0].t, 74.0);
      EXPECT_NEAR(ev[0].change, 0.2, 0.03) << ev[0].message;
    } else {
      EXPECT_TRUE(ev.empty()) << "no test before 20 s of LIW: " << ev.front().message;
    }
  }
}

TEST(WheelSlip, OffWhenDisabled) {
  Drive d;
  d.cfg.slip_detect = false;
  d.cfg.slip_watch = false;
  d.factor = [](double t) { return t >= 100.0 ? 1.5 : 1.02; };
  EXPECT_TRUE(d.run(120.0).empty());
}

// wheel.slip_detect fuses the forward speed at once: a filter that fuses a slipping wheel tilts towards it (here each
// epoch its forward rows move the pitch by 0.04 rad per m/s of the speed's innovation, and the velocity by a fifth
// of it), so that the IMU's speed change follows the wheel's and D grows slowly. Told each epoch's sensitivity of
// the IMU's speed change to the pitch (g dt) and the wheel's share of the pitch correction, the detector takes that
// share out of its window and finds a +20 % ramp over 3 s at 1 m/s while it rises; not told, a second later.
TEST(WheelSlip, TheWheelsOwnShareIsTakenOutOfTheImuReference) {
  constexpr double kG = 9.81, kDt = 0.1, kKappa = 0.04, kVelocityGain = 0.2;
  for (const bool told : {true, false}) {
    SCOPED_TRACE(told ? "told" : "not told");
    WheelConfig c;
    c.noise_std.x() = 0.02;
    c.slip_detect = true;  // forward_delay 0: the shares are taken out
    WheelSlipDetector det(c, 2e-3);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    double v = 1.0, pitch = 0.0, t_found = -1.0;
    for (int k = 1; k <= 400 && t_found < 0.0; ++k) {
      const double t = kDt * k, reading = 1.0 + 0.2 * std::clamp((t - 30.0) / 3.0, 0.0, 1.0);  // a 3 s ramp
      WheelEpochStats stats;
      for (int j = 0; j < 5; ++j) stats.add(reading + 0.01 * n(rng));
      const double imu_dv = kDt * kG * pitch + 2e-4 * n(rng);  // the truth: constant speed, level
      Eigen::Matrix<double, 1, 9> a = Eigen::Matrix<double, 1, 9>::Zero();
      a(1) = kDt * kG;
      if (told) det.note_sensitivity(a);
      const WheelSlipVerdict verdict = det.observe(t, stats, imu_dv, 1.0, 1e-6, true, false, v + imu_dv);
      v += imu_dv;
      Eigen::Matrix<double, 9, 1> w = Eigen::Matrix<double, 9, 1>::Zero();
      if (verdict.health == WheelHealth::kOk) {  // the filter fuses the forward speed
        const double r = stats.sum / stats.n - v;
        w(1) = kKappa * r;
        pitch += w(1);
        v += kVelocityGain * r;
      }
      if (told) det.note_wheel_share(w);
      if (verdict.event && std::string(verdict.event) == "wheel_slip") {
        t_found = t;
        EXPECT_EQ(verdict.take_back, true) << "its share is to be taken back";
        const size_t at = verdict.message.find("where the IMU says ");
        ASSERT_NE(at, std::string::npos) << verdict.message;
        const double imu_says = std::stod(verdict.message.substr(at + 19));
        if (told) {
          EXPECT_NEAR(imu_says, 1.0, 0.01) << "the IMU's speed without the wheel's share (measured 0.999)";
        } else {
          EXPECT_GT(imu_says, 1.03) << "the IMU followed the wheel (measured 1.062)";
        }
      }
    }
    if (told) {
      EXPECT_GT(t_found, 30.0);
      EXPECT_LT(t_found, 31.0) << "found while the ramp rises (measured 30.8 s)";
    } else {
      EXPECT_TRUE(t_found < 0.0 || t_found > 31.5) << "found at " << t_found << " (measured 31.8 s: the IMU follows)";
    }
  }
}
