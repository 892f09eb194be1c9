#include "liuw/core/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "liuw/core/degeneracy.hpp"
#include "liuw/core/divergence_guard.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/imu_integrator.hpp"
#include "liuw/core/lidar_updater.hpp"
#include "liuw/core/mode_switch.hpp"
#include "liuw/core/static_initializer.hpp"
#include "liuw/core/timed_buffer.hpp"
#include "liuw/core/uwb_updater.hpp"
#include "liuw/core/wheel_updater.hpp"

namespace liuw {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void add_event(std::string& events, const char* event) { events += (events.empty() ? "" : ";") + std::string(event); }

IekfOptions iekf_options(const Config& c) {
  IekfOptions o;
  o.max_iterations = c.iekf.max_iterations;
  o.convergence_eps = c.iekf.convergence_eps;
  auto set_active = [&](int i, bool on) {
    for (int k = 0; k < 3; ++k) o.active[static_cast<size_t>(i + k)] = on;
  };
  set_active(idx::kGrav, c.init.gravity_std > 0.0);
  set_active(idx::kRotIL, c.T_I_L.estimate);
  set_active(idx::kPosIL, c.T_I_L.estimate);
  set_active(idx::kRotIU, false);  // the UWB antenna is a point: its rotation is unobservable
  set_active(idx::kPosIU, c.T_I_U.estimate);
  set_active(idx::kRotIW, c.T_I_W.estimate);
  set_active(idx::kPosIW, c.T_I_W.estimate);
  return o;
}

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
        iekf(iekf_options(cfg)) {}

  void log(LogLevel l, const std::string& m) const {
    if (logger) logger(l, m);
  }
  /// "t=+12.345 s": seconds since the first message.
  std::string rel(double t) const {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t=%+.3f s", t - t_origin);
    return buf;
  }
  void note_stamp(double t) {
    if (std::isnan(t_origin) && std::isfinite(t)) t_origin = t;
  }

  void add_init_sample(const ImuSample& s);
  void process_epoch(double t_k, const LidarScan* scan);
  bool guard_update(const UpdateResult& up, double t_k, EpochResult& res);
  void record(const UpdateResult& up, const std::vector<MeasurementModel*>& models, EpochResult& res) const;
  void record_posterior(EpochResult& res) const;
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
  TimedBuffer<LidarScan> scans;
  double last_imu_t = -1e300, last_scan_t = -1e300;
  double t_origin = std::numeric_limits<double>::quiet_NaN();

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
  scans.prune_through(belief.t);
}

// One epoch of the paper's loop: IMU propagation (eq. 1), the models the mode asks for (LiDAR eq. 14, UWB
// eq. 5-9 in LIU, wheel eq. 10-13 in LIW), the iterated update of eq. (4), the map, degeneracy detection
// (eq. 15-17) and the mode of the next epoch (eq. 18-19).
void Pipeline::Impl::process_epoch(double t_k, const LidarScan* scan) {
  const auto t0 = Clock::now();
  EpochResult res;
  res.t = t_k;
  res.event = std::move(pending_event);
  pending_event.clear();
  const double t_prev = last_epoch_t;
  bool imu_gap = false;
  const ImuTrajectory& traj = imu.propagate_to(t_k, belief, imu_gap);
  if (imu_gap) add_event(res.event, "imu_gap");
  const State x_prior = belief.x;
  const Mode mode_now = (mode == Mode::kInit) ? Mode::kLIO : modes.mode();
  std::vector<MeasurementModel*> models;
  res.has_lidar = scan != nullptr;
  if (scan) {
    res.points_in = scan->points.size();
    res.points_used = lidar.collect(*scan, t_k, traj, belief.x, mode_now, deg, models);
  } else {
    add_event(res.event, "lidar_blackout");
  }
  res.ms_preprocess = ms_since(t0);
  const auto t1 = Clock::now();
  counters.uwb_dropped += uwb.collect(t_prev, t_k, traj, mode_now, models);
  res.wheel_used = wheel.collect(t_prev, t_k, traj, x_prior, mode_now, models);
  const UpdateResult up = models.empty() ? UpdateResult{} : iterated_update(belief.x, belief.P, models, iekf);
  record(up, models, res);
  const bool valid = guard_update(up, t_k, res);
  res.ms_update = ms_since(t1);
  const auto t2 = Clock::now();
  if (scan) lidar.insert(belief.x, res.matched);
  res.ms_map = ms_since(t2);
  wheel.learn_scale(t_k - t_prev, belief.x, belief.P, mode_now, valid);
  deg = detect_degeneracy(belief.P, cfg.degeneracy);
  modes.update(belief.x.p_G_I, deg);
  mode = mode_now;
  if (valid) guard.accept(belief);
  wheel.prune_through(t_k);
  uwb.prune_through(t_k);
  last_epoch_t = t_k;
  res.mode = mode_now;
  record_posterior(res);
  res.ms_total = ms_since(t0);
  if (on_epoch && *on_epoch) (*on_epoch)(res);
}

bool Pipeline::Impl::guard_update(const UpdateResult& up, double t_k, EpochResult& res) {
  if (guard.valid(up, belief)) return true;
  add_event(res.event, "reinit");
  log(LogLevel::kError, "filter diverged at " + rel(t_k) + ": re-initialising from the last good state");
  guard.restore(belief);
  return false;
}

/// The epoch's row: what the models used, and the posterior (pose, covariance, degeneracy are filled after it).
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

void Pipeline::Impl::record_posterior(EpochResult& res) const {
  res.p_G_I = belief.x.p_G_I;
  res.q_G_I = Eigen::Quaterniond(belief.x.R_G_I).normalized();
  res.v_G_I = belief.x.v_G_I;
  res.pose_cov_diag = belief.P.diagonal().head<6>();
  res.sigma_p_max = deg.sigma_p_max();
  res.sigma_r_max = deg.sigma_r_max();
  res.degenerate_dir_p = deg.V_p.col(0);
  res.degenerate = deg.degenerate;
  res.wheel_scale = wheel.scale();
}

void Pipeline::Impl::try_process() {
  while (initialized) {
    // Late scans (ending before the state) cannot be used.
    while (!scans.empty() && scans.front().t_end <= last_epoch_t) {
      scans.take_front();
      ++counters.scans_dropped;
    }
    if (!scans.empty()) {
      if (last_imu_t < scans.front().t_end) return;  // wait for the IMU to pass the scan end
      const LidarScan s = scans.take_front();
      process_epoch(s.t_end, &s);
      continue;
    }
    if (last_imu_t - last_epoch_t > cfg.pipeline.max_lidar_gap + 1e-9) {
      process_epoch(last_epoch_t + cfg.pipeline.max_lidar_gap, nullptr);  // LiDAR blackout epoch
      continue;
    }
    return;
  }
}

Pipeline::Pipeline(const Config& config) : impl_(std::make_unique<Impl>(config)) { impl_->on_epoch = &on_epoch; }
Pipeline::~Pipeline() = default;

void Pipeline::feed_imu(const ImuSample& s) {
  auto& m = *impl_;
  m.note_stamp(s.t);
  if (!s.gyro.allFinite() || !s.accel.allFinite() || !std::isfinite(s.t) || s.t <= m.last_imu_t) {
    ++m.counters.imu_dropped;
    return;
  }
  m.last_imu_t = s.t;
  if (!m.initialized) {
    m.add_init_sample(s);
  } else {
    m.imu.add(s);
  }
  m.try_process();
}

void Pipeline::feed_scan(LidarScan scan) {
  auto& m = *impl_;
  m.note_stamp(scan.t_start);
  if (!std::isfinite(scan.t_end) || scan.t_end <= m.last_scan_t || scan.t_end < scan.t_start) {
    ++m.counters.scans_dropped;
    return;
  }
  m.last_scan_t = scan.t_end;
  if (!m.initialized) {  // scans before initialisation are not used
    ++m.counters.scans_dropped;
    return;
  }
  m.scans.insert(std::move(scan));
  m.try_process();
}

void Pipeline::feed_wheel(const WheelSample& s) {
  auto& m = *impl_;
  m.note_stamp(s.t);
  const bool ok = s.v_W.allFinite() && std::isfinite(s.t) && !(m.initialized && s.t <= m.last_epoch_t) && m.wheel.add(s);
  if (!ok) ++m.counters.wheel_dropped;
}

void Pipeline::feed_uwb_range(const UwbRange& r) {
  auto& m = *impl_;
  m.note_stamp(r.t);
  const bool ok = std::isfinite(r.range) && r.range > 0.0 && std::isfinite(r.t) &&
                  !(m.initialized && r.t <= m.last_epoch_t) && m.uwb.add(r);
  if (!ok) ++m.counters.uwb_dropped;
}

void Pipeline::feed_uwb_position(const UwbPosition& p) {
  auto& m = *impl_;
  m.note_stamp(p.t);
  const bool ok =
      p.p_G_U.allFinite() && std::isfinite(p.t) && !(m.initialized && p.t <= m.last_epoch_t) && m.uwb.add(p);
  if (!ok) ++m.counters.uwb_dropped;
}

void Pipeline::finish() {
  auto& m = *impl_;
  m.try_process();
  // Scans whose end the IMU never reached cannot be processed.
  m.counters.scans_dropped += m.scans.size();
  m.scans.clear();
}

const std::vector<Eigen::Vector3f>& Pipeline::last_scan_G() const { return impl_->lidar.last_scan_G(); }
std::vector<Eigen::Vector3f> Pipeline::local_map_points() const { return impl_->lidar.map().points(); }
void Pipeline::set_logger(LogFn logger) { impl_->logger = std::move(logger); }
bool Pipeline::initialized() const { return impl_->initialized; }
Mode Pipeline::mode() const { return impl_->mode; }
double Pipeline::t_origin() const { return impl_->t_origin; }
Pipeline::Counters Pipeline::counters() const { return impl_->counters; }

}  // namespace liuw
