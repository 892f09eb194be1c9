#include "liuw/core/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "liuw/core/degeneracy.hpp"
#include "liuw/core/divergence_guard.hpp"
#include "liuw/core/epoch_scheduler.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/imu_integrator.hpp"
#include "liuw/core/lidar_updater.hpp"
#include "liuw/core/mode_switch.hpp"
#include "liuw/core/static_initializer.hpp"
#include "liuw/core/uwb_updater.hpp"
#include "liuw/core/wheel_updater.hpp"

namespace liuw {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
void add_event(std::string& events, const char* event) { events += (events.empty() ? "" : ";") + std::string(event); }

}  // namespace

struct Pipeline::Impl {
  explicit Impl(const Config& c)
      : cfg(c),
        init(cfg),
        imu(cfg.imu),
        lidar(cfg),
        uwb(cfg.uwb, cfg.T_I_U.estimate),
        wheel(cfg.wheel, cfg.T_I_W.estimate),
        modes(cfg.uwb, cfg.wheel, cfg.degeneracy, cfg.modes),
        iekf(make_iekf_options(cfg)),
        scheduler(cfg.pipeline) {}

  void log(LogLevel l, const std::string& m) const {
    if (logger) logger(l, m);
  }
  /// "t=+12.345 s": seconds since the first message.
  std::string rel(double t) const {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t=%+.3f s", t - t_origin);
    return buf;
  }
  /// Every message's stamp: the origin of the log's times, and the bound of the buffers (pipeline.buffer_window
  /// behind the newest message: a stream that stops cannot make the others pile up).
  void note_stamp(double t) {
    if (!std::isfinite(t)) return;
    if (std::isnan(t_origin)) t_origin = t;
    if (t <= t_newest) return;
    t_newest = t;
    const double horizon = t_newest - cfg.pipeline.buffer_window;
    counters.wheel_dropped += wheel.drop_before(horizon);
    counters.uwb_dropped += uwb.drop_before(horizon);
    counters.scans_dropped += scheduler.drop_before(horizon);
  }

  void add_init_sample(const ImuSample& s);
  void process_epoch(double t_k, const LidarScan* scan);
  EpochResult begin_epoch(double t_k, const LidarScan* scan);
  void record(const UpdateResult& up, const std::vector<MeasurementModel*>& models, EpochResult& res) const;
  bool guard_update(const UpdateResult& up, const FilterState& prior, EpochResult& res);
  DegeneracyResult degeneracy(bool has_scan, const FilterState& prior) const;
  void end_epoch(double t_k, Mode mode_now, bool valid, EpochResult& res);
  void try_process();

  const Config cfg;
  LogFn logger;
  StaticInitializer init;
  ImuIntegrator imu;
  LidarUpdater lidar;
  UwbUpdater uwb;
  WheelUpdater wheel;
  ModeSwitch modes;
  DivergenceGuard guard;
  IekfOptions iekf;
  EpochScheduler scheduler;
  double t_origin = std::numeric_limits<double>::quiet_NaN(), t_newest = -1e300;

  bool initialized = false;
  FilterState belief;
  double last_epoch_t = 0.0;
  DegeneracyResult deg;
  Mode mode = Mode::kInit;
  Counters counters;
  std::string pending_event;
  std::function<void(const EpochResult&)>* on_epoch = nullptr;
};

void Pipeline::Impl::add_init_sample(const ImuSample& s) {
  const StaticInitializer::Status st = init.add(s);
  if (st == StaticInitializer::Status::kMoving) log(LogLevel::kWarn, "IMU not stationary yet; waiting to initialise");
  if (st != StaticInitializer::Status::kDone) return;
  belief = init.result();
  imu.start(init.last_sample(), belief.t);
  last_epoch_t = belief.t;
  guard.accept(belief);
  initialized = true;
  pending_event = "init";
  char buf[160];
  std::snprintf(buf, sizeof buf, " (%.6f) from %zu IMU samples: |g|=%.4f gyro bias=%.3g %.3g %.3g", belief.t,
                init.samples_used(), init.gravity_norm(), belief.x.b_g.x(), belief.x.b_g.y(), belief.x.b_g.z());
  log(LogLevel::kInfo, "initialised at " + rel(belief.t) + buf);
}

// One epoch of the paper's loop: IMU propagation (eq. 1), the models the mode asks for (LiDAR eq. 14, UWB
// eq. 5-9 in LIU, wheel eq. 10-13 in LIW), the iterated update of eq. (4), the map, degeneracy detection
// (eq. 15-17) and the mode of the next epoch (eq. 18-19).
void Pipeline::Impl::process_epoch(double t_k, const LidarScan* scan) {
  const auto t0 = Clock::now();
  EpochResult res = begin_epoch(t_k, scan);
  const double t_prev = last_epoch_t;
  bool imu_gap = false;
  const ImuTrajectory& traj = imu.propagate_to(t_k, belief, imu_gap);
  if (imu_gap) add_event(res.event, "imu_gap");
  lidar.advance_anchor(belief, scan != nullptr);
  const FilterState prior = belief;
  const State& x_prior = prior.x;
  const Mode mode_now = (mode == Mode::kInit) ? Mode::kLIO : modes.mode();
  std::vector<MeasurementModel*> models;
  if (scan) res.points_used = lidar.collect(*scan, t_k, traj, belief.x, mode_now, deg, models);
  res.ms_preprocess = ms_since(t0);
  const auto t1 = Clock::now();
  counters.uwb_dropped += uwb.collect(t_prev, t_k, traj, mode_now, models);
  res.wheel_used = wheel.collect(t_prev, t_k, traj, x_prior, mode_now, models);
  const UpdateResult up = models.empty() ? UpdateResult{} : iterated_update(belief.x, belief.P, models, iekf);
  record(up, models, res);
  if (scan) res.lidar_info_p_G = lidar.position_information_G(belief.x);
  const bool valid = guard_update(up, prior, res);
  res.ms_update = ms_since(t1);
  const auto t2 = Clock::now();
  if (scan) lidar.insert(belief.x, res.matched);
  res.ms_map = ms_since(t2);
  deg = degeneracy(scan != nullptr, prior);
  // The scale is taught only by a velocity the LiDAR pins down along every axis (LIW's exit level): a nearly
  // degenerate LIO velocity is off by more than its covariance says, and LIW would then trust the wrong scale.
  const bool constrained = !deg.degenerate && deg.sigma_p_max() < cfg.modes.exit_ratio * cfg.degeneracy.threshold_p;
  wheel.learn_scale(t_k - t_prev, belief.x, belief.P, mode_now, valid && constrained);
  modes.update(belief.x.p_G_I, deg);
  end_epoch(t_k, mode_now, valid, res);
  res.ms_total = ms_since(t0);
  if (on_epoch && *on_epoch) (*on_epoch)(res);
}

EpochResult Pipeline::Impl::begin_epoch(double t_k, const LidarScan* scan) {
  EpochResult res;
  res.t = t_k;
  res.event = std::exchange(pending_event, std::string());
  res.has_lidar = scan != nullptr;
  res.points_in = scan ? scan->points.size() : 0;
  if (!scan) add_event(res.event, "lidar_blackout");
  return res;
}

void Pipeline::Impl::end_epoch(double t_k, Mode mode_now, bool valid, EpochResult& res) {
  mode = mode_now;
  if (valid) guard.accept(belief);
  wheel.prune_through(t_k);
  uwb.prune_through(t_k);
  last_epoch_t = t_k;
  res.mode = mode_now;
  record_posterior(belief, deg, wheel.scale(), res);
}

bool Pipeline::Impl::guard_update(const UpdateResult& up, const FilterState& prior, EpochResult& res) {
  const DivergenceGuard::Outcome o = guard.check(up, prior, belief);
  if (o == DivergenceGuard::Outcome::kPosterior) return true;
  add_event(res.event, o == DivergenceGuard::Outcome::kPrior ? "update_rejected" : "reinit");
  log(LogLevel::kError, "filter diverged at " + rel(res.t) +
                            (o == DivergenceGuard::Outcome::kPrior ? ": the update is rejected, the prior kept"
                                                                   : ": re-initialising from the last good state"));
  return false;
}

// eq. (15)-(17) on the configured pose covariance; an epoch without LiDAR counts as degenerate (the wheel is used).
DegeneracyResult Pipeline::Impl::degeneracy(bool has_scan, const FilterState& prior) const {
  if (!has_scan) return degenerate_without_lidar(deg);
  if (cfg.degeneracy.covariance == DegeneracyCovariance::kPosterior)
    return detect_degeneracy(belief.P.topLeftCorner<6, 6>(), cfg.degeneracy);
  if (cfg.degeneracy.covariance == DegeneracyCovariance::kInformation)
    return detect_degeneracy(lidar.information_covariance(belief.x), cfg.degeneracy);
  return detect_degeneracy(lidar.scan_covariance(prior), cfg.degeneracy);
}

/// What the models used and rejected.
void Pipeline::Impl::record(const UpdateResult& up, const std::vector<MeasurementModel*>& models,
                            EpochResult& res) const {
  res.iterations = up.iterations;
  res.converged = up.converged;
  res.matched = lidar.matched(up, models);
  const UwbEpochCounts u = uwb.counts(up, models);
  res.uwb_ranges_used = u.ranges.used;
  res.uwb_ranges_rejected = u.ranges.rejected;
  res.uwb_positions_used = u.positions.used;
  res.uwb_positions_rejected = u.positions.rejected;
}

void Pipeline::Impl::try_process() {
  while (initialized) {
    std::optional<EpochScheduler::Epoch> e = scheduler.next(last_epoch_t, counters.scans_dropped);
    if (!e) return;
    process_epoch(e->t_k, e->scan ? &*e->scan : nullptr);
  }
}

Pipeline::Pipeline(const Config& config) : impl_(std::make_unique<Impl>(config)) { impl_->on_epoch = &on_epoch; }
Pipeline::~Pipeline() = default;

void Pipeline::feed_imu(const ImuSample& s) {
  auto& m = *impl_;
  m.note_stamp(s.t);
  if (!s.gyro.allFinite() || !s.accel.allFinite() || !std::isfinite(s.t) || s.t <= m.scheduler.imu_time()) {
    ++m.counters.imu_dropped;
    return;
  }
  m.scheduler.imu_reached(s.t);
  if (m.initialized) m.imu.add(s);
  if (!m.initialized) m.add_init_sample(s);
  m.try_process();
}

void Pipeline::feed_scan(LidarScan scan) {
  auto& m = *impl_;
  m.note_stamp(scan.t_start);
  // Scans before initialisation are not used.
  if (!m.initialized || !m.scheduler.add(std::move(scan))) ++m.counters.scans_dropped;
  m.try_process();
}

void Pipeline::feed_wheel(const WheelSample& s) {
  auto& m = *impl_;
  m.note_stamp(s.t);
  if (!m.wheel.add(s, m.initialized ? m.last_epoch_t : -INFINITY)) ++m.counters.wheel_dropped;
}

void Pipeline::feed_uwb_range(const UwbRange& r) {
  auto& m = *impl_;
  m.note_stamp(r.t);
  if (!m.uwb.add(r, m.initialized ? m.last_epoch_t : -INFINITY)) ++m.counters.uwb_dropped;
}

void Pipeline::feed_uwb_position(const UwbPosition& p) {
  auto& m = *impl_;
  m.note_stamp(p.t);
  if (!m.uwb.add(p, m.initialized ? m.last_epoch_t : -INFINITY)) ++m.counters.uwb_dropped;
}

void Pipeline::finish() {
  impl_->try_process();
  impl_->counters.scans_dropped += impl_->scheduler.drop_all();  // scans whose end the IMU never reached
}

const std::vector<Eigen::Vector3f>& Pipeline::last_scan_G() const { return impl_->lidar.last_scan_G(); }
std::vector<Eigen::Vector3f> Pipeline::local_map_points() const { return impl_->lidar.map_points_G(impl_->belief.x); }
void Pipeline::set_logger(LogFn logger) { impl_->logger = std::move(logger); }
bool Pipeline::initialized() const { return impl_->initialized; }
Mode Pipeline::mode() const { return impl_->mode; }
double Pipeline::t_origin() const { return impl_->t_origin; }
Pipeline::Counters Pipeline::counters() const { return impl_->counters; }

}  // namespace liuw
