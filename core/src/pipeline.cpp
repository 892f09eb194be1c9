#include "liuw/core/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <deque>
#include <map>
#include <sstream>

#include "liuw/core/degeneracy.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/imu_propagator.hpp"
#include "liuw/core/lidar_model.hpp"
#include "liuw/core/mode_switch.hpp"
#include "liuw/core/preprocess.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/uwb_model.hpp"
#include "liuw/core/voxel_map.hpp"
#include "liuw/core/wheel_model.hpp"
#include "liuw/core/wheel_scale.hpp"

namespace liuw {

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::kInit: return "INIT";
    case Mode::kLIU: return "LIU";
    case Mode::kLIO: return "LIO";
    case Mode::kLIW: return "LIW";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void set_block_var(StateMat& P, int i, double std) { P.block<3, 3>(i, i) = Eigen::Matrix3d::Identity() * std * std; }

}  // namespace

struct Pipeline::Impl {
  explicit Impl(const Config& c)
      : cfg(c),
        map(c.map),
        lidar(c.lidar, map, c.T_I_L.estimate, c.pipeline.threads),
        uwb(c.uwb, c.T_I_U.estimate),
        wheel(c.wheel, c.T_I_W.estimate),
        scale(c.wheel),
        modes(c.uwb, c.wheel, c.degeneracy, c.modes) {
    for (const auto& a : c.uwb.anchors) anchors[a.id] = a.p_G;
    iekf.max_iterations = c.iekf.max_iterations;
    iekf.convergence_eps = c.iekf.convergence_eps;
    auto set_active = [&](int i, bool on) {
      for (int k = 0; k < 3; ++k) iekf.active[static_cast<size_t>(i + k)] = on;
    };
    set_active(idx::kGrav, c.init.gravity_std > 0.0);
    set_active(idx::kRotIL, c.T_I_L.estimate);
    set_active(idx::kPosIL, c.T_I_L.estimate);
    set_active(idx::kRotIU, false);  // the UWB antenna is a point: its rotation is unobservable
    set_active(idx::kPosIU, c.T_I_U.estimate);
    set_active(idx::kRotIW, c.T_I_W.estimate);
    set_active(idx::kPosIW, c.T_I_W.estimate);
  }

  void log(LogLevel l, const std::string& m) const {
    if (logger) logger(l, m);
  }

  // ---- initialisation from the stationary start ----
  bool try_init();
  // ---- one epoch: propagate, deskew, update (eq. 4), map, degeneracy, mode ----
  void process_epoch(double t_k, const LidarScan* scan);
  void propagate_to(double t_k, std::string& event);
  void try_process();

  Config cfg;
  LogFn logger;
  std::deque<ImuSample> imu;
  std::deque<LidarScan> scans;
  std::deque<WheelSample> wheel_buf;
  std::deque<UwbRange> range_buf;
  std::deque<UwbPosition> pos_buf;
  std::vector<ImuSample> init_buf;
  double last_imu_t = -1e300, last_scan_t = -1e300;

  bool initialized = false;
  State x, x_good;
  StateMat P = StateMat::Zero(), P_good = StateMat::Zero();
  double t_x = 0.0;              // time of the state
  ImuSample u_last;              // last IMU sample consumed (for mean inputs)
  double t_last_imu = 0.0;       // stamp of the last real IMU sample consumed (u_last moves to each t_k)
  double last_epoch_t = 0.0;
  long epoch_count = 0;

  VoxelMap map;
  LidarModel lidar;
  UwbModel uwb;
  WheelModel wheel;
  WheelScaleEstimator scale;
  ModeSwitch modes;
  IekfOptions iekf;
  std::map<int, Eigen::Vector3d> anchors;
  DegeneracyResult deg;
  Mode mode = Mode::kInit;
  ImuTrajectory traj;
  std::vector<Eigen::Vector3f> last_scan_G, points_L;
  Counters counters;
  std::string pending_event;
  std::function<void(const EpochResult&)>* on_epoch = nullptr;
};

bool Pipeline::Impl::try_init() {
  if (init_buf.size() < 2 || init_buf.back().t - init_buf.front().t < cfg.init.stationary_time) return false;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero(), gyr = Eigen::Vector3d::Zero();
  for (const auto& s : init_buf) {
    acc += s.accel;
    gyr += s.gyro;
  }
  const double n = static_cast<double>(init_buf.size());
  acc /= n;
  gyr /= n;
  double var = 0.0;
  for (const auto& s : init_buf) var += std::pow(s.accel.norm() - acc.norm(), 2);
  if (std::sqrt(var / n) > cfg.init.max_accel_std) {  // moving: slide the window
    init_buf.erase(init_buf.begin(), init_buf.begin() + static_cast<long>(init_buf.size() / 2));
    log(LogLevel::kWarn, "IMU not stationary yet; waiting to initialise");
    return false;
  }
  // Roll and pitch from gravity: R_G_I maps the measured specific force direction to +z of G.
  const Eigen::Vector3d z_I = acc.normalized();
  Eigen::Matrix3d R_tilt = Eigen::Quaterniond::FromTwoVectors(z_I, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Yaw from the configuration (the surveyed start heading).
  const Eigen::Vector3d x_G = R_tilt.col(0);
  const double yaw_now = std::atan2(x_G.y(), x_G.x());
  const double yaw = cfg.init.yaw_deg * M_PI / 180.0;
  x.R_G_I = so3::Exp(Eigen::Vector3d(0, 0, yaw - yaw_now)) * R_tilt;
  x.p_G_I = cfg.init.has_pose ? cfg.init.p_G_I : Eigen::Vector3d::Zero();
  x.v_G_I.setZero();
  x.b_g = gyr;
  x.b_a = acc - z_I * cfg.imu.gravity;  // the part of the mean specific force that is not gravity
  x.g_G = Eigen::Vector3d(0, 0, -cfg.imu.gravity);
  x.R_I_L = cfg.T_I_L.q_I_X.toRotationMatrix();
  x.p_I_L = cfg.T_I_L.p_I_X;
  x.R_I_U = cfg.T_I_U.q_I_X.toRotationMatrix();
  x.p_I_U = cfg.T_I_U.p_I_X;
  x.R_I_W = cfg.T_I_W.q_I_X.toRotationMatrix();
  x.p_I_W = cfg.T_I_W.p_I_X;
  P.setZero();
  set_block_var(P, idx::kRot, cfg.init.rot_std);
  P(idx::kRot + 2, idx::kRot + 2) = cfg.init.yaw_std * cfg.init.yaw_std;
  set_block_var(P, idx::kPos, cfg.init.pos_std);
  set_block_var(P, idx::kVel, cfg.init.vel_std);
  set_block_var(P, idx::kBg, cfg.init.gyro_bias_std);
  set_block_var(P, idx::kBa, cfg.init.accel_bias_std);
  set_block_var(P, idx::kGrav, cfg.init.gravity_std);
  if (cfg.T_I_L.estimate) {
    set_block_var(P, idx::kRotIL, cfg.T_I_L.rot_std);
    set_block_var(P, idx::kPosIL, cfg.T_I_L.pos_std);
  }
  if (cfg.T_I_U.estimate) set_block_var(P, idx::kPosIU, cfg.T_I_U.pos_std);
  if (cfg.T_I_W.estimate) {
    set_block_var(P, idx::kRotIW, cfg.T_I_W.rot_std);
    set_block_var(P, idx::kPosIW, cfg.T_I_W.pos_std);
  }
  t_x = init_buf.back().t;
  u_last = init_buf.back();
  t_last_imu = u_last.t;
  last_epoch_t = t_x;
  x_good = x;
  P_good = P;
  initialized = true;
  pending_event = "init";
  std::ostringstream os;
  os << "initialised at t=" << t_x << " from " << init_buf.size() << " IMU samples: |g|=" << acc.norm()
     << " gyro bias=" << gyr.transpose();
  log(LogLevel::kInfo, os.str());
  init_buf.clear();
  // Drop what is older than the state.
  while (!imu.empty() && imu.front().t <= t_x) imu.pop_front();
  while (!scans.empty() && scans.front().t_end <= t_x) scans.pop_front();
  return true;
}

void Pipeline::Impl::propagate_to(double t_k, std::string& event) {
  traj.clear();
  auto record = [&](const ImuSample& a, const ImuSample& b) {
    TrajectorySample s;
    s.t = t_x;
    s.R_G_I = x.R_G_I;
    s.p_G_I = x.p_G_I;
    s.v_G_I = x.v_G_I;
    const Eigen::Vector3d w = 0.5 * (a.gyro + b.gyro) - x.b_g;
    s.omega_I = w;
    s.a_G = x.R_G_I * so3::Exp(0.5 * w * 1e-3) * (0.5 * (a.accel + b.accel) - x.b_a) + x.g_G;
    traj.push(s);
  };
  while (!imu.empty() && imu.front().t <= t_k) {
    const ImuSample s = imu.front();
    imu.pop_front();
    const double dt = s.t - t_x;
    // The gap between consecutive IMU samples (t_x advances every epoch, so dt alone misses a gap that spans
    // several scan epochs).
    if (dt > cfg.imu.max_gap || s.t - t_last_imu > cfg.imu.max_gap)
      event = event.empty() ? "imu_gap" : event + ";imu_gap";
    t_last_imu = s.t;
    if (dt > 0.0) {
      record(u_last, s);
      propagate(x, P, 0.5 * (u_last.gyro + s.gyro), 0.5 * (u_last.accel + s.accel), dt, cfg.imu);
      t_x = s.t;
    }
    u_last = s;
  }
  // Final partial step with the last input held (the next sample lies beyond t_k).
  const double dt = t_k - t_x;
  const ImuSample next = imu.empty() ? u_last : imu.front();
  ImuSample mid = u_last;
  if (!imu.empty() && next.t > u_last.t) {  // interpolate the input at t_k
    const double a = (t_k - u_last.t) / (next.t - u_last.t);
    mid.gyro = u_last.gyro + a * (next.gyro - u_last.gyro);
    mid.accel = u_last.accel + a * (next.accel - u_last.accel);
  }
  record(u_last, mid);
  if (dt > 0.0) {
    propagate(x, P, 0.5 * (u_last.gyro + mid.gyro), 0.5 * (u_last.accel + mid.accel), dt, cfg.imu);
    t_x = t_k;
    mid.t = t_k;
    u_last = mid;
  }
  // A closing sample at t_k so that lookups at t_k use the propagated end state.
  TrajectorySample end;
  end.t = t_x;
  end.R_G_I = x.R_G_I;
  end.p_G_I = x.p_G_I;
  end.v_G_I = x.v_G_I;
  end.omega_I = traj.samples().back().omega_I;
  end.a_G = traj.samples().back().a_G;
  traj.push(end);
}

void Pipeline::Impl::process_epoch(double t_k, const LidarScan* scan) {
  const auto t0 = Clock::now();
  EpochResult res;
  res.t = t_k;
  res.event = pending_event;
  pending_event.clear();
  const double t_prev = last_epoch_t;
  propagate_to(t_k, res.event);
  const State x_prior = x;
  const Mode mode_now = (mode == Mode::kInit) ? Mode::kLIO : modes.mode();

  // LiDAR: preprocess and deskew (backward propagation).
  std::vector<MeasurementModel*> models;
  const bool first_scan = map.num_points() == 0;
  res.has_lidar = scan != nullptr;
  if (scan) {
    res.points_in = scan->points.size();
    const std::vector<LidarPoint> pts = preprocess_scan(*scan, cfg.lidar);
    res.points_used = pts.size();
    if (cfg.lidar.deskew) {
      points_L = deskew(pts, scan->t_start, t_k, traj, x.R_I_L, x.p_I_L);
    } else {
      points_L.resize(pts.size());
      for (size_t i = 0; i < pts.size(); ++i) points_L[i] = pts[i].p_L;
    }
    if (!first_scan) {
      lidar.set_points(&points_L);
      const bool project = mode_now == Mode::kLIW && cfg.degeneracy.project_lidar;
      lidar.set_degenerate_direction(project ? Eigen::Vector3d(deg.V_p.col(0)) : Eigen::Vector3d::Zero());
      models.push_back(&lidar);
    }
  } else {
    points_L.clear();
    res.event = res.event.empty() ? "lidar_blackout" : res.event + ";lidar_blackout";
  }
  res.ms_preprocess = ms_since(t0);

  // UWB (LIU mode): ranges and/or positions taken in (t_prev, t_k], compensated to t_k.
  const auto t1 = Clock::now();
  std::vector<UwbRangeMeas> ranges;
  std::vector<UwbPositionMeas> positions;
  const bool use_uwb = cfg.uwb.enabled && mode_now == Mode::kLIU;
  const bool want_ranges = cfg.uwb.measurement != "position", want_pos = cfg.uwb.measurement != "ranges";
  auto rel_of = [&](double t) {
    RelativePose rp;
    Eigen::Vector3d dv;
    traj.relative(t_k, t, rp.dR, rp.dp, dv);
    return rp;
  };
  for (const auto& r : range_buf) {
    if (!use_uwb || !want_ranges || r.t <= t_prev - cfg.uwb.max_age || r.t > t_k) continue;
    auto it = anchors.find(r.anchor_id);
    if (it == anchors.end()) {
      ++counters.uwb_dropped;
      continue;
    }
    ranges.push_back({it->second, r.range, rel_of(r.t)});
  }
  for (const auto& p : pos_buf) {
    if (!use_uwb || !want_pos || p.t <= t_prev - cfg.uwb.max_age || p.t > t_k) continue;
    positions.push_back({p.p_G_U, rel_of(p.t)});
  }
  const bool have_uwb = !ranges.empty() || !positions.empty();
  uwb.set(std::move(ranges), std::move(positions));
  if (have_uwb) models.push_back(&uwb);

  // Wheel (LIW mode, or always): NHC velocity residuals at each sample's time.
  std::vector<WheelMeas> wmeas;
  const bool use_wheel = cfg.wheel.enabled && (mode_now == Mode::kLIW || cfg.wheel.fuse_in == "always");
  auto gyro_at = [&](double t) {
    // Raw gyro at t from the recorded steps (omega + bias of the state then).
    Eigen::Matrix3d R;
    Eigen::Vector3d p, v;
    const auto& ss = traj.samples();
    auto it = std::upper_bound(ss.begin(), ss.end(), t, [](double tt, const TrajectorySample& s) { return tt < s.t; });
    const TrajectorySample& s = (it == ss.begin()) ? *it : *(it - 1);
    return Eigen::Vector3d(s.omega_I + x_prior.b_g);
  };
  if (use_wheel) {
    const double s = cfg.wheel.estimate_scale ? scale.scale() : 1.0;
    const double var_s = cfg.wheel.estimate_scale ? scale.variance() : 0.0;
    for (const auto& w : wheel_buf) {
      if (w.t <= t_prev || w.t > t_k) continue;
      WheelMeas m;
      m.v_W = Eigen::Vector3d(w.v_W.x() / s, 0.0, 0.0);
      m.extra_var = Eigen::Vector3d(m.v_W.x() * m.v_W.x() * var_s / (s * s), 0.0, 0.0);
      m.gyro = gyro_at(w.t);
      Eigen::Vector3d dp;
      traj.relative(t_k, w.t, m.dR, dp, m.dv);
      wmeas.push_back(m);
    }
  }
  res.wheel_used = static_cast<int>(wmeas.size());
  wheel.set(std::move(wmeas));
  if (res.wheel_used > 0) models.push_back(&wheel);

  // The MAP problem of eq. (4).
  UpdateResult up;
  if (!models.empty()) {
    up = iterated_update(x, P, models, iekf);
    res.iterations = up.iterations;
    res.converged = up.converged;
  }
  if (scan && !first_scan) res.matched = static_cast<size_t>(lidar.matched());
  res.uwb_ranges_used = uwb.ranges_used();
  res.uwb_ranges_rejected = uwb.ranges_rejected();
  res.uwb_positions_used = uwb.positions_used();
  res.uwb_positions_rejected = uwb.positions_rejected();

  // Divergence guard: an invalid state or covariance falls back to the last good state.
  const bool valid = up.ok && x.all_finite() && P.allFinite() && P.diagonal().minCoeff() >= 0.0 &&
                     x.v_G_I.norm() < 50.0;
  if (!valid) {
    res.event = res.event.empty() ? "reinit" : res.event + ";reinit";
    log(LogLevel::kError, "filter diverged at t=" + std::to_string(t_k) + ": re-initialising from the last good state");
    // The last good posterior (one epoch old), with its uncertainty inflated for the time since.
    x = x_good;
    P = P_good;
    P.block<3, 3>(idx::kPos, idx::kPos) += 0.01 * Eigen::Matrix3d::Identity();
    P.block<3, 3>(idx::kVel, idx::kVel) += 0.25 * Eigen::Matrix3d::Identity();
  }
  res.ms_update = ms_since(t1);

  // Map insertion with the posterior pose.
  const auto t2 = Clock::now();
  if (scan) {
    const Eigen::Matrix3d R_G_L = x.R_G_I * x.R_I_L;
    const Eigen::Vector3d p_G_L = x.R_G_I * x.p_I_L + x.p_G_I;
    last_scan_G.resize(points_L.size());
    for (size_t i = 0; i < points_L.size(); ++i)
      last_scan_G[i] = (R_G_L * points_L[i].cast<double>() + p_G_L).cast<float>();
    if (first_scan || res.matched >= static_cast<size_t>(cfg.lidar.min_matches)) map.insert(last_scan_G);
    if (++epoch_count % 10 == 0) map.remove_far(x.p_G_I, cfg.map.local_radius);
  }
  res.ms_map = ms_since(t2);

  // Wheel scale learning while UWB or LiDAR constrain the motion (LIU, LIO).
  if (cfg.wheel.enabled && cfg.wheel.estimate_scale) {
    scale.predict(t_k - t_prev);
    if (mode_now != Mode::kLIW && valid) {
      for (const auto& w : wheel_buf) {
        if (w.t <= t_prev || w.t > t_k) continue;
        WheelMeas m;
        m.gyro = gyro_at(w.t);
        Eigen::Vector3d dp;
        traj.relative(t_k, w.t, m.dR, dp, m.dv);
        Eigen::Matrix<double, 3, 15> H;
        const Eigen::Vector3d v_pred = predicted_wheel_velocity(x, m, &H);
        const Eigen::Matrix3d Pv = P.block<3, 3>(idx::kVel, idx::kVel);
        const double var_v = (H.block<1, 3>(0, 3) * Pv * H.block<1, 3>(0, 3).transpose())(0, 0);
        scale.update(w.v_W.x(), v_pred.x(), var_v);
      }
    }
  }

  // Degeneracy (eq. 15-17) and the mode for the next epoch (eq. 18-19).
  deg = detect_degeneracy(P, cfg.degeneracy);
  modes.update(x.p_G_I, deg);
  mode = mode_now;
  if (valid) {
    x_good = x;
    P_good = P;
  }

  // Drop consumed buffered measurements.
  while (!wheel_buf.empty() && wheel_buf.front().t <= t_k) wheel_buf.pop_front();
  while (!range_buf.empty() && range_buf.front().t <= t_k) range_buf.pop_front();
  while (!pos_buf.empty() && pos_buf.front().t <= t_k) pos_buf.pop_front();
  last_epoch_t = t_k;

  res.mode = mode_now;
  res.p_G_I = x.p_G_I;
  res.q_G_I = Eigen::Quaterniond(x.R_G_I).normalized();
  res.v_G_I = x.v_G_I;
  res.pose_cov_diag = P.diagonal().head<6>();
  res.sigma_p_max = deg.sigma_p_max();
  res.sigma_r_max = deg.sigma_r_max();
  res.degenerate_dir_p = deg.V_p.col(0);
  res.degenerate = deg.degenerate;
  res.wheel_scale = scale.scale();
  res.ms_total = ms_since(t0);
  if (on_epoch && *on_epoch) (*on_epoch)(res);
}

void Pipeline::Impl::try_process() {
  while (true) {
    if (!initialized && !try_init()) return;
    // Late scans (ending before the state) cannot be used.
    while (!scans.empty() && scans.front().t_end <= last_epoch_t) {
      scans.pop_front();
      ++counters.scans_dropped;
    }
    if (!scans.empty()) {
      if (last_imu_t < scans.front().t_end) return;  // wait for the IMU to pass the scan end
      LidarScan s = std::move(scans.front());
      scans.pop_front();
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
  if (!s.gyro.allFinite() || !s.accel.allFinite() || !std::isfinite(s.t) || s.t <= m.last_imu_t) {
    ++m.counters.imu_dropped;
    return;
  }
  m.last_imu_t = s.t;
  if (!m.initialized) {
    m.init_buf.push_back(s);
  } else {
    m.imu.push_back(s);
  }
  m.try_process();
}

void Pipeline::feed_scan(LidarScan scan) {
  auto& m = *impl_;
  if (!std::isfinite(scan.t_end) || scan.t_end <= m.last_scan_t || scan.t_end < scan.t_start) {
    ++m.counters.scans_dropped;
    return;
  }
  m.last_scan_t = scan.t_end;
  if (!m.initialized) {  // scans before initialisation are not used
    ++m.counters.scans_dropped;
    return;
  }
  m.scans.push_back(std::move(scan));
  m.try_process();
}

namespace {

/// Inserts by time: samples may arrive out of order as long as their epoch has not been processed yet.
/// Returns false for a duplicated stamp.
template <typename T>
bool duplicate(const T& a, const T& b) { return a.t == b.t; }
bool duplicate(const UwbRange& a, const UwbRange& b) { return a.t == b.t && a.anchor_id == b.anchor_id; }

template <typename T>
bool insert_sorted(std::deque<T>& buf, const T& v) {
  auto it = std::upper_bound(buf.begin(), buf.end(), v.t, [](double t, const T& e) { return t < e.t; });
  for (auto j = it; j != buf.begin() && (j - 1)->t == v.t; --j)
    if (duplicate(*(j - 1), v)) return false;
  buf.insert(it, v);
  return true;
}

}  // namespace

void Pipeline::feed_wheel(const WheelSample& s) {
  auto& m = *impl_;
  const bool ok = s.v_W.allFinite() && std::isfinite(s.t) && !(m.initialized && s.t <= m.last_epoch_t) &&
                  insert_sorted(m.wheel_buf, s);
  if (!ok) ++m.counters.wheel_dropped;
}

void Pipeline::feed_uwb_range(const UwbRange& r) {
  auto& m = *impl_;
  const bool ok = std::isfinite(r.range) && r.range > 0.0 && std::isfinite(r.t) &&
                  !(m.initialized && r.t <= m.last_epoch_t) && insert_sorted(m.range_buf, r);
  if (!ok) ++m.counters.uwb_dropped;
}

void Pipeline::feed_uwb_position(const UwbPosition& p) {
  auto& m = *impl_;
  const bool ok = p.p_G_U.allFinite() && std::isfinite(p.t) && !(m.initialized && p.t <= m.last_epoch_t) &&
                  insert_sorted(m.pos_buf, p);
  if (!ok) ++m.counters.uwb_dropped;
}

void Pipeline::finish() {
  auto& m = *impl_;
  m.try_process();
  // Scans whose end the IMU never reached cannot be processed.
  m.counters.scans_dropped += m.scans.size();
  m.scans.clear();
}

const std::vector<Eigen::Vector3f>& Pipeline::last_scan_G() const { return impl_->last_scan_G; }
std::vector<Eigen::Vector3f> Pipeline::local_map_points() const { return impl_->map.points(); }
void Pipeline::set_logger(LogFn logger) { impl_->logger = std::move(logger); }
bool Pipeline::initialized() const { return impl_->initialized; }
Mode Pipeline::mode() const { return impl_->mode; }
Pipeline::Counters Pipeline::counters() const { return impl_->counters; }

}  // namespace liuw
