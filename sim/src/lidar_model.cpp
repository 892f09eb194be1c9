#include "liuw/sim/lidar_model.hpp"

#include <algorithm>
#include <cmath>

#include "liuw/sim/random.hpp"

namespace liuw::sim {

const std::array<double, 32> kRs32ElevationDeg = {
    -25.03, -14.69, -10.33, -7.96, -6.48, -5.44, -4.67, -4.33, -3.98, -3.70, -3.33, -3.00, -2.67, -2.33, -1.96, -1.67,
    -1.35,  -0.95,  -0.67,  -0.33, 0.00,  0.33,  0.67,  1.00,  1.33,  1.67,  2.32,  3.28,  4.65,  6.98,  10.35, 14.98};

namespace {
constexpr double kBlockPeriod = 55.52e-6;  // RS-32: one firing block per 0.2 deg of azimuth at 10 Hz
constexpr double kPairSpacing = 2.88e-6;   // two channels fire together, 16 pairs per block
}  // namespace

double rs32_channel_offset(int ring) { return kPairSpacing * static_cast<double>(ring / 2); }

double block_period(double azimuth_step_deg) { return kBlockPeriod * azimuth_step_deg / 0.2; }

LidarModel::LidarModel(const Scenario& sc, const World& world, const Trajectory& trajectory)
    : world_(world), traj_(trajectory), lidar_(sc.lidar), seed_(sc.seed), t0_(sc.t0), noise_free_(sc.noise_free),
      roughness_(sc.lidar.roughness, sc.lidar.roughness_scale, derive_seed(sc.seed, Stream::kWorld)) {
  if (!(lidar_.rate > 0.0) || !(lidar_.azimuth_step_deg > 0.0)) {
    throw ScenarioError("scenario " + sc.name + ": lidar.rate and lidar.azimuth_step_deg must be > 0");
  }
  n_azimuth_ = static_cast<size_t>(std::lround(360.0 / lidar_.azimuth_step_deg));
  dt_block_ = block_period(lidar_.azimuth_step_deg) * (10.0 / lidar_.rate);
  p_threshold_ = lidar_.ref_reflectivity / (lidar_.ref_range * lidar_.ref_range);
  for (size_t r = 0; r < 32; ++r) {
    const double el = kRs32ElevationDeg[r] * M_PI / 180.0;
    unit_el_[r] = Eigen::Vector3d(std::cos(el), 0.0, std::sin(el));
  }
}

size_t LidarModel::num_scans(double duration) const {
  const double period = 1.0 / lidar_.rate;
  const double n = std::floor((duration - period) * lidar_.rate + 1e-9) + 1.0;
  return n > 0.0 ? static_cast<size_t>(n) : 0;
}

LidarScan LidarModel::scan(size_t k, ScanStats* stats) const {
  LidarScan out;
  const double t_rel0 = scan_start(k);
  out.t_start = t0_ + t_rel0;
  out.points.reserve(32 * n_azimuth_);
  Rng rng(derive_seed(seed_, Stream::kLidar, k));
  std::normal_distribution<double> noise(0.0, lidar_.range_noise);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  const Eigen::Matrix3d R_I_L = lidar_.extrinsic.q_I_X.toRotationMatrix();
  const Eigen::Vector3d p_I_L = lidar_.extrinsic.p_I_X;
  const double step = lidar_.azimuth_step_deg * M_PI / 180.0, two_alpha = 2.0 * lidar_.extinction;
  float max_dt = 0.0f;
  ScanStats st;
  for (size_t j = 0; j < n_azimuth_; ++j) {
    const double tj = t_rel0 + static_cast<double>(j) * dt_block_;
    const TrueState s = traj_.state(tj);
    const double az = -static_cast<double>(j) * step;  // clockwise seen from above, starting along +x_L
    const double ca = std::cos(az), sa = std::sin(az);
    const int seg = world_.segment_of(s.p_G_I + s.R_G_I * p_I_L);
    for (int r = 0; r < 32; ++r) {
      // The pose at this channel's own firing time, to second order in the 0-43 us offset (error < 1e-9 m).
      const double dl = rs32_channel_offset(r);
      const Eigen::Vector3d wd = s.w_I * dl;
      Eigen::Matrix3d dR;
      dR << 1.0, -wd.z(), wd.y(), wd.z(), 1.0, -wd.x(), -wd.y(), wd.x(), 1.0;
      const Eigen::Matrix3d R_G_I = s.R_G_I * dR;
      const Eigen::Vector3d p_G_I = s.p_G_I + s.v_G_I * dl + 0.5 * s.a_G_I * dl * dl;
      const Eigen::Vector3d dir_L(unit_el_[static_cast<size_t>(r)].x() * ca,
                                  unit_el_[static_cast<size_t>(r)].x() * sa, unit_el_[static_cast<size_t>(r)].z());
      const Eigen::Vector3d dir_G = R_G_I * (R_I_L * dir_L);
      const Eigen::Vector3d o_G = p_G_I + R_G_I * p_I_L;
      ++st.rays;
      RayHit hit;
      if (!world_.cast(o_G, dir_G, lidar_.dust_cap, seg, hit)) continue;
      const double range = hit.t;
      if (range < lidar_.min_range) continue;
      const double cosi = std::abs(dir_G.dot(hit.normal));
      const double power = hit.reflectivity * cosi * std::exp(-two_alpha * range) / (range * range);
      if (power < p_threshold_) continue;
      double measured = range;
      // A rough surface: the ideal one receding by h along its normal moves the hit by h / cos(incidence) along
      // the ray (capped at 4 h for grazing rays, where the local slope of the roughness dominates).
      if (roughness_.enabled()) measured += roughness_.offset(o_G + range * dir_G) / std::max(cosi, 0.25);
      if (!noise_free_) {
        if (unif(rng) < lidar_.dropout) continue;
        measured += noise(rng);
      }
      LidarPoint p;
      p.p_L = (measured * dir_L).cast<float>();
      p.intensity = static_cast<float>(std::min(255.0, std::round(255.0 * hit.reflectivity * cosi *
                                                                  std::exp(-two_alpha * range))));
      p.dt = static_cast<float>(tj + dl - t_rel0);
      p.ring = static_cast<uint16_t>(r);
      max_dt = std::max(max_dt, p.dt);
      out.points.push_back(p);
      ++st.points;
      ++st.kind[static_cast<int>(hit.kind)];
      st.info += hit.normal * hit.normal.transpose();
    }
  }
  out.t_end = out.t_start + static_cast<double>(max_dt);
  if (stats) *stats = st;
  return out;
}

}  // namespace liuw::sim
