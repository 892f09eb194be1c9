// The wheel-scale estimator against the closed form of a scalar Kalman filter, its slip gate, and the
// WheelUpdater: one pass over the epoch's samples, the model only in LIW (or always), scale learning in LIU/LIO.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "liuw/core/so3.hpp"
#include "liuw/core/wheel_scale.hpp"
#include "liuw/core/wheel_updater.hpp"

using namespace liuw;

TEST(WheelScale, ConvergesLikeTheClosedFormScalarFilter) {
  WheelConfig c;
  c.scale_std = 0.05;
  c.noise_std = Eigen::Vector3d(0.02, 0.02, 0.02);
  WheelScaleEstimator est(c);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.02);
  const double s_true = 1.03, var_v = 1e-6;
  // Closed form with a constant R (s ~ 1, var_v tiny): information adds up.
  double info = 1.0 / (c.scale_std * c.scale_std), sum = info * 1.0;
  for (int i = 0; i < 400; ++i) {
    const double v = 0.3 + 0.001 * (i % 50);
    const double z = s_true * v + n(rng);
    const double R = c.noise_std.x() * c.noise_std.x() + est.scale() * est.scale() * var_v;
    const int before = est.updates();
    est.update(z, v, var_v);
    if (est.updates() == before) continue;  // beyond its 3-sigma gate (about 1 in 370 samples)
    info += v * v / R;
    sum += v * z / R;
  }
  EXPECT_NEAR(est.scale(), sum / info, 2e-4) << "the recursive estimate equals the batch least-squares one";
  EXPECT_NEAR(est.variance(), 1.0 / info, 0.05 / info);
  EXPECT_NEAR(est.scale(), s_true, 3.0 * std::sqrt(est.variance()) + 1e-3);
  EXPECT_GE(est.updates(), 390);
}

TEST(WheelScale, GrossOutliersAndSlowSamplesDoNotTeachIt) {
  WheelConfig c;
  WheelScaleEstimator est(c);
  for (int i = 0; i < 200; ++i) est.update(0.3, 0.3, 1e-6);
  const double s = est.scale();
  est.update(0.0, 0.3, 1e-6);  // a stuck wheel: 6 sigma of the 5 cm/s wheel noise away
  EXPECT_EQ(est.scale(), s);
  est.update(0.05, 0.03, 1e-6);  // below min_speed_for_scale
  EXPECT_EQ(est.scale(), s);
  const double var = est.variance();
  est.predict(100.0);
  EXPECT_NEAR(est.variance(), var + 100.0 * c.scale_rw * c.scale_rw, 1e-15);
}

namespace {

ImuTrajectory straight_at(double v, double t0, double t1) {
  ImuTrajectory traj;
  for (double t = t0; t <= t1 + 1e-12; t += 0.005) {
    TrajectorySample s;
    s.t = t;
    s.v_G_I = Eigen::Vector3d(v, 0.0, 0.0);
    s.p_G_I = Eigen::Vector3d(v * t, 0.0, 0.0);
    traj.push(s);
  }
  return traj;
}

}  // namespace

TEST(WheelUpdater, FusesOnlyInLiwAndLearnsTheScaleElsewhere) {
  WheelConfig c;
  c.fuse_in = WheelFusion::kLiw;  // the paper's
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  for (int i = 1; i <= 50; ++i) {
    WheelSample s;
    s.t = 0.02 * i;
    s.v_W = Eigen::Vector3d(0.3 * 1.05, 0.0, 0.0);  // the wheel reads 5 % high
    EXPECT_TRUE(up.add(s, 0.0));
  }
  const ImuTrajectory traj = straight_at(0.3, 0.0, 1.0);
  State x;
  x.v_G_I = Eigen::Vector3d(0.3, 0.0, 0.0);
  StateMat P = StateMat::Identity() * 1e-6;
  std::vector<MeasurementModel*> models;
  EXPECT_EQ(up.collect(0.0, 0.5, traj, x, P, Mode::kLIO, models), 0);
  EXPECT_TRUE(models.empty()) << "the paper fuses the wheel only in LIW";
  up.learn_scale(0.5, x, P, Mode::kLIO, true);
  EXPECT_GT(up.scale(), 1.0) << "25 samples at +5 % move the scale up";
  up.prune_through(0.5);
  EXPECT_EQ(up.collect(0.5, 1.0, traj, x, P, Mode::kLIW, models), 25);
  ASSERT_EQ(models.size(), 1u);
  NormalEquations ne;
  LinearizeContext ctx;
  const RowCounts counts = models[0]->linearize(x, ctx, ne);
  EXPECT_EQ(counts.used, 25);
  EXPECT_EQ(ne.rows, 75);  // forward + two NHC rows per sample
  const double s = up.scale();
  up.learn_scale(0.5, x, P, Mode::kLIW, true);
  EXPECT_EQ(up.scale(), s) << "LIW does not learn the scale from itself";
}

/// A straight drive at forward speed v for the scale-stretch tests: samples at 50 Hz for `seconds`, the IMU
/// trajectory, and a belief moving at v with a small covariance.
struct StraightDrive {
  /// `reading(t)`: the wheel's reading over the true speed v (1 when not given).
  StraightDrive(WheelUpdater& updater, double v, double seconds, const std::function<double(double)>& reading = {})
      : up(updater), traj(straight_at(v, 0.0, seconds)) {
    for (int i = 1; i <= static_cast<int>(seconds * 50.0); ++i) {
      WheelSample s;
      s.t = 0.02 * i;
      s.v_W = Eigen::Vector3d(v * (reading ? reading(s.t) : 1.0), 0.0, 0.0);
      EXPECT_TRUE(up.add(s, 0.0));
    }
    b.x.v_G_I = Eigen::Vector3d(v, 0.0, 0.0);
    b.P = StateMat::Identity() * 1e-6;
  }
  /// n epochs of 0.1 s in `mode`: collect, the scale's stretch, learn_scale on a valid posterior (teach: the
  /// LiDAR pins the motion); returns how many samples were collected in all.
  int epochs(int n, Mode mode, bool stretch = true) {
    int collected = 0;
    for (int k = 0; k < n; ++k, t += dt) {
      std::vector<MeasurementModel*> models;
      collected += up.collect(t, t + dt, traj, b.x, b.P, mode, models);
      if (stretch) up.add_scale_drift(b);
      up.learn_scale(dt, b.x, b.P, mode, true);
      up.prune_through(t + dt);
    }
    return collected;
  }
  WheelUpdater& up;
  ImuTrajectory traj;
  FilterState b;
  double t = 0.0;
  const double dt = 0.1;
};

// The scale's error is one for a whole LIW stretch: the position along the wheel's axis (and the map built from
// it, a common shift) gains var_s D^2 after D metres, not var_s D^2 / n as n independent samples would give; the
// stretch restarts when the scale is taught again.
TEST(WheelUpdater, TheScaleErrorIsOneForTheWholeStretch) {
  WheelConfig c;
  c.fuse_in = WheelFusion::kLiw;  // LIO teaches, LIW fuses
  c.scale_rw = 0.0;               // var_s constant: the closed form var_s D^2
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  const double var_s = c.scale_std * c.scale_std;
  StraightDrive drive(up, 1.0, 3.0);
  const StateMat P0 = drive.b.P;
  drive.epochs(10, Mode::kLIW);  // 1 m in LIW
  const StateMat dP = drive.b.P - P0;
  const double D = 1.0;
  EXPECT_NEAR(dP(idx::kPos, idx::kPos), var_s * D * D, 1e-9 * var_s);
  EXPECT_NEAR(dP(idx::kPosGM, idx::kPosGM), var_s * D * D, 1e-9 * var_s);
  EXPECT_NEAR(dP(idx::kPos, idx::kPosGM), var_s * D * D, 1e-9 * var_s) << "the robot and the map move together";
  const double along_only = dP.block<3, 3>(idx::kPos, idx::kPos).norm();
  EXPECT_NEAR(along_only, var_s * D * D, 1e-9 * var_s) << "along x only";
  // LIO teaches the scale: the next LIW stretch starts at D = 0 with the taught variance.
  drive.epochs(1, Mode::kLIO, false);
  const StateMat P1 = drive.b.P;
  drive.epochs(1, Mode::kLIW);
  const double added = (drive.b.P - P1)(idx::kPos, idx::kPos);
  EXPECT_GT(added, 0.0);
  EXPECT_LE(added, var_s * 0.1 * 0.1 * (1.0 + 1e-9)) << "D restarted: 0.1^2 var_s' (var_s' <= var_s), not "
                                                       << "(1.1^2 - 1) var_s";
  // Outside LIW (with fuse_in liw) nothing is fused and nothing is added.
  const StateMat P2 = drive.b.P;
  drive.epochs(1, Mode::kLIO);
  EXPECT_EQ((drive.b.P - P2).norm(), 0.0);
}

// With the default fuse_in: always the forward speed is fused in LIO too, and D grows there unless the scale is
// taught; an epoch whose samples the estimator refuses (slower than min_speed_for_scale) does not restart it.
TEST(WheelUpdater, TheStretchGrowsInLioUntilASampleTeachesTheScale) {
  WheelConfig c;  // fuse_in: always
  c.scale_rw = 0.0;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  const double var_s = c.scale_std * c.scale_std;
  const double v_slow = 0.5 * c.min_speed_for_scale;  // below the teaching speed
  StraightDrive drive(up, v_slow, 2.0);
  const StateMat P0 = drive.b.P;
  EXPECT_GT(drive.epochs(20, Mode::kLIO), 0) << "fused in LIO";  // "taught" every epoch, every sample too slow
  const double D = 20 * v_slow * drive.dt;
  EXPECT_NEAR((drive.b.P - P0)(idx::kPos, idx::kPos), var_s * D * D, 1e-9 * var_s * D * D)
      << "no sample was taken, so the stretch never restarted";
  EXPECT_EQ(up.scale(), 1.0);
}

// wheel.slip_watch (the default, slip_detect off): a step of the wheel's reading that the IMU does not feel is
// found once, still fused, and from then on the position along the wheel's axis gains what the predicted error
// E = (1 - 1 / 1.2) D after D metres fused adds to E^2 (the estimate is the same as without the watch); the step
// back is found too, and the error then stops growing (the two changes multiply to 1).
TEST(WheelUpdater, AChangeOfTheScaleFoundByTheWatchGrowsTheCovarianceByItsError) {
  WheelConfig c;
  c.slip_detect = false;  // the watch, not the detector
  c.estimate_scale = false;  // no var_s share: the change's term alone
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  // 1 m/s; the wheel reads 20 % more from t = 30 s (after the watch's 20 s warm-up) to 40 s.
  StraightDrive drive(up, 1.0, 50.0, [](double t) { return (t > 30.0 && t <= 40.0) ? 1.2 : 1.0; });
  // Epochs until the next change is found (at most `limit`): its time and size.
  auto next_change = [&](int limit, double& change) {
    for (int k = 0; k < limit; ++k) {
      drive.epochs(1, Mode::kLIW);
      const WheelSlipVerdict& v = up.slip();
      EXPECT_EQ(v.health, WheelHealth::kOk) << "the watch never stops the wheel";
      if (v.event) {
        EXPECT_STREQ(v.event, "wheel_change");
        change = v.change;
        return drive.t;
      }
    }
    return -1.0;
  };
  double change = 0.0;
  const double t_found = next_change(350, change);
  ASSERT_GT(t_found, 30.0) << "found after the step";
  EXPECT_LT(t_found, 34.0) << "within the window of the step";
  EXPECT_NEAR(change, 0.2, 1e-6) << "the IMU says 1 m/s, the wheel 1.2";
  const StateMat P0 = drive.b.P;
  drive.epochs(50, Mode::kLIW);     // 5 s
  // The change counts from the start of the epoch it was found in (0.12 m before P0): 1.2 m fused are 1 m true,
  // E = (1 - 1 / 1.2) (0.12 + D) after D more metres fused at the wheel's 1.2 m/s (scale 1).
  const double dd = 0.1 * 1.2, D = 50 * dd, rate = 1.0 - 1.0 / (1.0 + change);
  const double added = rate * rate * ((dd + D) * (dd + D) - dd * dd);
  EXPECT_NEAR((drive.b.P - P0)(idx::kPos, idx::kPos), added, 1e-9 * added) << "E^2 after D metres";
  EXPECT_NEAR((drive.b.P - P0)(idx::kPos, idx::kPosGM), added, 1e-9 * added) << "the robot and the map together";
  const double along_only = (drive.b.P - P0).block<3, 3>(idx::kPos, idx::kPos).norm();
  EXPECT_NEAR(along_only, added, 1e-9 * added) << "along x only";
  double back = 0.0;
  const double t_back = next_change(100, back);
  EXPECT_GT(t_back, 40.0) << "one change, reported once, until the step back";
  EXPECT_LT(t_back, 44.0);
  EXPECT_NEAR(back, 1.0 / 1.2 - 1.0, 1e-6) << "relative to the reading before: 1 / 1.2";
  drive.epochs(1, Mode::kLIW);  // the epoch after the one that found it
  const StateMat P1 = drive.b.P;
  drive.epochs(30, Mode::kLIW);
  EXPECT_NEAR((drive.b.P - P1)(idx::kPos, idx::kPos), 0.0, 1e-12) << "the reading is right again: E holds";
}

// When UWB fixes the position after a change was found (pipeline: a valid update that used ranges or positions),
// the error the change made so far is observed: E restarts from 0, and only the reading factor f (kept) grows it
// again, by (1 - 1 / f)^2 (D'^2) over the D' metres fused since, not by what the grown E would add.
TEST(WheelUpdater, AUwbFixRestartsThePredictedErrorButKeepsTheChange) {
  WheelConfig c;
  c.slip_detect = false;  // the watch, not the detector
  c.estimate_scale = false;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  StraightDrive drive(up, 1.0, 45.0, [](double t) { return t > 30.0 ? 1.2 : 1.0; });  // the step never ends
  double change = 0.0;
  for (int k = 0; k < 350 && change == 0.0; ++k) {
    drive.epochs(1, Mode::kLIW);
    change = up.slip().change;
  }
  ASSERT_NEAR(change, 0.2, 1e-6) << "found";
  drive.epochs(30, Mode::kLIW);  // 3 s more: E = (1 - 1 / 1.2) x 3.7 m fused, about 0.6 m
  const double rate = 1.0 - 1.0 / 1.2, dd = 0.1 * 1.2;
  // Unfixed, the next epoch adds E(D + dd)^2 - E(D)^2 with E(D) = rate x (31 epochs of dd).
  const double e_now = rate * 31 * dd;
  const double unfixed = (e_now + rate * dd) * (e_now + rate * dd) - e_now * e_now;
  up.position_fixed();
  StateMat P0 = drive.b.P;
  drive.epochs(1, Mode::kLIW);
  const double first = (drive.b.P - P0)(idx::kPos, idx::kPos);
  EXPECT_NEAR(first, rate * rate * dd * dd, 1e-9 * first) << "E from 0 after the fix";
  EXPECT_LT(first, 0.1 * unfixed) << "the grown E no longer adds 2 E dE per epoch";
  P0 = drive.b.P;
  drive.epochs(9, Mode::kLIW);
  const double D = 10 * dd;
  EXPECT_NEAR((drive.b.P - P0)(idx::kPos, idx::kPos), rate * rate * (D * D - dd * dd), 1e-9 * rate * rate * D * D)
      << "the change still grows the error: the product is kept";
}

// The watch tests only in LIW: with fuse_in: always the wheel is fused in LIO too, but a step of its reading there
// is neither reported nor counted (the LiDAR sees the motion and teaches the scale); the same step in LIW is.
TEST(WheelUpdater, TheWatchTestsOnlyInLiw) {
  WheelConfig c;  // fuse_in: always
  c.slip_detect = false;  // the watch, not the detector
  c.estimate_scale = false;
  for (const Mode mode : {Mode::kLIO, Mode::kLIW}) {
    WheelUpdater up(c, false, ImuConfig{}.accel_noise);
    StraightDrive drive(up, 1.0, 40.0, [](double t) { return t > 30.0 ? 1.2 : 1.0; });
    const StateMat P0 = drive.b.P;
    int changes = 0, fused = 0;
    for (int k = 0; k < 390; ++k) {
      fused += drive.epochs(1, mode);
      changes += up.slip().event != nullptr;
    }
    EXPECT_GT(fused, 0) << to_string(mode) << ": fused";
    if (mode == Mode::kLIO) {
      EXPECT_EQ(changes, 0) << "LIO: not tested";
      EXPECT_EQ((drive.b.P - P0).norm(), 0.0) << "LIO: nothing added";
    } else {
      EXPECT_EQ(changes, 1) << "LIW: the step is found once";
      EXPECT_GT((drive.b.P - P0)(idx::kPos, idx::kPos), 0.0) << "LIW: its error counted";
    }
  }
}

// slip_watch with wheel.forward_delay: the zeros of a stuck wheel never come due (the samples taken after the epoch
// before it are dropped when it is found, those before its release when it turns again), and the good samples
// fused late all agree with the drive.
TEST(WheelUpdater, AStuckWheelsZerosAreNeverFusedLate) {
  WheelConfig c;
  c.slip_detect = false;  // the watch, not the detector
  c.estimate_scale = false;
  c.forward_delay = 0.5;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  StraightDrive drive(up, 1.0, 40.0, [](double t) { return (t > 30.0 && t <= 33.0) ? 0.0 : 1.0; });
  std::vector<std::string> events;
  double worst = 0.0;  // the largest cost a fused model shows at the true state (a zero row: (1 / 0.02)^2 = 2500)
  int rows = 0;
  for (int k = 0; k < 390; ++k, drive.t += drive.dt) {
    std::vector<MeasurementModel*> models;
    up.collect(drive.t, drive.t + drive.dt, drive.traj, drive.b.x, drive.b.P, Mode::kLIW, models);
    if (up.slip().event) events.push_back(std::string(up.slip().event) + "@" + std::to_string(drive.t + drive.dt));
    for (MeasurementModel* m : models) {
      NormalEquations ne;
      rows += m->linearize(drive.b.x, LinearizeContext{}, ne).used;
      worst = std::max(worst, ne.cost);
    }
    up.learn_scale(drive.dt, drive.b.x, drive.b.P, Mode::kLIW, true);
    up.prune_through(drive.t + drive.dt);
  }
  ASSERT_EQ(events.size(), 2u) << (events.empty() ? "" : events.front());
  EXPECT_EQ(events[0].substr(0, 11), "wheel_stuck");
  EXPECT_EQ(events[1].substr(0, 8), "wheel_ok");
  EXPECT_GT(rows, 1000);
  EXPECT_LT(worst, 1.0) << "a zero reading was fused";
}

// Without the watch (and without slip_detect) nothing is tested and nothing is added.
TEST(WheelUpdater, WithoutTheWatchAChangeAddsNothing) {
  WheelConfig c;
  c.slip_detect = false;  // (and without the detector)
  c.estimate_scale = false;
  c.slip_watch = false;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  StraightDrive drive(up, 1.0, 40.0, [](double t) { return t > 30.0 ? 1.2 : 1.0; });
  const StateMat P0 = drive.b.P;
  for (int k = 0; k < 390; ++k) {
    drive.epochs(1, Mode::kLIW);
    EXPECT_EQ(up.slip().event, nullptr);
  }
  EXPECT_EQ((drive.b.P - P0).norm(), 0.0);
}

// wheel.forward_delay: the NHC rows are fused at once, the forward speeds of the samples taken forward_delay ago
// (and only those) as delayed rows whose preintegration over the epochs since predicts them exactly on a straight
// drive at constant speed.
TEST(WheelUpdater, DelayedForwardSpeedsArriveLateAndAgreeWithTheTrajectory) {
  WheelConfig c;
  c.slip_detect = false;  // the delay alone
  c.estimate_scale = false;
  c.forward_delay = 0.3;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  for (int i = 1; i <= 75; ++i) {  // 50 Hz for 1.5 s
    WheelSample s;
    s.t = 0.02 * i;
    s.v_W = Eigen::Vector3d(0.3, 0.0, 0.0);
    ASSERT_TRUE(up.add(s, 0.0));
  }
  StateMat P = StateMat::Identity() * 1e-6;
  int delayed_rows = 0;
  for (int k = 1; k <= 15; ++k) {
    const double t_prev = 0.1 * (k - 1), t_k = 0.1 * k;
    State x;
    x.v_G_I = Eigen::Vector3d(0.3, 0.0, 0.0);
    x.p_G_I = Eigen::Vector3d(0.3 * t_k, 0.0, 0.0);
    std::vector<MeasurementModel*> models;
    const ImuTrajectory traj = straight_at(0.3, t_prev, t_k);
    EXPECT_EQ(up.collect(t_prev, t_k, traj, x, P, Mode::kLIW, models), 5);
    MeasurementModel* nhc_model = nullptr;
    MeasurementModel* delayed = nullptr;
    for (MeasurementModel* m : models) (dynamic_cast<WheelDelayedModel*>(m) ? delayed : nhc_model) = m;
    ASSERT_NE(nhc_model, nullptr);
    NormalEquations nhc;
    LinearizeContext ctx;
    nhc_model->linearize(x, ctx, nhc);
    EXPECT_EQ(nhc.rows, 15) << "t_k = " << t_k << ": five samples' rows, the forward ones with no weight";
    EXPECT_EQ(nhc.HtWH(idx::kVel, idx::kVel), 0.0) << "no forward information at once (the body x is G's x)";
    if (t_k < 0.3 + 0.02 - 1e-9) {
      EXPECT_EQ(delayed, nullptr) << "t_k = " << t_k << ": nothing is old enough yet";
    } else {
      ASSERT_NE(delayed, nullptr) << "t_k = " << t_k;
      NormalEquations ne;
      const RowCounts counts = delayed->linearize(x, ctx, ne);
      delayed_rows += counts.used;
      EXPECT_LT(ne.cost, 1e-12) << "t_k = " << t_k << ": the speed 0.3 s back is the speed now";
      EXPECT_GT(ne.HtWH(idx::kVel, idx::kVel), 0.0);
    }
    up.learn_scale(0.1, x, P, Mode::kLIW, true);
    up.prune_through(t_k);
  }
  EXPECT_EQ(delayed_rows, 60) << "the samples of t <= 1.2 s: 1.5 s - forward_delay";
}

// The NHC innovation monitor: per sample the 2-dof NIS of the lateral and vertical rows against the prior, in
// every mode, against its closed form on a straight drive with the prior's velocity 5 cm/s off sideways.
TEST(WheelUpdater, NhcMonitorIsTheClosedFormNisInEveryMode) {
  WheelConfig c;
  c.noise_std = Eigen::Vector3d(0.05, 0.02, 0.03);
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  for (int i = 1; i <= 25; ++i) {
    WheelSample s;
    s.t = 0.02 * i;
    s.v_W = Eigen::Vector3d(0.3, 0.0, 0.0);
    ASSERT_TRUE(up.add(s, 0.0));
  }
  const ImuTrajectory traj = straight_at(0.3, 0.0, 0.5);
  State x;
  x.v_G_I = Eigen::Vector3d(0.3, 0.05, 0.0);
  const double p = 1e-6;
  const StateMat P = StateMat::Identity() * p;
  std::vector<MeasurementModel*> models;
  up.collect(0.0, 0.5, traj, x, P, Mode::kLIO, models);
  // S = H P H^T + R: the lateral row sees the velocity (weight 1) and the rotation through its row of hat(v_I),
  // (v_z, 0, -v_x); the vertical row's (-v_y, v_x, 0) has no common column with it, so S is diagonal.
  const double s_lat = p * (1.0 + 0.3 * 0.3) + 0.02 * 0.02;
  EXPECT_NEAR(up.nhc_nis(), 0.05 * 0.05 / s_lat, 1e-9);
  // No lateral error: 0; the wheel disabled: no value.
  x.v_G_I = Eigen::Vector3d(0.3, 0.0, 0.0);
  up.collect(0.0, 0.5, traj, x, P, Mode::kLIW, models);
  EXPECT_NEAR(up.nhc_nis(), 0.0, 1e-12);
  WheelConfig off = c;
  off.enabled = false;
  WheelUpdater none(off, false, ImuConfig{}.accel_noise);
  none.collect(0.0, 0.5, traj, x, P, Mode::kLIW, models);
  EXPECT_TRUE(std::isnan(none.nhc_nis()));
}

// With wheel.slip_detect the delay is worth something only once the detector tests: during its 20 s warm-up the
// forward speeds are fused at once, then the delay ramps up to forward_delay without a pause in the rows, and at
// the end every sample older than forward_delay has been fused, none younger.
TEST(WheelUpdater, TheDelayRampsUpWhenTheSlipDetectorStartsTesting) {
  WheelConfig c;
  c.estimate_scale = false;
  c.slip_detect = true;
  c.fuse_in = WheelFusion::kLiw;  // what slip_detect needs (a config rule)
  c.forward_delay = 2.0;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  const StateMat P = StateMat::Identity() * 1e-6;
  int total = 0, min_rows = 1000, first_epoch_rows = -1;
  const int epochs = 300;  // 30 s at 10 Hz, 50 Hz wheel
  for (int k = 1; k <= epochs; ++k) {
    const double t_prev = 0.1 * (k - 1), t_k = 0.1 * k;
    for (int j = 1; j <= 5; ++j) {
      WheelSample s;
      s.t = t_prev + 0.02 * j - 0.001;  // inside the epoch whatever the rounding
      s.v_W = Eigen::Vector3d(0.3, 0.0, 0.0);
      ASSERT_TRUE(up.add(s, t_prev));
    }
    State x;
    x.v_G_I = Eigen::Vector3d(0.3, 0.0, 0.0);
    x.p_G_I = Eigen::Vector3d(0.3 * t_k, 0.0, 0.0);
    std::vector<MeasurementModel*> models;
    EXPECT_EQ(up.collect(t_prev, t_k, straight_at(0.3, t_prev, t_k), x, P, Mode::kLIW, models), 5);
    int rows = 0;
    for (MeasurementModel* m : models) {
      if (!dynamic_cast<WheelDelayedModel*>(m)) continue;
      NormalEquations ne;
      LinearizeContext ctx;
      rows = m->linearize(x, ctx, ne).used;
      EXPECT_LT(ne.cost, 1e-12) << "t_k = " << t_k;
    }
    if (k == 1) first_epoch_rows = rows;
    if (k > 1) min_rows = std::min(min_rows, rows);
    total += rows;
    up.learn_scale(0.1, x, P, Mode::kLIW, true);
    up.prune_through(t_k);
  }
  EXPECT_EQ(first_epoch_rows, 5) << "in the warm-up the forward speeds are fused at once";
  EXPECT_GE(min_rows, 3) << "the forward speed never pauses while the delay ramps up (due times at 1.5x)";
  EXPECT_EQ(total, 5 * epochs - 100) << "at the end all samples but the last forward_delay (100 of them) are fused";
}

// wheel.slip_detect fuses the forward speed at once (the default): at a slip's onset the share of the corrections
// that the forward rows made since the detector's older window (3.5 s back) is taken back before the update. On a
// straight drive whose "IMU" says the speed stays 1 m/s (no propagation: each prior is the last posterior) and whose
// wheel ramps to +20 % over 3 s from t = 60 s (the detector's spread learnt for 40 s), the forward rows are linear in the velocity and the NHC rows see no residual,
// so each epoch's share is its whole correction: after the take-back the velocity is the posterior's of the epoch
// 3.5 s before, exactly, and the position moves back by what each share's velocity carried it since,
// -sum dv_j (t - t_j).
TEST(WheelUpdater, AnOnsetTakesBackTheShareOfTheSamplesFusedAtOnce) {
  WheelConfig c;  // slip_detect, forward_delay 0
  c.estimate_scale = false;
  WheelUpdater up(c, false, ImuConfig{}.accel_noise);
  // (a reading that wobbles by 0.5 % keeps every epoch's share nonzero, so that the anchor's epoch matters)
  StraightDrive drive(up, 1.0, 70.0, [](double t) {
    return 1.0 + 0.005 * std::sin(2.0 * t) + 0.2 * std::clamp((t - 60.0) / 3.0, 0.0, 1.0);
  });
  FilterState& b = drive.b;
  b.P(idx::kVel, idx::kVel) = 1e-3;
  struct Epoch {
    double t, v_post, dv;
  };
  std::vector<Epoch> epochs;
  const IekfOptions opts;
  bool found = false;
  for (int k = 0; k < 690 && !found; ++k, drive.t += drive.dt) {
    const double t_k = drive.t + drive.dt;
    std::vector<MeasurementModel*> models;
    up.collect(drive.t, t_k, drive.traj, b.x, b.P, Mode::kLIW, models);
    const State before = b.x;
    up.undo_slip_share(b);
    if (up.slip().event && std::string(up.slip().event) == "wheel_slip") {
      found = true;
      EXPECT_GT(t_k, 60.0);
      EXPECT_LT(t_k, 62.0) << "found while the ramp rises (measured 61.5 s)";
      const Epoch* anchor = nullptr;
      double dp = 0.0;
      for (const Epoch& e : epochs) {
        if (e.t <= t_k - 3.5 + 1e-9) anchor = &e;
        else dp -= e.dv * (t_k - e.t);
      }
      ASSERT_NE(anchor, nullptr);
      EXPECT_GT(before.v_G_I.x() - anchor->v_post, 0.005) << "the ramp's first samples pulled the velocity up";
      EXPECT_NEAR(b.x.v_G_I.x(), anchor->v_post, 1e-9) << "taken back to the posterior 3.5 s before";
      const Epoch* later = anchor + 5;  // 0.5 s after it: the start of the window's older half plus its span
      EXPECT_GT(std::abs(later->v_post - anchor->v_post), 1e-6) << "the anchor's epoch is told apart";
      EXPECT_NEAR(b.x.p_G_I.x() - before.p_G_I.x(), dp, 1e-9) << "and the position its velocity moved";
      EXPECT_LT(dp, -0.001);
      EXPECT_NEAR((b.x.v_G_I - before.v_G_I).tail<2>().norm(), 0.0, 1e-12) << "along the wheel's axis only";
    }
    const double v_prior = b.x.v_G_I.x();
    if (!models.empty()) iterated_update(b.x, b.P, models, opts);
    up.note_share(b.P, true);
    up.learn_scale(drive.dt, b.x, b.P, Mode::kLIW, true);
    up.prune_through(t_k);
    b.P(idx::kVel, idx::kVel) += 1e-4;  // the IMU's velocity noise over the epoch
    epochs.push_back({t_k, b.x.v_G_I.x(), b.x.v_G_I.x() - v_prior});
  }
  EXPECT_TRUE(found) << "the ramp was found";
}

// The slip detector's sensitivity of an epoch's IMU forward-speed change to the estimate before it, against finite
// differences of a propagation over the epoch: v' = v + (R (f - b_a) + g) dt at a constant attitude, the change
// fwd . (R^T v') - fwd . (R^T v), for a perturbed attitude (R Exp(d)), accelerometer bias and gravity.
TEST(WheelUpdater, TheForwardIncrementSensitivityIsTheFiniteDifference) {
  State x;
  x.R_G_I = so3::Exp(Eigen::Vector3d(0.02, -0.03, 0.8));
  x.R_I_W = so3::Exp(Eigen::Vector3d(0.0, 0.01, 0.05));
  x.v_G_I = Eigen::Vector3d(0.9, 0.4, 0.02);
  x.b_a = Eigen::Vector3d(0.01, -0.02, 0.005);
  x.g_G = Eigen::Vector3d(0.0, 0.0, -9.81);
  const double dt = 0.1;
  const Eigen::Vector3d f = -x.R_G_I.transpose() * x.g_G + Eigen::Vector3d(0.05, 0.0, 0.0) + x.b_a;  // 5 cm/s^2
  auto change = [&](const State& s) -> double {
    const Eigen::Vector3d v1 = s.v_G_I + (s.R_G_I * (f - s.b_a) + s.g_G) * dt;
    const Eigen::Vector3d fwd = s.R_I_W.col(0);
    return fwd.dot(s.R_G_I.transpose() * v1) - fwd.dot(s.R_G_I.transpose() * s.v_G_I);
  };
  const Eigen::Matrix<double, 1, 9> a = forward_increment_sensitivity(x, dt);
  constexpr int kBlocks[3] = {idx::kRot, idx::kBa, idx::kGrav};
  const double h = 1e-6;
  for (int b = 0; b < 3; ++b) {
    for (int i = 0; i < 3; ++i) {
      StateVec dx = StateVec::Zero();
      dx(kBlocks[b] + i) = h;
      const double fd = (change(x.boxplus(dx)) - change(x.boxplus(-dx))) / (2.0 * h);
      // (the attitude's column leaves out fwd . [R^T (v' - v)]x, the epoch's own speed change: 5 mm/s here)
      EXPECT_NEAR(a(3 * b + i), fd, b == 0 ? 0.006 : 1e-9) << "block " << b << " axis " << i;
    }
  }
  EXPECT_GT(a.head<3>().norm(), 0.5) << "g dt: about 1 m/s per rad";
}
