#include "liuw/core/lidar_updater.hpp"

#include "liuw/core/parallel.hpp"
#include "liuw/core/preprocess.hpp"

namespace liuw {

LidarUpdater::LidarUpdater(const Config& config)
    : cfg_(config), map_(config.map), model_(config.lidar, map_, config.T_I_L.estimate, config.pipeline.threads) {}

size_t LidarUpdater::collect(const LidarScan& scan, double t_k, const ImuTrajectory& traj, const State& x, Mode mode,
                             const DegeneracyResult& degeneracy, std::vector<MeasurementModel*>& models) {
  std::vector<LidarPoint>& pts = kept_;  // buffers reused across scans: no allocation per scan
  preprocess_scan(scan, cfg_.lidar, pts, cfg_.pipeline.threads);
  std::vector<Eigen::Vector3f>& points_L = model_.points_L();
  if (cfg_.lidar.deskew) {
    deskew(pts, scan.t_start, t_k, traj, x.R_I_L, x.p_I_L, points_L, cfg_.pipeline.threads);  // backward propagation
  } else {
    points_L.resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) points_L[i] = pts[i].p_L;
  }
  first_scan_ = map_.num_points() == 0;
  if (!first_scan_) {
    const bool project = mode == Mode::kLIW && cfg_.degeneracy.project_lidar;
    model_.set_degenerate_direction(project ? Eigen::Vector3d(degeneracy.V_p.col(0)) : Eigen::Vector3d::Zero());
    models.push_back(&model_);
  }
  return pts.size();
}

size_t LidarUpdater::matched(const UpdateResult& update, const std::vector<MeasurementModel*>& models) const {
  return static_cast<size_t>(counts_of(update, models, &model_).used);
}

void LidarUpdater::insert(const State& x, size_t matched) {
  const std::vector<Eigen::Vector3f>& points_L = model_.points_L();
  const Eigen::Matrix3d R_G_L = x.R_G_I * x.R_I_L;
  const Eigen::Vector3d p_G_L = x.R_G_I * x.p_I_L + x.p_G_I;
  last_scan_G_.resize(points_L.size());
  parallel_for(points_L.size(), cfg_.pipeline.threads,
               [&](size_t i) { last_scan_G_[i] = (R_G_L * points_L[i].cast<double>() + p_G_L).cast<float>(); });
  if (first_scan_ || matched >= static_cast<size_t>(cfg_.lidar.min_matches)) map_.insert(last_scan_G_);
  if (++scans_ % 10 == 0) map_.remove_far(x.p_G_I, cfg_.map.local_radius);
}

}  // namespace liuw
