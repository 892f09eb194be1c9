#include "liuw/sim/simulator.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <thread>

#include "liuw/io/sensor_writer.hpp"
#include "liuw/io/config_yaml.hpp"
#include "liuw/sim/imu_model.hpp"
#include "liuw/sim/lidar_model.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/uwb_model.hpp"
#include "liuw/sim/wheel_model.hpp"
#include "liuw/sim/world.hpp"

namespace liuw::sim {

namespace fs = std::filesystem;

namespace {

std::ofstream open_out(const fs::path& p) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error("sim: cannot write " + p.string());
  f << std::fixed;
  return f;
}

void write_groundtruth(const Scenario& sc, const Trajectory& traj, double duration, const fs::path& path) {
  std::ofstream f = open_out(path);
  const auto n = static_cast<size_t>(std::ceil(duration * sc.imu.rate - 1e-9));
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / sc.imu.rate;
    const TrueState s = traj.state(t);
    const Eigen::Quaterniond q(s.R_G_I);
    f << std::setprecision(6) << sc.t0 + t << std::setprecision(6) << ' ' << s.p_G_I.x() << ' ' << s.p_G_I.y()
      << ' ' << s.p_G_I.z() << std::setprecision(9) << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' '
      << q.w() << '\n';
  }
  if (!f) throw std::runtime_error("sim: writing " + path.string() + " failed");
}

/// sc.control_points total-station points evenly spaced along the distance driven within the data (IMU positions).
void write_control_points(const Scenario& sc, const Trajectory& traj, double travel, const fs::path& path) {
  std::ofstream f = open_out(path);
  f << "t,x,y,z\n";
  for (int i = 0; i < sc.control_points; ++i) {
    const double t = traj.time_at_distance(travel * i / static_cast<double>(sc.control_points - 1));
    const TrueState s = traj.state(t);
    f << std::setprecision(6) << sc.t0 + t << ',' << s.p_G_I.x() << ',' << s.p_G_I.y() << ',' << s.p_G_I.z()
      << '\n';
  }
  if (!f) throw std::runtime_error("sim: writing " + path.string() + " failed");
}

/// Every range of the bag with its ground truth: the anchor's zone, the true range and whether it is an NLOS outlier.
void write_range_truth(const UwbData& uwb, const fs::path& path) {
  std::ofstream f = open_out(path);
  f << "t,anchor,zone,range,true_range,nlos\n";
  for (size_t i = 0; i < uwb.ranges.size(); ++i) {
    const UwbRange& r = uwb.ranges[i];
    const RangeTruth& g = uwb.range_truth[i];
    f << std::setprecision(6) << r.t << ',' << r.anchor_id << ',' << g.zone << ',' << r.range << ',' << g.true_range
      << ',' << (g.nlos ? 1 : 0) << '\n';
  }
  if (!f) throw std::runtime_error("sim: writing " + path.string() + " failed");
}

/// The non-LiDAR messages merged in time order.
struct SmallStreams {
  std::vector<ImuSample> imu;
  std::vector<WheelSample> wheel;
  UwbData uwb;
  size_t i = 0, w = 0, r = 0, p = 0;

  /// Writes every message with time <= t (all of them for t = +inf).
  void write_until(double t, io::SensorWriter& bag) {
    const double inf = std::numeric_limits<double>::infinity();
    while (true) {
      const double ti = i < imu.size() ? imu[i].t : inf, tw = w < wheel.size() ? wheel[w].t : inf;
      const double tr = r < uwb.ranges.size() ? uwb.ranges[r].t : inf;
      const double tp = p < uwb.positions.size() ? uwb.positions[p].t : inf;
      const double tm = std::min({ti, tw, tr, tp});
      if (tm == inf || tm > t) return;
      if (ti == tm) bag.write_imu(imu[i++]);
      else if (tw == tm) bag.write_odom(wheel[w++]);
      else if (tr == tm) bag.write_uwb_range(uwb.ranges[r++]);
      else bag.write_uwb_position(uwb.positions[p++]);
    }
  }
};

bool blacked_out(const Scenario& sc, double t_begin, double t_end) {
  for (const TimeWindow& w : sc.faults.lidar_blackout) {
    if (t_end > w.t_begin && t_begin < w.t_end) return true;
  }
  return false;
}

}  // namespace

Config make_config(const Scenario& sc) {
  Config c;
  if (sc.lidar.layout == "velodyne") c.topics.lidar = "/velodyne_points";
  c.lidar.time_policy = TimePolicy::kRequire;
  auto ext = [](const Extrinsic& e) {
    ExtrinsicConfig x;
    x.p_I_X = e.p_I_X, x.q_I_X = e.q_I_X, x.estimate = false;
    return x;
  };
  c.T_I_L = ext(sc.lidar.extrinsic);
  c.T_I_U = ext(sc.uwb.extrinsic);
  c.T_I_W = ext(sc.wheel.extrinsic);
  const Trajectory traj(sc);
  const TrueState s0 = traj.state(0.0);
  // The surveyed start as the user knows it: drawn around the truth, with the stds of the draw as the priors.
  const StartTruth start = draw_start(sc);
  c.init.p_G_I = s0.p_G_I + start.position_error;
  const double yaw_deg = std::atan2(s0.R_G_I(1, 0), s0.R_G_I(0, 0)) * 180.0 / M_PI + start.yaw_error_deg;
  c.init.yaw_deg = std::abs(yaw_deg) < 1e-9 ? 0.0 : yaw_deg;
  const auto honest = [&](double std, const Eigen::Vector3d& mean, double floor) {
    return std::max(floor, std::sqrt(std * std + mean.cwiseAbs2().maxCoeff()));
  };
  const bool nf = sc.noise_free;
  c.init.pos_std = std::max(1e-3, nf ? 0.0 : sc.prior.pos_std);
  c.init.yaw_std = std::max(1e-3, nf ? 0.0 : sc.prior.yaw_std_deg * M_PI / 180.0);
  c.init.gyro_bias_std = honest(nf ? 0.0 : sc.prior.gyro_bias_std, nf ? Eigen::Vector3d::Zero() : sc.imu.gyro_bias, 1e-5);
  c.init.accel_bias_std = honest(nf ? 0.0 : sc.prior.accel_bias_std, nf ? Eigen::Vector3d::Zero() : sc.imu.accel_bias, 1e-3);
  // Roll and pitch come from gravity at the stationary start: their error is the horizontal bias over g.
  c.init.rot_std = std::max(1e-3, c.init.accel_bias_std / sc.imu.gravity);
  const std::vector<UwbCluster> clusters = uwb_clusters(sc.uwb);
  c.uwb.enabled = sc.uwb.enabled && !clusters.empty();
  c.uwb.range_std = std::max(0.01, sc.uwb.range_std);
  c.uwb.range_bias = sc.noise_free ? 0.0 : sc.uwb.range_bias;  // the range offset, as a UWB calibration gives it
  // Anchors keep their own bias where the scenario gives one: a surveyed calibration (applied noise-free too).
  if (clusters.size() <= 1) {  // the one-zone shorthand
    const UwbCluster only =
        clusters.empty() ? UwbCluster{sc.uwb.sphere_center, sc.uwb.sphere_radius, {}, {}} : clusters[0];
    c.uwb.anchors = only.anchors;
    c.uwb.sphere_center = only.center;
    c.uwb.sphere_radius = only.radius;
  } else {  // one zone per cluster, every anchor naming its zone
    for (size_t k = 0; k < clusters.size(); ++k) {
      c.uwb.zones.push_back({clusters[k].center, clusters[k].radius});
      for (Anchor a : clusters[k].anchors) {
        a.zone = static_cast<int>(k) + 1;
        c.uwb.anchors.push_back(a);
      }
    }
  }
  // The IMU's noise as a datasheet gives it (the simulated densities), inflated 3x for what the model leaves out,
  // as one would configure a real unit; floors keep a noise-free scenario's filter well-posed.
  c.imu.gyro_noise = std::max(1e-4, 3.0 * sc.imu.gyro_noise);
  c.imu.accel_noise = std::max(5e-4, 3.0 * sc.imu.accel_noise);
  c.imu.gyro_bias_rw = std::max(1e-6, 3.0 * sc.imu.gyro_bias_rw);
  c.imu.accel_bias_rw = std::max(1e-5, 3.0 * sc.imu.accel_bias_rw);
  c.wheel.noise_std = Eigen::Vector3d(std::max(0.02, 2.0 * sc.wheel.speed_noise), 0.02, 0.02);
  return c;
}

namespace {

/// Topic and frame names of the bag: the drivers' own for the scenario's layout or for Livox.
io::BagTopics bag_topics(const Scenario& sc, const SimOptions& opt) {
  io::BagTopics topics;
  if (opt.livox) {
    topics.lidar = "/livox/lidar", topics.lidar_frame = "livox_frame";
  } else if (sc.lidar.layout == "velodyne") {
    topics.lidar = "/velodyne_points", topics.lidar_frame = "velodyne";
  }
  return topics;
}

}  // namespace

Config make_config(const Scenario& sc, const SimOptions& opt) {
  Config c = make_config(sc);
  c.topics.lidar = bag_topics(sc, opt).lidar;
  return c;
}

SimResult simulate(const Scenario& sc, const SimOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Trajectory traj(sc);
  const World world(sc.tunnel, sc.seed);
  const LidarModel lidar(sc, world, traj);
  SimResult res;
  res.data_duration = sc.duration > 0.0 ? std::min(sc.duration, traj.duration()) : traj.duration();
  const double T = res.data_duration;
  res.travel = traj.state(T).u;
  for (double t = 0.0; t <= T + 0.5; t += 0.5) {  // the drive must stay inside the roadway
    if (world.segment_of(traj.state(std::min(t, T)).p_G_I) < 0) {
      throw ScenarioError("scenario " + sc.name + ": the drive leaves the tunnel at t = " + std::to_string(t) +
                          " s (motion.travel longer than tunnel.segments?)");
    }
  }

  const fs::path dir(opt.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("sim: cannot create output folder " + dir.string() + ": " + ec.message());

  SmallStreams small;
  small.imu = simulate_imu(sc, traj, T);
  small.wheel = simulate_wheel(sc, traj, T);
  small.uwb = simulate_uwb(sc, traj, T);
  res.imu = small.imu.size(), res.wheel = small.wheel.size();
  res.uwb_ranges = small.uwb.ranges.size(), res.uwb_positions = small.uwb.positions.size();
  write_groundtruth(sc, traj, T, dir / "groundtruth.tum");
  write_control_points(sc, traj, res.travel, dir / "control_points.csv");
  write_range_truth(small.uwb, dir / "uwb_ranges_truth.csv");
  if (opt.write_config) io::save_config(make_config(sc, opt), (dir / "config.yaml").string());

  io::WriterOptions wo;
  wo.format = opt.format;
  wo.compression = opt.compression;
  wo.topics = bag_topics(sc, opt);
  wo.layout = opt.livox                         ? io::CloudLayout::kLivox
              : sc.lidar.layout == "velodyne" ? io::CloudLayout::kVelodyne
                                              : io::CloudLayout::kRobosense;
  const std::vector<UwbCluster> clusters = uwb_clusters(sc.uwb);
  double r_max = clusters.empty() ? sc.uwb.sphere_radius : 0.0;
  for (const UwbCluster& c : clusters) r_max = std::max(r_max, c.radius);
  wo.limits.max_range = static_cast<float>(r_max + 10.0);
  res.bag_path = (dir / io::default_bag_name(opt.format)).string();
  const std::unique_ptr<io::SensorWriter> writer = io::open_writer(res.bag_path, wo);
  io::SensorWriter& bag = *writer;

  // LiDAR sweeps: workers generate ahead (bounded), this thread writes them in order between the small messages.
  const size_t n_scans = lidar.num_scans(T);
  const size_t ahead = 16;
  std::mutex mu;
  std::condition_variable cv;
  std::map<size_t, std::pair<LidarScan, ScanStats>> ready;
  std::atomic<size_t> next{0};
  size_t written = 0;
  bool abort = false;
  auto worker = [&]() {
    while (true) {
      const size_t k = next++;
      if (k >= n_scans) return;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&]() { return abort || k < written + ahead; });
        if (abort) return;
      }
      std::pair<LidarScan, ScanStats> item;
      const double tb = lidar.scan_start(k);
      if (!blacked_out(sc, tb, tb + 1.0 / sc.lidar.rate)) item.first = lidar.scan(k, &item.second);
      else item.first.t_start = -1.0;  // marker: no sweep
      std::lock_guard<std::mutex> lock(mu);
      ready.emplace(k, std::move(item));
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < std::max(1, opt.threads); ++i) pool.emplace_back(worker);
  std::ofstream stats = open_out(dir / "scan_stats.csv");
  stats << "t,distance,rays,points,plain,bend,end_wall,structure,info_min,info_mid,info_max\n";
  try {
    for (size_t k = 0; k < n_scans; ++k) {
      std::pair<LidarScan, ScanStats> item;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&]() { return ready.count(k) > 0; });
        item = std::move(ready[k]);
        ready.erase(k);
        written = k + 1;
        cv.notify_all();
      }
      if (item.first.t_start < 0.0) continue;
      small.write_until(item.first.t_start, bag);
      bag.write_scan(item.first);
      ++res.scans;
      res.points += item.first.points.size();
      const ScanStats& st = item.second;
      stats << std::setprecision(3) << item.first.t_start - sc.t0 << ',' << traj.state(lidar.scan_start(k)).u << ','
            << st.rays << ',' << st.points << ',' << st.kind[0] << ',' << st.kind[1] << ',' << st.kind[2] << ','
            << st.kind[3];
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(st.info).eigenvalues();
      stats << std::setprecision(2) << ',' << std::max(0.0, ev(0)) << ',' << ev(1) << ',' << ev(2) << '\n';
      if (opt.on_progress && k % 50 == 0) opt.on_progress(static_cast<double>(k) / static_cast<double>(n_scans));
    }
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mu);
      abort = true;
      written = n_scans;
    }
    cv.notify_all();
    for (auto& t : pool) t.join();
    throw;
  }
  for (auto& t : pool) t.join();
  small.write_until(std::numeric_limits<double>::infinity(), bag);
  bag.close();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace liuw::sim
