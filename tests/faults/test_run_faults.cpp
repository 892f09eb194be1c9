// Faults during a run: short `liuw sim` scenarios derived from the shipped fault_* ones (the faults moved to
// the first 25 s), each processed by `liuw run`. Every test checks that the run completes, that no row of
// scans.csv or trajectory.tum holds NaN, that the reaction shows in scans.csv, and a stated error bound.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <regex>
#include <sstream>

#include "fault_util.hpp"
#include "liuw/core/config.hpp"
#include "liuw/eval/consistency.hpp"

namespace liuw::faults {
namespace {

/// Simulates `scenario_yaml` and runs liuw on it; the results stay in the temporary folder of the test.
class RunFaults : public ::testing::Test {
 protected:
  /// `edit_config` rewrites the simulator's config.yaml (which `liuw run` reads next to the bag) before the run.
  void simulate_and_run(const std::string& scenario_yaml, const std::string& run_flags = "",
                        const std::function<std::string(const std::string&)>& edit_config = {}) {
    const std::string scen = dir_.file("scenario.yaml");
    write_text(scen, scenario_yaml);
    sim_ = dir_.file("sim");
    out_ = dir_.file("out");
    simulate(scen, sim_, "", dir_.path().string());
    if (HasFatalFailure()) return;
    if (edit_config) {
      const std::string original = slurp(sim_ + "/config.yaml");
      write_text(sim_ + "/config.sim.yaml", original);
      write_text(sim_ + "/config.yaml", edit_config(original));
      if (HasFatalFailure()) return;
    }
    const CmdResult r = liuw_run(sim_ + "/data.bag", out_, run_flags, dir_.path().string());
    ASSERT_FALSE(r.signaled) << "liuw crashed or hung (signal " << r.signal << "):\n" << r.err;
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::cout << "[ liuw said ] " << r.err;
    scans_ = read_table(out_ + "/scans.csv");
    traj_ = io::read_tum(out_ + "/trajectory.tum");
    expect_table_finite(scans_);
    expect_trajectory_valid(traj_);
    ASSERT_EQ(scans_.rows.size(), traj_.size());
    gt_ = std::make_unique<GroundTruth>(sim_ + "/groundtruth.tum");
    err_ = position_errors(traj_, *gt_);
    std::cout << "[ error ] mean " << err_.mean() << " m, max " << err_.max() << " m over " << err_.t.size()
              << " epochs\n";
  }
  /// Rows of scans.csv whose time (relative to the data start) lies in [t_begin, t_end].
  std::vector<size_t> rows_in(double t_begin, double t_end) const {
    std::vector<size_t> r;
    for (size_t i = 0; i < scans_.rows.size(); ++i) {
      const double t = scans_.num(i, "t") - gt_->t0();
      if (t >= t_begin && t <= t_end) r.push_back(i);
    }
    return r;
  }
  double sum_in(const std::string& col, double t_begin, double t_end) const {
    double s = 0;
    for (size_t i : rows_in(t_begin, t_end)) s += scans_.num(i, col);
    return s;
  }
  /// Rows whose ';'-separated event list holds `ev` (whole: "uwb_reentry" is not "uwb_reentry_failed").
  size_t count_event(const std::string& ev, double t_begin = -1e9, double t_end = 1e9) const {
    size_t n = 0;
    for (size_t i : rows_in(t_begin, t_end)) {
      std::istringstream events(scans_.text(i, "event"));
      bool has = false;
      for (std::string e; std::getline(events, e, ';');) has = has || e == ev;
      n += has;
    }
    return n;
  }
  size_t count_mode(const std::string& mode, double t_begin, double t_end) const {
    size_t n = 0;
    for (size_t i : rows_in(t_begin, t_end)) n += scans_.text(i, "mode") == mode;
    return n;
  }

  TempDir dir_;
  std::string sim_, out_;
  Table scans_;
  std::vector<io::TumPose> traj_;
  std::unique_ptr<GroundTruth> gt_;
  ErrorSeries err_;
};

// All scenarios: the default (paper) layout, 3 s standing still, 0.8 deg azimuth step (half the points of the
// default, to keep the tests fast), UWB anchors around the start unless said otherwise.
const char* kCommon =
    "motion: {still_start: 3.0}\n"
    "lidar: {azimuth_step_deg: 0.8}\n";

TEST_F(RunFaults, LidarBlackoutOfFiveSeconds) {
  // fault_lidar_blackout moved to t = 10-15 s, 22 s of data.
  simulate_and_run(std::string("name: blackout_short\nseed: 21\nduration: 22.0\n") + kCommon +
                   "faults:\n  lidar_blackout: [{t_begin: 10.0, t_end: 15.0}]\n");
  if (HasFatalFailure()) return;
  // The run continues through the blackout on IMU / wheel / UWB: epochs without LiDAR, marked lidar_blackout.
  const size_t blackout_epochs = count_event("lidar_blackout", 10.0, 15.2);
  EXPECT_GE(blackout_epochs, 10u) << "max_lidar_gap 0.3 s: at least ~15 epochs expected in 5 s";
  EXPECT_EQ(count_event("lidar_blackout", 0.0, 9.8), 0u);
  EXPECT_EQ(count_event("lidar_blackout", 15.5, 30.0), 0u);
  // Bounds: < 0.3 m during and at the end of the blackout (measured 0.10 m), < 0.15 m from 5 s after it to the
  // end (measured 0.03 m).
  EXPECT_LT(err_.max_in(10.0, 15.2), 0.3);
  EXPECT_LT(err_.max_in(20.0, 30.0), 0.15);
}

TEST_F(RunFaults, UwbAnchorDropoutAndNlosBurst) {
  // fault_uwb moved: anchor 101 out t = 6-12 s, all anchors out t = 12-15 s, 60 % NLOS burst t = 15-22 s.
  simulate_and_run(std::string("name: uwb_short\nseed: 23\nduration: 24.0\n") + kCommon +
                   "faults:\n"
                   "  uwb_dropout: [{t_begin: 6.0, t_end: 12.0, anchor: 101}, {t_begin: 12.0, t_end: 15.0, anchor: -1}]\n"
                   "  uwb_nlos_burst: [{t_begin: 15.0, t_end: 22.0, prob: 0.6}]\n");
  if (HasFatalFailure()) return;
  // All anchors out: no range is used (allow the 0.2 s max_age at the edges).
  EXPECT_EQ(sum_in("uwb_ranges_used", 12.4, 14.8), 0.0);
  // The NLOS burst: many ranges rejected by the chi2 gate, far more than in the clean stretch of equal length.
  const double rejected_burst = sum_in("uwb_ranges_rejected", 15.0, 22.0);
  const double rejected_clean = sum_in("uwb_ranges_rejected", 4.0, 11.0);
  EXPECT_GE(rejected_burst, 10.0) << "7 s x 10 Hz x 60 % outliers: tens of ranges must be rejected";
  EXPECT_GT(rejected_burst, 2.0 * rejected_clean + 1.0);
  // Bounds: AvgErr (mean position error over the epochs) < 0.1 m (measured 0.024 m), max < 0.25 m (0.09 m).
  EXPECT_LT(err_.mean(), 0.1);
  EXPECT_LT(err_.max(), 0.25);
}

// A plain straight tunnel without structure, end walls or UWB: LiDAR matching is degenerate along the axis
// from the start, so the mode switch goes to LIW and the wheel odometer carries the axis.
const char* kPlainTunnel =
    "tunnel:\n"
    "  start: [-100.0, 0.0, 0.0]\n"
    "  back_wall: false\n"
    "  end_wall: false\n"
    "  segments: [{type: straight, length: 300.0, grade: 0.0, pipe: true}]\n"
    "  structure: []\n"
    "uwb: {enabled: false}\n";

// What this test shows: LIW uses the wheel along the axis (a run that ignored it would not carry the slip error).
// That the slip is believed is today's known weakness; the slip-detection work changes the last bound openly.
TEST_F(RunFaults, LiwUsesTheWheelThroughSlipAndStuckWheel) {
  // fault_wheel moved: +40 % slip t = 8-12 s, stuck wheel (reads 0 while moving) t = 15-18 s, 24 s of data.
  simulate_and_run(std::string("name: wheel_short\nseed: 24\nduration: 24.0\n") + kCommon + kPlainTunnel +
                   "faults:\n"
                   "  wheel_slip: [{t_begin: 8.0, t_end: 12.0, slip: 0.4}]\n"
                   "  wheel_stuck: [{t_begin: 15.0, t_end: 18.0}]\n");
  if (HasFatalFailure()) return;
  const auto faulty = rows_in(8.0, 18.0);
  ASSERT_FALSE(faulty.empty());
  EXPECT_GE(count_mode("LIW", 8.0, 18.0), faulty.size() / 2) << "the plain tunnel must be run in LIW";
  // Bounds: the error stays below 1.2 m through both faults and to the end (measured 0.42 m: LIO slides ~0.3 m
  // while the robot pulls away, because the scan's along-axis information at rest is an artefact of re-observing
  // the first scan's own points; then LIW trusts the wheel along the axis; the stuck wheel (3 s at 0.3 m/s)
  // the stuck-wheel test (slip_detect's, as slip_watch's) holds from its first zero epoch (15.1 s) until it turns
  // again (18.1 s); believed, it cost 0.65 m
  // in all. Before the degeneracy measure came from the scan's own information: 0.54 m).
  EXPECT_LT(err_.max(), 1.2);
  // The wheel is used: the slip error is still there at the end, more than 0.1 m (measured 0.41 m). A run that
  // ignored the wheel in LIW would not carry it.
  EXPECT_GT(err_.at(23.5), 0.1);
}

// Issue 18 end to end: the plain tunnel in LIW for a minute (the slip detector's warm-up and learnt spread), then
// +20 % wheel slip for t = 60-70 s and a stuck wheel for t = 80-83 s. With wheel.slip_detect (the default: the
// forward speed fused at once, the wheel's own share taken out of the detector's IMU reference and taken back at an
// onset) both are found at once and cost next to nothing; so they do with the older opt-in of a 2 s
// wheel.forward_delay; with slip_detect off (slip_watch) the slip is believed.
TEST_F(RunFaults, SlipAndStuckWheelAreFoundAndCostLittleWithSlipDetect) {
  auto replaced = [](std::string y, const std::vector<std::pair<std::string, std::string>>& edits) {
    for (const auto& [from, to] : edits) {
      const size_t at = y.find(from);
      EXPECT_NE(at, std::string::npos) << "the simulator's config.yaml has no '" << from << "'";
      if (at != std::string::npos) y.replace(at, from.size(), to);
    }
    return y;
  };
  simulate_and_run(std::string("name: wheel_slip_e2e\nseed: 25\nduration: 100.0\n") + kCommon + kPlainTunnel +
                       "faults:\n"
                       "  wheel_slip: [{t_begin: 60.0, t_end: 70.0, slip: 0.2}]\n"
                       "  wheel_stuck: [{t_begin: 80.0, t_end: 83.0}]\n",
                   "", [](const std::string& y) { return y; });
  if (HasFatalFailure()) return;
  EXPECT_GE(count_mode("LIW", 20.0, 100.0), rows_in(20.0, 100.0).size() * 9 / 10);
  // Found within 1.5 s (measured 0.3 s), the slip's end too (the wheel's speed drops against the IMU's), the
  // stuck wheel within 1 s (0.1 s, in the epoch whose samples read zero, before they are fused); nothing else.
  auto expect_found = [&](const char* run) {
    SCOPED_TRACE(run);
    EXPECT_EQ(count_event("wheel_slip", 60.0, 61.5), 1u);
    EXPECT_EQ(count_event("wheel_slip", 70.0, 71.5), 1u);
    EXPECT_EQ(count_event("wheel_stuck", 80.0, 81.0), 1u);
    EXPECT_EQ(count_event("wheel_slip") + count_event("wheel_stuck"), 3u) << "no false alarm";
    // The scale re-learnt in the slip (1.2 times the one before) and restored after it.
    auto scale_at = [&](double t) { return sum_in("wheel_scale", t - 0.05, t + 0.05); };
    ASSERT_GT(scale_at(59.0), 0.0);
    EXPECT_NEAR(scale_at(66.0) / scale_at(59.0), 1.2, 0.03);
    EXPECT_DOUBLE_EQ(scale_at(76.0), scale_at(59.0));
  };
  expect_found("slip_detect (the default)");
  // Bounds: the slip adds < 0.1 m (measured 0.08 m; 0.04 m with forward_delay 2 below), the stuck wheel < 0.1 m
  // (0.03 m; 0.01 m), max < 0.6 m (0.38 m; 0.37 m).
  EXPECT_LT(err_.at(76.0) - err_.at(59.0), 0.1);
  EXPECT_LT(err_.at(86.0) - err_.at(79.0), 0.1);
  EXPECT_LT(err_.max(), 0.6);
  const std::string sim_config = slurp(sim_ + "/config.sim.yaml");
  // The opt-in of before: the forward speed fused 2 s late (fuse_in: liw, which the delay needs).
  write_text(dir_.file("delayed.yaml"), replaced(sim_config, {{"forward_delay: 0.0", "forward_delay: 2.0"},
                                                              {"fuse_in: always", "fuse_in: liw"}}));
  const std::string out_delayed = dir_.file("out_delayed");
  const CmdResult rd = liuw_run(sim_ + "/data.bag", out_delayed, "-c '" + dir_.file("delayed.yaml") + "'",
                                dir_.path().string());
  ASSERT_EQ(rd.exit_code, 0) << rd.err;
  const ErrorSeries delayed = position_errors(io::read_tum(out_delayed + "/trajectory.tum"), *gt_);
  scans_ = read_table(out_delayed + "/scans.csv");
  expect_found("forward_delay 2");
  EXPECT_LT(delayed.at(76.0) - delayed.at(59.0), 0.1);
  EXPECT_LT(delayed.at(86.0) - delayed.at(79.0), 0.1);
  std::cout << "[ slip ] added by the slip / the stuck wheel, max: " << err_.at(76.0) - err_.at(59.0) << " / "
            << err_.at(86.0) - err_.at(79.0) << " m, " << err_.max() << " m at once; "
            << delayed.at(76.0) - delayed.at(59.0) << " / " << delayed.at(86.0) - delayed.at(79.0) << " m, "
            << delayed.max() << " m with forward_delay 2\n";
  // The same bag with slip_detect off: the slip costs more than 0.1 m (measured 0.17 m).
  const std::string watched = replaced(sim_config, {{"slip_detect: true", "slip_detect: false"}});
  write_text(dir_.file("watched.yaml"), watched);
  const std::string out_off = dir_.file("out_off");
  const CmdResult r = liuw_run(sim_ + "/data.bag", out_off, "-c '" + dir_.file("watched.yaml") + "'", dir_.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ErrorSeries off = position_errors(io::read_tum(out_off + "/trajectory.tum"), *gt_);
  EXPECT_GT(off.at(76.0) - off.at(59.0), 0.1) << "without slip_detect the slip must be believed";
  // There wheel.slip_watch still finds the slip's start and end (event wheel_change), the wheel is
  // fused through them, and the covariance along the roadway (x) covers what the slip cost: it holds the error the
  // change predicts, about 0.2 x 3 m over the 10 s at 0.3 m/s, beyond what the same run without the watch has (here
  // the scale was never taught, so var_s D^2 is large already). The stuck wheel it finds in the first epoch that
  // reads zero (measured 80.1 s) and holds until it turns again (83.1 s): it then costs next to nothing (measured
  // +0.03 m).
  scans_ = read_table(out_off + "/scans.csv");
  EXPECT_EQ(count_event("wheel_change", 60.0, 61.5), 1u);
  EXPECT_EQ(count_event("wheel_change", 70.0, 71.5), 1u);
  EXPECT_EQ(count_event("wheel_stuck", 80.0, 81.0), 1u) << "within 1 s";
  EXPECT_EQ(count_event("wheel_ok", 83.0, 84.0), 1u) << "released when it turns again";
  std::string found;
  for (size_t i : rows_in(0.0, 1e9)) {
    if (!scans_.text(i, "event").empty()) found += " " + scans_.text(i, "event") + "@" + std::to_string(scans_.num(i, "t") - gt_->t0());
  }
  EXPECT_EQ(count_event("wheel_change"), 2u) << "nothing else (the believed stuck wheel gave an echo):" << found;
  EXPECT_EQ(count_event("wheel_slip") + count_event("wheel_stuck") + count_event("wheel_ok"), 2u) << found;
  EXPECT_LT(off.at(86.0) - off.at(79.0), 0.1) << "the stuck wheel's cost (believed, it moved the estimate ~1 m back)";
  auto sigma_x_at = [&](double t) { return std::sqrt(sum_in("var_px", t - 0.05, t + 0.05)); };
  EXPECT_LT(off.at(76.0), 3.0 * sigma_x_at(76.0)) << "the slip's error inside 3 sigma";
  EXPECT_LT(off.at(99.0), 3.0 * sigma_x_at(99.0)) << "and at the end";
  EXPECT_LT(sigma_x_at(99.0), 3.0) << "but not blown up (measured 1.5 m, 1.4 m without the watch)";
  const double var_watched = sigma_x_at(76.0) * sigma_x_at(76.0), sigma_end_watched = sigma_x_at(99.0);
  write_text(dir_.file("unwatched.yaml"), replaced(watched, {{"slip_watch: true", "slip_watch: false"}}));
  const std::string out_unwatched = dir_.file("out_unwatched");
  const CmdResult r2 = liuw_run(sim_ + "/data.bag", out_unwatched, "-c '" + dir_.file("unwatched.yaml") + "'",
                                dir_.path().string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const ErrorSeries unw = position_errors(io::read_tum(out_unwatched + "/trajectory.tum"), *gt_);
  scans_ = read_table(out_unwatched + "/scans.csv");
  EXPECT_EQ(count_event("wheel_change"), 0u);
  EXPECT_DOUBLE_EQ(unw.at(59.0), off.at(59.0)) << "identical until the first change";
  EXPECT_NEAR(unw.at(76.0), off.at(76.0), 0.01) << "the watch changes the covariance, barely the estimate";
  std::cout << "[ watch ] t = 76 s: error " << off.at(76.0) << " m, sigma_x " << std::sqrt(var_watched)
            << " m with the watch, " << sigma_x_at(76.0) << " m without; t = 99 s: error " << off.at(99.0)
            << " m, sigma_x " << sigma_end_watched << " m with, " << sigma_x_at(99.0) << " m without\n";
  const double predicted = 0.2 * 0.3 * 10.0;
  EXPECT_GT(var_watched - sigma_x_at(76.0) * sigma_x_at(76.0), 0.5 * predicted * predicted)
      << "the change's error in the covariance";
}

// Issue 12 on a short alternating drive (plain pipe, 25 m of steel sets, plain again; no UWB): LIW is entered when
// the scan's along-roadway LiDAR information (scans.csv info_xx: the tunnel runs along x) falls below LIW's entry
// level, left when it is back above the exit level, and entered again after the steel sets; and the covariance
// covers the error on every axis (consistency against the simulator's ground truth, as `liuw eval --scans`).
// With degeneracy.covariance: posterior the run never leaves the LIW entered at the start (measured): the
// LIW's projection fed back into the measure.
TEST_F(RunFaults, LiwEndsWhenStructureReturnsAndTheCovarianceCoversTheError) {
  simulate_and_run(std::string("name: alternating_e2e\nseed: 32\nlidar: {azimuth_step_deg: 0.8}\nuwb: {enabled: false}\n") +
                   "tunnel:\n"
                   "  start: [0.0, 0.0, 0.0]\n"
                   "  segments: [{type: straight, length: 260.0, pipe: true}]\n"
                   "  structure: [{segment: 0, s_begin: 110.0, s_end: 135.0, arch_spacing: 2.0, cabinet_spacing: 0,\n"
                   "               prop_spacing: 0, niche_spacing: 0}]\n"
                   "motion: {p_G_I: [5.0, 0.0, 0.971], speed: 1.2, travel: 200.0, still_start: 3.0}\n");
  if (HasFatalFailure()) return;
  const DegeneracyConfig deg;
  const ModeConfig modes;
  const double entry_level = 1.0 / (deg.threshold_p * deg.threshold_p);  // 5.6e3 / m^2: about 5 planes
  const double exit_level = 1.0 / (modes.exit_ratio * deg.threshold_p * modes.exit_ratio * deg.threshold_p);
  const size_t n = scans_.rows.size();
  auto t_of = [&](size_t i) { return scans_.num(i, "t") - gt_->t0(); };
  // The first time from `from` on that the information holds on one side of `level` for min_scans scans.
  auto info_holds = [&](double from, double level, bool above) {
    for (size_t i = 0; i + static_cast<size_t>(modes.min_scans) <= n; ++i) {
      if (t_of(i) < from) continue;
      bool all = true;
      for (int k = 0; k < modes.min_scans; ++k) all = all && ((scans_.num(i + k, "info_xx") > level) == above);
      if (all) return t_of(i + static_cast<size_t>(modes.min_scans) - 1);
    }
    return 1e300;
  };
  std::vector<std::pair<double, double>> liw;  // [begin, end] of each LIW run after the first seconds
  for (size_t i = 0; i < n; ++i) {
    if (t_of(i) < 5.0 || scans_.text(i, "mode") != "LIW") continue;
    if (liw.empty() || scans_.text(i - 1, "mode") != "LIW") liw.emplace_back(t_of(i), t_of(i));
    liw.back().second = t_of(i);
  }
  ASSERT_GE(liw.size(), 2u) << "plain: LIW, steel sets: LIO, plain: LIW";
  const double low1 = info_holds(5.0, entry_level, false), back = info_holds(low1, exit_level, true);
  const double low2 = info_holds(back + 10.0, entry_level, false);
  std::cout << "[ LIW ]";
  for (const auto& r : liw) std::cout << " " << r.first << "-" << r.second << " s";
  std::cout << "; information below the entry level from " << low1 << " s, above the exit level from " << back
            << " s, below again from " << low2 << " s\n";
  // Measured: entered 0.1 s after the information fell, left as it was back (3 scans each), 30 s before the first
  // steel set (x = 110.5 m); after the sets entered again, with one flicker back to LIO for 1 s (the information
  // hovering between the entry and the exit level).
  EXPECT_NEAR(liw[0].first, low1, 1.0);
  EXPECT_LE(liw[0].second - back, 1.0);
  EXPECT_GE(liw[0].second - back, 0.0);
  EXPECT_LT(liw[0].second, (110.0 - 5.0) / 1.2) << "LIW must end before the steel sets";
  // The entry reads the scan's whole position covariance (rotation coupled), info_xx only the along-axis
  // information: the second entry came 3.3 s before info_xx held below the entry level (measured).
  EXPECT_GE(liw[1].first, low2 - 5.0);
  EXPECT_LE(liw[1].first, low2 + 1.0);
  EXPECT_GT(liw[1].first, 3.0 + (135.0 - 5.0) / 1.2) << "not before the end of the steel sets";
  const double t_end = t_of(n - 1);
  double in_liw = 0.0;
  for (size_t k = 1; k < liw.size(); ++k) in_liw += liw[k].second - liw[k].first;
  EXPECT_GT(in_liw, 0.9 * (t_end - low2)) << "after the steel sets LIW holds to the end";
  // Consistency on every axis, G's x / y / z too (measured before lidar.plane_spread_factor 2: along 100 % within
  // 3 sigma with RMS(e/sigma) 0.66, the lowest share vertical 98.3 %, RMS 0.56-1.35): at least 90 % within 3 sigma,
  // RMS between 1/3 and 3.
  const eval::ConsistencyResult c = eval::evaluate_consistency(out_ + "/scans.csv", eval::read_tum(sim_ + "/groundtruth.tum"));
  for (size_t a = 0; a < c.axes.size(); ++a) {
    EXPECT_GE(c.axes[a].share_within_3sigma(), 0.90) << eval::kConsistencyAxes[a];
    EXPECT_GE(c.axes[a].rms_normalized(), 1.0 / 3.0) << eval::kConsistencyAxes[a];
    EXPECT_LE(c.axes[a].rms_normalized(), 3.0) << eval::kConsistencyAxes[a];
  }
  // The along-roadway error with the wheel after 200 m: <= 0.5 % of the distance (measured 0.25 m at most).
  ASSERT_FALSE(c.scans.empty());
  EXPECT_LT(std::abs(c.scans.back().error[0]), 0.005 * 200.0);
}

// Issue 12 (UWB that corrects what it observes) against the layout's own limit: with accelerometer biases of
// 2.5 mg (bias_tilt's), the z sigma at the end of coverage is what scripts/uwb_bound.py computes as the
// Cramer-Rao bound of the ranges received and the start prior (docs/evaluation.md, "What the UWB layout allows").
// Below the bound the filter would claim more than the data hold; well above it, it would waste the ranges.
TEST_F(RunFaults, ZSigmaAtTheEndOfCoverageIsTheLayoutsBound) {
  simulate_and_run(std::string("name: tilt_bound\nseed: 33\nduration: 88.0\n") + kCommon +
                   "imu: {accel_bias: [0.025, -0.025, 0.0]}\nprior: {accel_bias_std: 0.003}\n");
  if (HasFatalFailure()) return;
  size_t last_liu = scans_.rows.size();
  for (size_t i = 0; i < scans_.rows.size(); ++i)
    if (scans_.text(i, "mode") == "LIU") last_liu = i;
  ASSERT_LT(last_liu, scans_.rows.size()) << "never in LIU";
  const double t_end = scans_.num(last_liu, "t");
  ASSERT_LT(t_end, gt_->t0() + 86.0) << "LIU must end inside the data (the tag leaves the sphere at 82.7 s)";
  const CmdResult b = run_cmd("/usr/bin/python3 '" + std::string(LIUW_SOURCE_DIR) + "/scripts/uwb_bound.py' --config '" +
                                  sim_ + "/config.yaml' --trajectory '" + sim_ + "/groundtruth.tum' --ranges '" + sim_ +
                                  "/uwb_ranges_truth.csv'",
                              dir_.path().string());
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(b.out, m, std::regex(R"(ranges \+ start prior +([0-9.]+) +([0-9.]+) +([0-9.]+))")))
      << b.out;
  const double bound_z = std::stod(m[3].str()) / 100.0;
  std::smatch m_end;  // the script's end point: where the tag first leaves the sphere, the filter's LIU end
  ASSERT_TRUE(std::regex_search(b.out, m_end, std::regex(R"(end: t ([0-9.]+) s)"))) << b.out;
  EXPECT_NEAR(std::stod(m_end[1].str()), t_end, 0.5);
  const double sigma_z = std::sqrt(scans_.num(last_liu, "var_pz"));
  const double e_z = scans_.num(last_liu, "z") - gt_->position(t_end).z();
  std::cout << "[ end of coverage ] t " << t_end - gt_->t0() << " s: sigma_z " << sigma_z << " m, bound " << bound_z
            << " m, e_z " << e_z << " m\n";
  // Measured: sigma_z 0.02966 m against the bound's 0.0296 m; e_z +0.049 m (1.6 sigma: over issue 12's 3 cm, as
  // about a third of the seeds must be with this layout).
  EXPECT_GE(sigma_z, 0.95 * bound_z) << "overconfident: below the Cramer-Rao bound";
  EXPECT_LE(sigma_z, 1.25 * bound_z) << "the ranges are not used";
  EXPECT_LE(std::abs(e_z), 3.0 * sigma_z);
}

// Issue 13 end to end: UWB at the start, 100 m of plain roadway in LIW with a +20 % wheel slip over 15 m (about
// 2.6 m of drift along the roadway), then a second anchor cluster around x = 160 m. Its first second of ranges is
// checked jointly and corrects the drift at once; the zone's later ranges pass their gate.
TEST_F(RunFaults, ReentryIntoASecondZoneCorrectsTheDrift) {
  simulate_and_run(std::string("name: reentry_e2e\nseed: 26\nlidar: {azimuth_step_deg: 0.8}\n") +
                   "tunnel:\n"
                   "  segments: [{type: straight, length: 250.0, pipe: true}]\n"
                   "  structure: [{segment: 0, s_begin: 0.0, s_end: 39.0, arch_spacing: 2.0, cabinet_spacing: 9.0,\n"
                   "               prop_spacing: 7.0, niche_spacing: 12.0, crosscuts: [26.0]}]\n"
                   "motion: {speed: 1.0, travel: 185.0, still_start: 3.0}\n"
                   "wheel:\n  slip_zones: [{d_begin: 70.0, d_end: 85.0, slip: 0.2, ramp: 1.0}]\n"
                   "uwb:\n"
                   "  clusters:\n"
                   "    - center: [160.0, 0.0, 2.249]\n"
                   "      radius: 21.0\n"
                   "      anchors:\n"
                   "        - {id: 200, position: [157.420, 1.710, 2.251]}\n"
                   "        - {id: 201, position: [162.690, 1.752, 2.238], bias: 0.04}\n"
                   "        - {id: 202, position: [162.571, -1.468, 2.230]}\n"
                   "        - {id: 203, position: [157.533, -1.521, 0.121]}\n",
                   "", [](std::string y) {
                     // The drift for the zone to correct is the slip's: believed (slip_detect off; it finds the
                     // slip and leaves 0.2 m).
                     const size_t at = y.find("slip_detect: true");
                     EXPECT_NE(at, std::string::npos);
                     if (at != std::string::npos) y.replace(at, 17, "slip_detect: false");
                     return y;
                   });
  if (HasFatalFailure()) return;
  // The truth: when the second zone's ranges begin and end, and how many are clean.
  const Table truth = read_table(sim_ + "/uwb_ranges_truth.csv");
  double t_first = 1e300, t_last = -1e300;
  int clean = 0;
  for (size_t i = 0; i < truth.rows.size(); ++i) {
    if (truth.num(i, "zone") != 2) continue;
    t_first = std::min(t_first, truth.num(i, "t") - gt_->t0());
    t_last = std::max(t_last, truth.num(i, "t") - gt_->t0());
    clean += truth.num(i, "nlos") == 0;
  }
  ASSERT_LT(t_first, t_last);
  EXPECT_GT(err_.at(t_first - 1.0), 1.5) << "the slip must have made a drift for the zone to correct";
  // One check, 1-2 s after the first range (measured 1.5 s): the along-roadway error goes from 2.7 m to 0.00 m;
  // the ranges from 20 m away see the lateral and vertical axes weakly: < 0.3 m from then on (measured 0.20 m),
  // < 0.15 m from 10 s after the first range through the zone (measured 0.09 m).
  EXPECT_EQ(count_event("uwb_reentry_failed"), 0u);
  EXPECT_EQ(count_event("uwb_reentry", t_first, t_first + 2.5), 1u);
  EXPECT_EQ(count_event("uwb_reentry"), 1u);
  EXPECT_LT(err_.max_in(t_first + 2.5, t_last), 0.3);
  EXPECT_LT(err_.max_in(t_first + 10.0, t_last), 0.15);
  // At least 90 % of the zone's clean ranges are used (measured 100 %), none of it before the check.
  double used = 0.0;
  for (size_t i : rows_in(t_first, t_last + 1.0)) used += scans_.num(i, "uwb_zone") == 2 ? scans_.num(i, "uwb_ranges_used") : 0.0;
  EXPECT_GE(used, 0.9 * clean) << used << " of " << clean;
  EXPECT_EQ(sum_in("uwb_ranges_used", t_first - 5.0, t_first + 0.5), 0.0);
}

// A start surveyed 1 m wrong inside the zone: the gate, dividing by the prior's 1 cm, rejects every range; after
// a second of that they are checked jointly and correct the start.
TEST_F(RunFaults, AStartSurveyedOneMetreWrongIsCorrectedWithinSeconds) {
  auto one_metre_off = [](const std::string& yaml) {
    std::string y = yaml;
    const std::string key = "p_G_I: [";
    const size_t at = y.find(key);
    EXPECT_NE(at, std::string::npos) << "the simulator's config.yaml has no init.p_G_I";
    if (at == std::string::npos) return y;
    const size_t b = at + key.size(), e = y.find(',', b);
    y.replace(b, e - b, std::to_string(std::stod(y.substr(b, e - b)) + 1.0));
    return y;
  };
  simulate_and_run(std::string("name: wrong_start\nseed: 27\nduration: 20.0\n") + kCommon, "", one_metre_off);
  if (HasFatalFailure()) return;
  EXPECT_GT(err_.at(1.5), 0.9);
  // Checked and corrected about 2 s after the start (measured 3.1 s after the data's start, the IMU initialised at
  // 1.0 s); <= 0.2 m within 5 s of the start (measured 0.06 m) and to the end.
  EXPECT_EQ(count_event("uwb_reentry", 0.0, 5.0), 1u);
  EXPECT_LT(err_.max_in(5.0, 20.0), 0.2);
  EXPECT_GE(sum_in("uwb_ranges_used", 5.0, 20.0), 0.9 * 10.0 * 15.0) << "10 Hz of ranges, used again";
}

// No surveyed start (issue 13): without init.p_G_I the position comes from the first second of ranges at
// standstill; the heading from init.yaw_deg, and without it the output says the heading is not known.
TEST_F(RunFaults, AStartWithoutSurveyIsLocatedFromTheRanges) {
  auto without = [](const std::string& yaml, const std::string& key) {
    std::string y = yaml;
    const size_t at = y.find("  " + key + ":");
    EXPECT_NE(at, std::string::npos) << "the simulator's config.yaml has no init." << key;
    if (at != std::string::npos) y.erase(at, y.find('\n', at) - at + 1);
    return y;
  };
  simulate_and_run(std::string("name: unsurveyed_start\nseed: 28\nduration: 20.0\n") + kCommon, "",
                   [&](const std::string& y) { return without(y, "p_G_I"); });
  if (HasFatalFailure()) return;
  EXPECT_GT(err_.at(1.05), 1.0) << "before the ranges, the start is below the anchors' centre";
  // Located 1 s after the IMU initialised (measured t = 2.1 s, 0.20 m), <= 0.1 m from 1 s later on (0.05 m).
  EXPECT_EQ(count_event("uwb_reentry", 1.0, 2.5), 1u);
  EXPECT_LT(err_.max_in(2.5, 3.0), 0.3);
  EXPECT_LT(err_.max_in(3.5, 20.0), 0.1);
  for (size_t i : rows_in(0.0, 20.0)) ASSERT_EQ(scans_.num(i, "heading_known"), 1.0) << "init.yaw_deg is given";
  // Neither p_G_I nor yaw_deg: located the same way, and the heading is reported as not known (in these 20 s the
  // robot moves less than uwb.heading_distance, so it is not found either).
  write_text(sim_ + "/config.nosurvey.yaml", without(slurp(sim_ + "/config.yaml"), "yaw_deg"));
  const std::string out2 = dir_.file("out_nosurvey");
  const CmdResult r = liuw_run(sim_ + "/data.bag", out2, "-c '" + sim_ + "/config.nosurvey.yaml'", dir_.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the heading is not known (no init.yaw_deg)"), std::string::npos) << r.err;
  const Table scans2 = read_table(out2 + "/scans.csv");
  ASSERT_FALSE(scans2.rows.empty());
  for (size_t i = 0; i < scans2.rows.size(); ++i) ASSERT_EQ(scans2.num(i, "heading_known"), 0.0);
}

// Neither p_G_I nor yaw_deg, and the anchors' frame G turned by 30 deg from the start's heading (the config's
// anchors and sphere rotated about the origin): the start is located from the ranges at standstill, and the ranges
// of the first uwb.heading_distance (5 m) of motion give the heading.
TEST_F(RunFaults, AStartWithoutSurveyOrHeadingFindsTheHeadingFromTheFirstMetres) {
  const double psi = 30.0 * M_PI / 180.0;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto turned = [&](const std::string& yaml) {
    std::string y;
    std::istringstream in(yaml);
    const std::regex vec(R"((position|sphere_center): \[([^,\]]+), ([^,\]]+), ([^\]]+)\])");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("  p_G_I:", 0) == 0 || line.rfind("  yaw_deg:", 0) == 0) continue;
      std::smatch m;
      if (std::regex_search(line, m, vec)) {
        const Eigen::Vector3d p = Rz * Eigen::Vector3d(std::stod(m[2]), std::stod(m[3]), std::stod(m[4]));
        std::ostringstream v;
        v.precision(10);
        v << m[1] << ": [" << p.x() << ", " << p.y() << ", " << p.z() << "]";
        line = m.prefix().str() + v.str() + m.suffix().str();
      }
      y += line + "\n";
    }
    return y;
  };
  simulate_and_run(std::string("name: unsurveyed_heading\nseed: 29\nduration: 35.0\n") + kCommon, "", turned);
  if (HasFatalFailure()) return;
  ASSERT_EQ(count_event("heading"), 1u);
  double t_heading = 0.0;
  for (size_t i = 0; i < scans_.rows.size(); ++i) {
    if (scans_.text(i, "event") == "heading") t_heading = scans_.num(i, "t");
    EXPECT_EQ(scans_.num(i, "heading_known"), t_heading > 0.0 ? 1.0 : 0.0) << "row " << i;
  }
  // After it (measured 0.4 deg, 0.03 m): the heading within 2 deg, the position within 0.2 m, in the turned frame.
  const std::vector<io::TumPose> gt = io::read_tum(sim_ + "/groundtruth.tum");
  size_t checked = 0;
  for (const io::TumPose& e : traj_) {
    if (e.t < t_heading + 1.0) continue;
    const auto g = std::lower_bound(gt.begin(), gt.end(), e.t, [](const io::TumPose& p, double t) { return p.t < t; });
    if (g == gt.end()) break;
    const Eigen::Matrix3d dR = (Rz * g->q_G_I.toRotationMatrix()).transpose() * e.q_G_I.toRotationMatrix();
    EXPECT_LT(Eigen::AngleAxisd(dR).angle(), 2.0 * M_PI / 180.0) << "t " << e.t;
    EXPECT_LT((e.p_G_I - Rz * g->p_G_I).norm(), 0.2) << "t " << e.t;
    ++checked;
  }
  EXPECT_GT(checked, 20u);
}

TEST_F(RunFaults, ImuGap) {
  // fault_imu_gap moved: no IMU for t = 8-8.5 s and 12-12.2 s, 20 s of data.
  simulate_and_run(std::string("name: imu_gap_short\nseed: 22\nduration: 20.0\n") + kCommon +
                   "faults:\n  imu_gap: [{t_begin: 8.0, t_end: 8.5}, {t_begin: 12.0, t_end: 12.2}]\n");
  if (HasFatalFailure()) return;
  // The 0.5 s gap exceeds imu.max_gap (0.505 s between samples 5 ms apart): reported around t = 8.5 s.
  // A gap spanning scan epochs must be reported (a bug once measured it from the state time).
  EXPECT_GE(count_event("imu_gap", 8.0, 9.0), 1u);
  // Bounds: < 0.3 m everywhere (measured 0.11 m).
  EXPECT_LT(err_.max(), 0.3);
}

}  // namespace
}  // namespace liuw::faults
