#include "liuw/core/pipeline.hpp"

#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "liuw/core/clock_guard.hpp"
#include "liuw/core/divergence_guard.hpp"
#include "liuw/core/epoch_scheduler.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/imu_integrator.hpp"
#include "liuw/core/lidar_updater.hpp"
#include "liuw/core/mode_switch.hpp"
#include "liuw/core/static_initializer.hpp"
#include "liuw/core/uwb_updater.hpp"
#include "liuw/core/uwb_zones.hpp"
#include "liuw/core/wheel_updater.hpp"

namespace liuw {
namespace {

/// A re-entry check found the predicted position off by dp (covariance C). Where the filter's covariance does not
/// cover it (beyond the 99 % of chi2(3)) it was overconfident, and the checked ranges would be fought by the prior:
/// the position and the map anchor's translation (a common shift: the LiDAR measures the pose relative to the map,
/// which drifted with it) are widened before the update, along each direction the ranges determine (C's eigenvectors
/// with a std below 0.2 m; from along the roadway that is the roadway, and the lateral axis when closer) by the
/// offset's part along it plus 0.1 m. Directions the ranges hardly see are left to the LiDAR and the prior.
void widen_for_reentry(const Eigen::Vector3d& dp, const Eigen::Matrix3d& C, StateMat& P) {
  const Eigen::Matrix3d P_p = P.block<3, 3>(idx::kPos, idx::kPos);
  if (dp.dot(P_p.ldlt().solve(dp)) <= 11.34) return;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    if (!(eig.eigenvalues()(i) < 0.2 * 0.2)) continue;
    const Eigen::Vector3d e = eig.eigenvectors().col(i);
    const double a = dp.dot(e);
    S += (a * a + 0.01) * e * e.transpose();
  }
  add_common_position_noise(P, S);
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

struct Pipeline::Impl {
  explicit Impl(const Config& c)
      : cfg(c),
        init(cfg),
        imu(cfg.imu),
        lidar(cfg),
        uwb(cfg.uwb, cfg.T_I_U.estimate),
        wheel(cfg.wheel, cfg.T_I_W.estimate, cfg.imu.accel_noise),
        modes(cfg.uwb, cfg.wheel, cfg.degeneracy, cfg.modes),
        iekf(make_iekf_options(cfg)),
        scheduler(cfg.pipeline),
        clock(cfg.pipeline.clock_jump) {}

  void log(LogLevel l, const std::string& m) const {
    if (logger) logger(l, m);
  }
  /// "t=+12.345 s": seconds since the first message.
  std::string rel(double t) const {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t=%+.3f s", t - t_origin);
    return buf;
  }
  /// Every message's stamp, re-based over clock jumps: the origin of the log's times, and the bound of the buffers
  /// (pipeline.buffer_window behind the newest message: a stream that stops cannot make the others pile up).
  double stamp(Stream s, double t_raw) {
    std::optional<ClockJump> jump;
    const double t = clock.map(s, t_raw, jump);
    if (jump) {
      ++counters.clock_jumps;
      add_event(pending_event, "clock_jump");
      log(LogLevel::kWarn, rel(jump->t_mapped) + ": " + describe(*jump));
    }
    if (std::isnan(t_origin) && std::isfinite(t)) t_origin = t;
    if (!(t > t_newest) || !std::isfinite(t)) return t;
    t_newest = t;
    const double horizon = t_newest - cfg.pipeline.buffer_window;
    counters.wheel_dropped += wheel.drop_before(horizon);
    counters.uwb_dropped += uwb.drop_before(horizon);
    counters.scans_dropped += scheduler.drop_before(horizon);
    return t;
  }
  /// A sample with its stamp re-based; samples older than the last epoch (minus each sensor's max_age) are late.
  template <class Sample>
  Sample restamped(Stream s, Sample x) {
    x.t = stamp(s, x.t);
    return x;
  }
  double last_epoch() const { return initialized ? last_epoch_t : -INFINITY; }

  void add_init_sample(const ImuSample& s);
  void process_epoch(double t_k, const LidarScan* scan);
  bool guard_update(const UpdateResult& up, const FilterState& prior, EpochResult& res);
  void end_epoch(double t_k, Mode mode_now, bool valid, EpochResult& res);
  void note_wheel_health(EpochResult& res);
  void note_reentry(const FilterState& prior, EpochResult& res);
  void locate_in_zone(int zone, double t_k);
  void collect_uwb(double t_prev, double t_k, const ImuTrajectory& traj, Mode mode_now,
                   std::vector<MeasurementModel*>& models, EpochResult& res);
  void apply_heading(EpochResult& res);
  void begin_heading(double t_k);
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
  ClockGuard clock;
  double t_origin = std::numeric_limits<double>::quiet_NaN(), t_newest = -1e300;

  bool initialized = false;
  FilterState belief;
  double last_epoch_t = 0.0;
  DegeneracyResult deg;
  Mode mode = Mode::kInit;
  Counters counters;
  std::string pending_event;
  bool left_zones = false;  // the robot has been outside every UWB zone since the start
  // No surveyed start (init.p_G_I absent) but UWB ranges to anchors: the start position comes from the first zone
  // heard (locate_in_zone); the heading from init.yaw_deg when given.
  bool locate_pending = false;
  bool heading_pending = false;  // a surveyed start without init.yaw_deg: the heading from the first metres
  bool locating = false;  // the re-entry check under way is the start's location
  bool heading_known = true;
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
  const bool ranges = cfg.uwb.enabled && !cfg.uwb.anchors.empty() && cfg.uwb.measurement != UwbMeasurement::kPosition;
  locate_pending = ranges && !cfg.init.p_G_I;
  heading_known = !ranges || cfg.init.yaw_deg.has_value();
  heading_pending = !heading_known && !locate_pending;
  if (!heading_known) {
    log(LogLevel::kWarn, rel(belief.t) + ": the heading is not known (no init.yaw_deg): 0 is assumed until the first " +
                             "metres of motion give it, and scans.csv's heading_known says 0");
  }
  log(LogLevel::kInfo, "initialised at " + rel(belief.t) + init.summary());
  if (init.accel_scale_detected()) log(LogLevel::kWarn, init.units_note());
}

// One epoch of the paper's loop: IMU propagation (eq. 1), the models the mode asks for (LiDAR eq. 14, UWB
// eq. 5-9 in LIU, wheel eq. 10-13 in LIW, or in every mode with wheel.fuse_in: always), the iterated update of eq. (4), the map, degeneracy detection
// (eq. 15-17) and the mode of the next epoch (eq. 18-19).
void Pipeline::Impl::process_epoch(double t_k, const LidarScan* scan) {
  const auto t0 = Clock::now();
  EpochResult res = start_epoch_result(t_k, scan, std::exchange(pending_event, std::string()));
  const double t_prev = last_epoch_t;
  bool imu_gap = false;
  const ImuTrajectory& traj = imu.propagate_to(t_k, belief, imu_gap);
  if (imu_gap) add_event(res.event, "imu_gap");
  lidar.advance_anchor(belief, scan != nullptr);
  FilterState prior = belief;
  const Mode mode_now = (mode == Mode::kInit) ? Mode::kLIO : modes.mode();
  res.uwb_zone = (mode == Mode::kInit) ? 0 : modes.zone();
  res.heading_known = heading_known;
  std::vector<MeasurementModel*> models;
  // Inside a zone but degenerate (a zone in plain roadway; beyond the paper): the LiDAR and the wheel act as in LIW,
  // the UWB as in LIU, so that the spurious along-axis LiDAR information and a drifting IMU velocity do not fight
  // the ranges, which then pass their gate.
  const Mode aid_mode = (mode_now == Mode::kLIU && modes.degenerate() && cfg.wheel.enabled) ? Mode::kLIW : mode_now;
  if (scan) res.points_used = lidar.collect(*scan, t_k, traj, belief.x, aid_mode, deg, models);
  res.ms_preprocess = ms_since(t0);
  const auto t1 = Clock::now();
  collect_uwb(t_prev, t_k, traj, mode_now, models, res);
  prior = belief;  // a located start, a widened covariance or a found heading is what a failed update falls back to
  res.wheel_used = wheel.collect(t_prev, t_k, traj, prior.x, prior.P, aid_mode, models);
  wheel.add_scale_drift(belief);
  wheel.undo_slip_share(belief);
  prior = belief;
  res.wheel_nhc_nis = wheel.nhc_nis();
  note_wheel_health(res);
  const UpdateResult up = models.empty() ? UpdateResult{} : iterated_update(belief.x, belief.P, models, iekf);
  res.iterations = up.iterations;  // what the models used and rejected
  res.converged = up.converged;
  res.matched = lidar.matched(up, models);
  uwb.record(up, models, res);
  note_reentry(prior, res);
  if (uwb.rejection_check()) {
    char buf[128];
    std::snprintf(buf, sizeof buf, ": uwb: zone %d: every range rejected for %.1f s: the next ones are checked jointly",
                  res.uwb_zone, cfg.uwb.reentry_window);
    log(LogLevel::kWarn, rel(res.t) + buf);
  }
  if (scan) res.lidar_info_p_G = lidar.position_information_G(belief.x);
  const bool valid = guard_update(up, prior, res);
  wheel.note_share(belief.P, valid);
  if (valid && res.uwb_ranges_used + res.uwb_positions_used > 0) wheel.position_fixed();
  res.ms_update = ms_since(t1);
  const auto t2 = Clock::now();
  if (scan) lidar.insert(belief.x, res.matched);
  res.ms_map = ms_since(t2);
  deg = lidar.degeneracy(belief, prior, scan != nullptr, deg);
  // The scale is taught only by a velocity the LiDAR pins down along every axis (wheel.teach_ratio x threshold_p):
  // a nearly degenerate LIO velocity is off by more than its covariance says, and LIW would then trust the wrong
  // scale.
  const bool constrained = !deg.degenerate && modes.below(deg, cfg.wheel.teach_ratio);
  wheel.learn_scale(t_k - t_prev, belief.x, belief.P, aid_mode, valid && constrained);
  for (const int zone : uwb.heard()) modes.hear(zone, t_k);
  modes.update(belief.x.p_G_I, deg, t_k);
  if (modes.zone() == 0) left_zones = true;
  end_epoch(t_k, mode_now, valid, res);
  res.ms_total = ms_since(t0);
  if (on_epoch && *on_epoch) (*on_epoch)(res);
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

void Pipeline::Impl::note_wheel_health(EpochResult& res) {
  const WheelSlipVerdict& v = wheel.slip();
  res.wheel_health = v.health;
  if (!v.event) return;
  add_event(res.event, v.event);
  const bool warn = v.health != WheelHealth::kOk || v.reports_change();
  log(warn ? LogLevel::kWarn : LogLevel::kInfo, rel(res.t) + ": " + v.message);
}

/// The UWB's part before the update: the re-entry check when LIU is entered from outside every zone (not the run's
/// start inside one, nor while the ranges are held for the heading), the models, and what they bring about: a
/// widened covariance after a check, the start located (this epoch's ranges then wait for the check), the heading.
void Pipeline::Impl::collect_uwb(double t_prev, double t_k, const ImuTrajectory& traj, Mode mode_now,
                                 std::vector<MeasurementModel*>& models, EpochResult& res) {
  if (mode_now == Mode::kLIU && mode != Mode::kLIU && left_zones && !uwb.holding_for_heading()) uwb.begin_reentry(t_k);
  counters.uwb_dropped += uwb.collect(t_prev, t_k, traj, belief.x, belief.P, mode_now, models);
  if (uwb.reentry().done && uwb.reentry().ok) widen_for_reentry(uwb.reentry().offset, uwb.reentry().offset_cov, belief.P);
  if ((locate_pending || heading_pending) && !uwb.heard().empty()) {
    uwb.withdraw(models);  // gated against the widened prior they would all pass
    if (locate_pending) {
      locate_in_zone(uwb.heard().front(), t_k);
    } else {
      heading_pending = false;
      begin_heading(t_k);
    }
  }
  if (uwb.heading().done) apply_heading(res);
}

void Pipeline::Impl::begin_heading(double t_k) {
  uwb.begin_heading(belief.x.R_G_I * belief.x.p_I_U + belief.x.p_G_I);
  char buf[160];
  std::snprintf(buf, sizeof buf, ": uwb: the ranges of the next %.1f m of motion give the heading", cfg.uwb.heading_distance);
  log(LogLevel::kInfo, rel(t_k) + buf);
}

/// The start was not surveyed: the robot stands in `zone` (0-based), whose ranges just arrived. The state (and the
/// map anchor with it, a common shift) moves to below the zone's anchors with the zone's radius as the position std,
/// and the next uwb.reentry_window of ranges, checked jointly, give the position (uwb_reentry.hpp).
void Pipeline::Impl::locate_in_zone(int zone, double t_k) {
  locate_pending = false;
  const std::vector<UwbZone> zones = uwb_zones(cfg.uwb);
  const std::vector<int> of = anchor_zones(cfg.uwb, zones);
  Eigen::Vector3d guess = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < cfg.uwb.anchors.size(); ++i) {
    if (of[i] != zone) continue;
    guess += cfg.uwb.anchors[i].p_G;
    ++n;
  }
  if (n == 0) return;
  guess = guess / n - Eigen::Vector3d(0, 0, 1.0);  // the tag is below most roof-mounted anchors
  const Eigen::Vector3d shift = guess - (belief.x.R_G_I * belief.x.p_I_U + belief.x.p_G_I);
  belief.x.p_G_I += shift;
  belief.x.p_G_M += shift;
  belief.x.p_G_ref += shift;
  const double r = zones[static_cast<size_t>(zone)].radius;
  add_common_position_noise(belief.P, r * r * Eigen::Matrix3d::Identity());
  guard.accept(belief);
  uwb.begin_reentry(t_k);
  locating = true;
  char buf[200];
  std::snprintf(buf, sizeof buf, ": uwb: no surveyed start (init.p_G_I): locating from zone %d's ranges", zone + 1);
  log(LogLevel::kInfo, rel(t_k) + buf);
}

/// The heading fit of a start without survey (uwb_heading.hpp) came out: the state and the map anchor turn by
/// Rz(psi) about the vertical through p0 and move by t (the G-frame blocks of P turn with them); the yaw gets the
/// fit's uncertainty, shared by the robot and the map built so far.
void Pipeline::Impl::apply_heading(EpochResult& res) {
  const UwbUpdater::Heading& h = uwb.heading();
  char buf[256];
  if (!h.ok) {
    if (h.gave_up) {
      add_event(res.event, "heading_failed");
      std::snprintf(buf, sizeof buf, ": uwb: no heading from %d ranges over %.0f m (%d consistent): it stays unknown",
                    h.held, 3.0 * cfg.uwb.heading_distance, h.fit.inliers);
      log(LogLevel::kWarn, rel(res.t) + buf);
    }
    return;
  }
  const double c = std::cos(h.fit.psi), s = std::sin(h.fit.psi);
  Eigen::Matrix3d Rz;
  Rz << c, -s, 0, s, c, 0, 0, 0, 1;
  auto move = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(h.p0 + Rz * (p - h.p0) + h.fit.t); };
  State& x = belief.x;
  x.R_G_I = Rz * x.R_G_I;
  x.p_G_I = move(x.p_G_I);
  x.v_G_I = Rz * x.v_G_I;
  x.g_G = Rz * x.g_G;
  x.R_G_M = Rz * x.R_G_M;
  x.p_G_M = move(x.p_G_M);
  x.p_G_ref = move(x.p_G_ref);
  StateMat T = StateMat::Identity();
  for (const int b : {idx::kPos, idx::kVel, idx::kGrav, idx::kRotGM, idx::kPosGM}) T.block<3, 3>(b, b) = Rz;
  belief.P = T * belief.P * T.transpose();
  // The fit's (psi, t) covariance: a yaw error about the vertical through p0 turns the robot (body frame), the map
  // (G) and moves both; t moves both.
  Eigen::Matrix<double, kStateDim, 4> J = Eigen::Matrix<double, kStateDim, 4>::Zero();
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ(), c0 = h.p0 + h.fit.t;
  J.block<3, 1>(idx::kRot, 0) = x.R_G_I.transpose() * ez;
  J.block<3, 1>(idx::kRotGM, 0) = ez;
  J.block<3, 1>(idx::kPos, 0) = ez.cross(x.p_G_I - c0);
  J.block<3, 1>(idx::kPosGM, 0) = ez.cross(x.p_G_ref - c0);
  J.block<3, 3>(idx::kPos, 1).setIdentity();
  J.block<3, 3>(idx::kPosGM, 1).setIdentity();
  belief.P += J * h.fit.cov * J.transpose();
  heading_known = true;
  res.heading_known = true;
  add_event(res.event, "heading");
  std::snprintf(buf, sizeof buf,
                ": uwb: heading found from %d of %d ranges over %.1f m: turned by %.2f deg (+- %.2f), moved %.2f m",
                h.fit.inliers, h.held, cfg.uwb.heading_distance, h.fit.psi * 180.0 / M_PI,
                h.fit.psi_std * 180.0 / M_PI, h.fit.t.norm());
  log(LogLevel::kInfo, rel(res.t) + buf);
}

void Pipeline::Impl::note_reentry(const FilterState& prior, EpochResult& res) {
  const UwbUpdater::Reentry& r = uwb.reentry();
  if (!r.done) return;
  char buf[256];
  if (!r.ok) {
    add_event(res.event, "uwb_reentry_failed");
    std::snprintf(buf, sizeof buf,
                  "uwb: zone %d: %d ranges held, no consistent set (%d ranges, %.0f %% of them, from 3 anchors; try %d "
                  "of 3)",
                  res.uwb_zone, r.held, cfg.uwb.reentry_min_ranges, 100.0 * cfg.uwb.reentry_min_share, r.tries);
    log(LogLevel::kWarn, rel(res.t) + ": " + buf);
    return;
  }
  add_event(res.event, "uwb_reentry");
  if (std::exchange(locating, false) && !heading_known) begin_heading(res.t);
  // The correction the checked ranges applied, and its part along the heading (the roadway).
  const Eigen::Vector3d dp = belief.x.p_G_I - prior.x.p_G_I;
  Eigen::Vector3d fwd = prior.x.R_G_I.col(0);
  fwd.z() = 0.0;
  const double along = fwd.norm() > 1e-6 ? dp.dot(fwd.normalized()) : 0.0;
  std::snprintf(buf, sizeof buf,
                "uwb: re-entered zone %d, %d of %d ranges consistent (from %d anchors), corrected %.2f m (%.2f m along "
                "the heading)",
                res.uwb_zone, r.used, r.held, r.anchors, dp.norm(), along);
  log(LogLevel::kInfo, rel(res.t) + ": " + buf);
}

bool Pipeline::Impl::guard_update(const UpdateResult& up, const FilterState& prior, EpochResult& res) {
  const DivergenceGuard::Outcome o = guard.check(up, prior, belief);
  if (o == DivergenceGuard::Outcome::kPosterior) return true;
  add_event(res.event, o == DivergenceGuard::Outcome::kPrior ? "update_rejected" : "reinit");
  log(LogLevel::kError, "filter diverged at " + rel(res.t) + ": " + DivergenceGuard::describe(o));
  return false;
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

void Pipeline::feed_imu(const ImuSample& raw) {
  auto& m = *impl_;
  ImuSample s = m.restamped(Stream::kImu, raw);
  if (!s.gyro.allFinite() || !s.accel.allFinite() || !std::isfinite(s.t) || s.t <= m.scheduler.imu_time()) {
    ++m.counters.imu_dropped;
    return;
  }
  m.scheduler.imu_reached(s.t);
  if (!m.initialized) {
    m.add_init_sample(s);  // raw units: the initializer finds the accelerometer's scale
  } else {
    s.accel *= m.init.accel_scale();
    m.imu.add(s);
  }
  m.try_process();
}

void Pipeline::feed_scan(LidarScan scan) {
  auto& m = *impl_;
  const double t_start = m.stamp(Stream::kScan, scan.t_start);
  scan.t_end += t_start - scan.t_start;
  scan.t_start = t_start;
  // Scans before initialisation are not used.
  if (!m.initialized || !m.scheduler.add(std::move(scan))) ++m.counters.scans_dropped;
  m.try_process();
}

void Pipeline::feed_wheel(const WheelSample& s) {
  auto& m = *impl_;
  if (!m.wheel.add(m.restamped(Stream::kWheel, s), m.last_epoch())) ++m.counters.wheel_dropped;
}

void Pipeline::feed_uwb_range(const UwbRange& r) {
  auto& m = *impl_;
  if (!m.uwb.add(m.restamped(Stream::kUwbRange, r), m.last_epoch())) ++m.counters.uwb_dropped;
}

void Pipeline::feed_uwb_position(const UwbPosition& p) {
  auto& m = *impl_;
  if (!m.uwb.add(m.restamped(Stream::kUwbPosition, p), m.last_epoch())) ++m.counters.uwb_dropped;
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
