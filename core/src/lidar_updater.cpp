#include "liuw/core/lidar_updater.hpp"

#include "liuw/core/parallel.hpp"
#include "liuw/core/preprocess.hpp"
#include "liuw/core/so3.hpp"

#include <Eigen/Eigenvalues>

namespace liuw {

Eigen::Matrix3d weak_axis_drift(const Eigen::Matrix3d& A_p, double threshold_p, const Eigen::Vector3d& projected) {
  const double var_max = threshold_p * threshold_p;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (A_p + A_p.transpose()));
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const double lambda = es.eigenvalues()(i);
    const double var = lambda * var_max > 1.0 ? 1.0 / lambda : var_max;
    C += (var * var / var_max) * es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose();
  }
  const Eigen::Matrix3d Pj = Eigen::Matrix3d::Identity() - projected * projected.transpose();
  return Pj * C * Pj;
}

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
  registering_ = !first_scan_;
  if (!first_scan_) {
    const bool project = mode == Mode::kLIW && cfg_.degeneracy.project_lidar;
    projected_ = project ? Eigen::Vector3d(degeneracy.V_p.col(0)) : Eigen::Vector3d::Zero();
    model_.set_degenerate_direction(projected_);
    models.push_back(&model_);
  }
  return pts.size();
}

size_t LidarUpdater::matched(const UpdateResult& update, const std::vector<MeasurementModel*>& models) const {
  return static_cast<size_t>(counts_of(update, models, &model_).used);
}

void LidarUpdater::insert(const State& x, size_t matched) {
  const std::vector<Eigen::Vector3f>& points_L = model_.points_L();
  auto transform = [&](const State& pose, std::vector<Eigen::Vector3f>& out) {
    const Eigen::Matrix3d R_X_L = pose.R_G_I * pose.R_I_L;
    const Eigen::Vector3d p_X_L = pose.R_G_I * pose.p_I_L + pose.p_G_I;
    out.resize(points_L.size());
    parallel_for(points_L.size(), cfg_.pipeline.threads,
                 [&](size_t i) { out[i] = (R_X_L * points_L[i].cast<double>() + p_X_L).cast<float>(); });
  };
  transform(x, last_scan_G_);  // the scan in G, for the outputs
  if (first_scan_ || matched >= static_cast<size_t>(cfg_.lidar.min_matches)) {
    const State x_M = LidarModel::pose_in_map(x);  // the map is stored in its own frame M
    transform(x_M, scan_M_);
    map_.insert(scan_M_);
  }
  if (++scans_ % 10 == 0) map_.remove_far(x.G_to_map(x.p_G_I), cfg_.map.local_radius);
}

void LidarUpdater::advance_anchor(FilterState& b, bool building_map) const {
  const double d = (b.x.p_G_I - b.x.p_G_ref).norm();
  move_anchor_reference(b.x, b.P, b.x.p_G_I);
  if (!building_map || d <= 0.0) return;
  // The drift moves the map and the pose registered to it together (the pose relative to the map stays as
  // certain): common-mode noise on [dtheta_G_I, dp_G_I] and [dtheta_G_M, dp_G_M], G = [R_G_I^T; I] per block.
  Eigen::Matrix<double, kStateDim, 6> G = Eigen::Matrix<double, kStateDim, 6>::Zero();
  G.block<3, 3>(idx::kRot, 0) = b.x.R_G_I.transpose();
  G.block<3, 3>(idx::kRotGM, 0).setIdentity();
  G.block<3, 3>(idx::kPos, 3).setIdentity();
  G.block<3, 3>(idx::kPosGM, 3).setIdentity();
  Eigen::Matrix<double, 6, 1> q;
  // Rotation in G: roll and pitch drift_rot, yaw (about G's vertical; the walls hold it well) drift_yaw.
  const double q_tilt = cfg_.map.drift_rot * cfg_.map.drift_rot * d;
  q << q_tilt, q_tilt, cfg_.map.drift_yaw * cfg_.map.drift_yaw * d,
      Eigen::Vector3d::Constant(cfg_.map.drift_pos * cfg_.map.drift_pos * d);
  Eigen::Matrix<double, 6, 6> Q = q.asDiagonal();
  if (cfg_.map.drift_scan > 0.0 && registering_) {
    Q.bottomRightCorner<3, 3>() +=
        cfg_.map.drift_scan * d * weak_axis_drift(position_information_G(b.x), cfg_.degeneracy.threshold_p, projected_);
  }
  b.P += G * Q * G.transpose();
}

Eigen::Matrix<double, 6, 6> LidarUpdater::information_G(const State& x) const {
  if (!registering_) return Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Identity();  // [dtheta, dp_M] = R [dtheta, dp_G]
  R.block<3, 3>(3, 3) = x.R_G_M.transpose();
  return R.transpose() * model_.information() * R;
}

Eigen::Matrix<double, 6, 6> LidarUpdater::scan_covariance(const FilterState& b) const {
  // The pose relative to the map (LidarModel::add_to_state's T, position in G): e = T dx.
  Eigen::Matrix<double, 6, kStateDim> T = Eigen::Matrix<double, 6, kStateDim>::Zero();
  T.block<3, 3>(0, idx::kRot).setIdentity();
  T.block<3, 3>(0, idx::kRotGM) = -b.x.R_G_I.transpose();
  T.block<3, 3>(3, idx::kPos).setIdentity();
  T.block<3, 3>(3, idx::kRotGM) = so3::hat(b.x.p_G_I - b.x.p_G_ref);
  T.block<3, 3>(3, idx::kPosGM) = -Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 6, 6> P_rel = T * b.P * T.transpose();
  const Eigen::Matrix<double, 6, 6> A = information_G(b.x);
  // (P^-1 + A)^-1 = P (I + A P)^-1, valid for a singular P or A.
  const Eigen::Matrix<double, 6, 6> M = P_rel * (Eigen::Matrix<double, 6, 6>::Identity() + A * P_rel).inverse();
  return 0.5 * (M + M.transpose());
}

Eigen::Matrix3d LidarUpdater::position_information_G(const State& x) const {
  const Eigen::Matrix3d I = information_G(x).bottomRightCorner<3, 3>();
  return 0.5 * (I + I.transpose());
}

Eigen::Matrix<double, 6, 6> LidarUpdater::information_covariance(const State& x) const {
  const Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6 + information_G(x);
  const Eigen::Matrix<double, 6, 6> C = A.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  return 0.5 * (C + C.transpose());
}

// eq. (15)-(17) on the configured pose covariance; an epoch without LiDAR counts as degenerate (the wheel is used).
DegeneracyResult LidarUpdater::degeneracy(const FilterState& posterior, const FilterState& prior, bool has_scan,
                                          const DegeneracyResult& last) const {
  if (!has_scan) return degenerate_without_lidar(last);
  if (cfg_.degeneracy.covariance == DegeneracyCovariance::kPosterior)
    return detect_degeneracy(posterior.P.topLeftCorner<6, 6>(), cfg_.degeneracy);
  if (cfg_.degeneracy.covariance == DegeneracyCovariance::kInformation)
    return detect_degeneracy(information_covariance(posterior.x), cfg_.degeneracy);
  return detect_degeneracy(scan_covariance(prior), cfg_.degeneracy);
}

std::vector<Eigen::Vector3f> LidarUpdater::map_points_G(const State& x) const {
  std::vector<Eigen::Vector3f> pts = map_.points();
  for (auto& p : pts) p = x.map_to_G(p.cast<double>()).cast<float>();
  return pts;
}

}  // namespace liuw
