// Input faults at the Pipeline API: the data of a short simulated bag (read with io::BagReader) is mutated and
// fed in. Every test checks: no crash, no NaN in any EpochResult, the drop counters count what was dropped,
// and the trajectory stays within a stated bound of groundtruth.tum.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>

#include "fault_util.hpp"
#include "liuw/core/pipeline.hpp"
#include "liuw/io/bag_reader.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::faults {
namespace {

enum class Kind { kImu, kScan, kWheel, kUwbRange, kUwbPos };

/// One message in the order the bag delivered it; `t_feed` decides the feeding order after a mutation.
struct Event {
  Kind kind;
  size_t index;
  double t_feed;
};

/// Everything in the bag, in memory.
struct Recording {
  Config config;
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  std::vector<WheelSample> wheel;
  std::vector<UwbRange> ranges;
  std::vector<UwbPosition> positions;
  std::vector<Event> events;
};

struct RunResult {
  std::vector<EpochResult> epochs;
  Pipeline::Counters counters;
};

/// 12 s of test_short (3 s still, then driving at up to 0.3 m/s next to the UWB anchors), read once per process.
class PipelineFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const std::string sim = dir_->file("sim");
    simulate("test_short", sim, "--duration 12", dir_->path().string());
    if (!fs::exists(sim + "/data.bag")) return;
    rec_ = std::make_unique<Recording>();
    rec_->config = io::load_config(sim + "/config.yaml");
    io::BagReader reader(sim + "/data.bag", rec_->config.topics, rec_->config.lidar);
    io::BagVisitor v;
    auto& r = *rec_;
    v.on_imu = [&r](const ImuSample& s) {
      r.events.push_back({Kind::kImu, r.imu.size(), s.t});
      r.imu.push_back(s);
    };
    v.on_scan = [&r](LidarScan&& s) {
      r.events.push_back({Kind::kScan, r.scans.size(), s.t_start});
      r.scans.push_back(std::move(s));
    };
    v.on_wheel = [&r](const WheelSample& s) {
      r.events.push_back({Kind::kWheel, r.wheel.size(), s.t});
      r.wheel.push_back(s);
    };
    v.on_uwb_range = [&r](const UwbRange& s) {
      r.events.push_back({Kind::kUwbRange, r.ranges.size(), s.t});
      r.ranges.push_back(s);
    };
    v.on_uwb_position = [&r](const UwbPosition& s) {
      r.events.push_back({Kind::kUwbPos, r.positions.size(), s.t});
      r.positions.push_back(s);
    };
    reader.read(v);
    gt_ = std::make_unique<GroundTruth>(sim + "/groundtruth.tum");
  }
  static void TearDownTestSuite() {
    rec_.reset();
    gt_.reset();
    dir_.reset();
  }
  void SetUp() override { ASSERT_TRUE(rec_ && gt_) << "simulation or bag read failed"; }

  /// Feeds `rec` in the order of its events (stable sort by t_feed) and collects every epoch.
  static RunResult feed(Recording rec) {
    std::stable_sort(rec.events.begin(), rec.events.end(),
                     [](const Event& a, const Event& b) { return a.t_feed < b.t_feed; });
    RunResult out;
    Pipeline pipe(rec.config);
    pipe.on_epoch = [&](const EpochResult& e) { out.epochs.push_back(e); };
    for (const Event& e : rec.events) {
      switch (e.kind) {
        case Kind::kImu: pipe.feed_imu(rec.imu[e.index]); break;
        case Kind::kScan: pipe.feed_scan(rec.scans[e.index]); break;
        case Kind::kWheel: pipe.feed_wheel(rec.wheel[e.index]); break;
        case Kind::kUwbRange: pipe.feed_uwb_range(rec.ranges[e.index]); break;
        case Kind::kUwbPos: pipe.feed_uwb_position(rec.positions[e.index]); break;
      }
    }
    pipe.finish();
    out.counters = pipe.counters();
    return out;
  }

  /// No NaN / Inf anywhere in any epoch.
  static void expect_finite(const RunResult& r) {
    for (size_t i = 0; i < r.epochs.size(); ++i) {
      const EpochResult& e = r.epochs[i];
      const bool ok = std::isfinite(e.t) && e.p_G_I.allFinite() && e.q_G_I.coeffs().allFinite() &&
                      e.v_G_I.allFinite() && e.pose_cov.allFinite() && std::isfinite(e.sigma_p_max) &&
                      std::isfinite(e.sigma_r_max) && e.degenerate_dir_p.allFinite() && std::isfinite(e.wheel_scale);
      ASSERT_TRUE(ok) << "epoch " << i << " at t=" << e.t << " has NaN/Inf (event '" << e.event << "')";
    }
  }

  /// Largest position error over all epochs against the ground truth.
  static double max_error(const RunResult& r) {
    double m = 0;
    for (const auto& e : r.epochs) {
      const Eigen::Vector3d g = gt_->position(e.t);
      if (g.allFinite()) m = std::max(m, (e.p_G_I - g).norm());
    }
    return m;
  }
  static double final_error(const RunResult& r) {
    if (r.epochs.empty()) return std::numeric_limits<double>::infinity();
    return (r.epochs.back().p_G_I - gt_->position(r.epochs.back().t)).norm();
  }
  static void report(const char* what, const RunResult& r) {
    std::cout << "[ " << what << " ] epochs " << r.epochs.size() << ", max err " << max_error(r) << " m, final err "
              << final_error(r) << " m; dropped imu " << r.counters.imu_dropped << " scans "
              << r.counters.scans_dropped << " wheel " << r.counters.wheel_dropped << " uwb "
              << r.counters.uwb_dropped << "\n";
  }
  static const RunResult& baseline() {
    static const RunResult b = feed(*rec_);
    return b;
  }

  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<Recording> rec_;
  static std::unique_ptr<GroundTruth> gt_;
};
std::unique_ptr<TempDir> PipelineFaults::dir_;
std::unique_ptr<Recording> PipelineFaults::rec_;
std::unique_ptr<GroundTruth> PipelineFaults::gt_;

// Bound on the clean data (and the reference of the fault tests): the LIU run of 9 s of driving next to the
// anchors stays within 0.15 m of the truth (measured ~0.03 m).
constexpr double kCleanMaxErr = 0.15;
// Bound under an input fault: within 0.2 m of the truth at every epoch (measured 0.04-0.06 m).
constexpr double kFaultMaxErr = 0.2;

TEST_F(PipelineFaults, CleanDataIsTheReference) {
  const RunResult& r = baseline();
  report("clean", r);
  expect_finite(r);
  EXPECT_GT(r.epochs.size(), 80u);  // 12 s at 10 Hz minus initialisation
  EXPECT_EQ(r.counters.imu_dropped, 0u);
  // Scans before the IMU initialisation (the first second) are dropped and counted: about ten at 10 Hz.
  EXPECT_LE(r.counters.scans_dropped, 15u);
  EXPECT_LT(max_error(r), kCleanMaxErr);
}

TEST_F(PipelineFaults, ImuNanSamplesAreDropped) {
  Recording rec = *rec_;
  size_t poisoned = 0;
  for (size_t i = 400; i < rec.imu.size(); i += 97) {  // after initialisation, ~20 samples
    if (poisoned % 2 == 0)
      rec.imu[i].gyro.x() = std::numeric_limits<double>::quiet_NaN();
    else
      rec.imu[i].accel.z() = std::numeric_limits<double>::infinity();
    ++poisoned;
  }
  const RunResult r = feed(rec);
  report("imu nan", r);
  expect_finite(r);
  EXPECT_EQ(r.counters.imu_dropped, poisoned) << "every NaN/Inf IMU sample must be dropped and counted";
  EXPECT_LT(max_error(r), kFaultMaxErr);
}

TEST_F(PipelineFaults, ImuDuplicatedAndBackwardsStampsAreDropped) {
  Recording rec = *rec_;
  size_t bad = 0;
  const size_t n_events = rec.events.size();
  for (size_t k = 0; k < n_events; ++k) {
    const Event e = rec.events[k];
    if (e.kind != Kind::kImu || e.index < 400 || e.index % 101 != 0) continue;
    // A duplicate of this sample right after it, and a sample 0.05 s in the past.
    ImuSample dup = rec.imu[e.index];
    ImuSample back = rec.imu[e.index];
    back.t -= 0.05;
    rec.events.push_back({Kind::kImu, rec.imu.size(), e.t_feed});
    rec.imu.push_back(dup);
    rec.events.push_back({Kind::kImu, rec.imu.size(), e.t_feed});
    rec.imu.push_back(back);
    bad += 2;
  }
  ASSERT_GT(bad, 20u);
  const RunResult r = feed(rec);
  report("imu dup/back", r);
  expect_finite(r);
  EXPECT_EQ(r.counters.imu_dropped, bad) << "each duplicated and each backwards sample is dropped and counted";
  EXPECT_LT(max_error(r), kFaultMaxErr);
}

TEST_F(PipelineFaults, ImuGapOfTwoSeconds) {
  Recording rec = *rec_;
  const double t0 = gt_->t0();
  std::vector<Event> kept;
  for (const Event& e : rec.events)
    if (!(e.kind == Kind::kImu && rec.imu[e.index].t > t0 + 6.0 && rec.imu[e.index].t < t0 + 8.0))
      kept.push_back(e);
  rec.events = kept;
  const RunResult r = feed(rec);
  report("imu gap 2 s", r);
  expect_finite(r);
  bool gap_event = false;
  for (const auto& e : r.epochs) gap_event = gap_event || e.event.find("imu_gap") != std::string::npos;
  // A gap spanning several scan epochs must be reported (a bug once measured it from the state time).
  EXPECT_TRUE(gap_event) << "a 2 s IMU gap (> imu.max_gap) must be reported as an imu_gap event";
  // Bound: 0.5 m at every epoch (2 s without IMU while driving; UWB and LiDAR pull it back; measured 0.04 m).
  EXPECT_LT(max_error(r), 0.5);
  EXPECT_LT(final_error(r), kFaultMaxErr);
}

TEST_F(PipelineFaults, ScansOutOfOrder) {
  Recording rec = *rec_;
  // Swap the feeding order of 8 pairs of consecutive scans after initialisation: scan k+1 comes before scan k.
  std::vector<size_t> scan_events;
  for (size_t k = 0; k < rec.events.size(); ++k)
    if (rec.events[k].kind == Kind::kScan) scan_events.push_back(k);
  size_t swapped = 0;
  for (size_t j = 40; j + 1 < scan_events.size() && swapped < 8; j += 8, ++swapped)
    std::swap(rec.events[scan_events[j]].t_feed, rec.events[scan_events[j + 1]].t_feed);
  const RunResult r = feed(rec);
  report("scans out of order", r);
  expect_finite(r);
  const RunResult& b = baseline();
  // Every scan is either processed or counted as dropped: at most one epoch lost per swap.
  EXPECT_EQ(r.epochs.size() + r.counters.scans_dropped, b.epochs.size() + b.counters.scans_dropped);
  // The late scan of each swapped pair is dropped (older than the last processed one) and counted.
  EXPECT_EQ(r.counters.scans_dropped, b.counters.scans_dropped + swapped);
  for (size_t i = 1; i < r.epochs.size(); ++i) {
    ASSERT_GT(r.epochs[i].t, r.epochs[i - 1].t) << "epochs go back";
  }
  EXPECT_LT(max_error(r), kFaultMaxErr);
}

TEST_F(PipelineFaults, WheelAndUwbShuffledWithinTwoTenths) {
  Recording rec = *rec_;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (Event& e : rec.events)
    if (e.kind == Kind::kWheel || e.kind == Kind::kUwbRange || e.kind == Kind::kUwbPos) e.t_feed += jitter(rng);
  // Lower bound of the drops: each stream must be time-ordered, so a sample not newer than one fed before it of
  // the same stream is dropped (wheel: <= last; ranges: < last; positions: <= last).
  std::stable_sort(rec.events.begin(), rec.events.end(),
                   [](const Event& a, const Event& b) { return a.t_feed < b.t_feed; });
  size_t late_wheel = 0, late_uwb = 0;
  double last_w = -1e300, last_r = -1e300, last_p = -1e300;
  for (const Event& e : rec.events) {
    if (e.kind == Kind::kWheel) {
      const double t = rec.wheel[e.index].t;
      if (t <= last_w) ++late_wheel;
      last_w = std::max(last_w, t);
    } else if (e.kind == Kind::kUwbRange) {
      const double t = rec.ranges[e.index].t;
      if (t < last_r) ++late_uwb;
      last_r = std::max(last_r, t);
    } else if (e.kind == Kind::kUwbPos) {
      const double t = rec.positions[e.index].t;
      if (t <= last_p) ++late_uwb;
      last_p = std::max(last_p, t);
    }
  }
  const RunResult r = feed(rec);
  report("wheel/uwb shuffled", r);
  std::cout << "[ late ] wheel " << late_wheel << " of " << rec.wheel.size() << ", uwb " << late_uwb << " of "
            << rec.ranges.size() + rec.positions.size() << "\n";
  expect_finite(r);
  // Out-of-order samples are re-sorted into the buffer while their epoch is still open; only those arriving
  // after their epoch was processed are dropped (and counted). So some, but fewer than all late ones, drop.
  EXPECT_GT(r.counters.wheel_dropped, 0u);
  EXPECT_LT(r.counters.wheel_dropped, late_wheel);
  EXPECT_LT(r.counters.uwb_dropped, late_uwb);
  EXPECT_LE(r.counters.wheel_dropped, rec.wheel.size());
  EXPECT_LE(r.counters.uwb_dropped, rec.ranges.size() + rec.positions.size());
  EXPECT_EQ(r.counters.imu_dropped, 0u);
  EXPECT_LT(max_error(r), kFaultMaxErr);
}

TEST_F(PipelineFaults, CloudsWithNanPoints) {
  Recording rec = *rec_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t s = 0; s < rec.scans.size(); ++s) {
    auto& pts = rec.scans[s].points;
    for (size_t i = 0; i < pts.size(); i += 10) pts[i].p_L.x() = nan;  // 10 % NaN points in every scan
    if (s == 60)
      for (auto& p : pts) p.p_L = Eigen::Vector3f::Constant(nan);  // one scan entirely NaN
    if (s == 70) pts.clear();                                       // one scan without points
  }
  const RunResult r = feed(rec);
  report("nan points", r);
  expect_finite(r);
  for (const auto& e : r.epochs) {
    ASSERT_LE(e.points_used, e.points_in);
  }
  EXPECT_LT(max_error(r), kFaultMaxErr);
}

}  // namespace
}  // namespace liuw::faults
