#include "liuw/core/deskew.hpp"

#include <algorithm>

#include "liuw/core/parallel.hpp"
#include "liuw/core/so3.hpp"

namespace liuw {

void ImuTrajectory::at(double t, Eigen::Matrix3d& R, Eigen::Vector3d& p, Eigen::Vector3d& v) const {
  // Last sample with s.t <= t (or the first one for t before the span).
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double tt, const TrajectorySample& s) { return tt < s.t; });
  const TrajectorySample& s = (it == samples_.begin()) ? *it : *(it - 1);
  const double tau = t - s.t;
  R = s.R_G_I * so3::Exp(s.omega_I * tau);
  p = s.p_G_I + s.v_G_I * tau + 0.5 * s.a_G * tau * tau;
  v = s.v_G_I + s.a_G * tau;
}

void ImuTrajectory::relative(double t_ref, double t, Eigen::Matrix3d& dR, Eigen::Vector3d& dp,
                             Eigen::Vector3d& dv) const {
  Eigen::Matrix3d R0, R1;
  Eigen::Vector3d p0, p1, v0, v1;
  at(t_ref, R0, p0, v0);
  at(t, R1, p1, v1);
  dR = R0.transpose() * R1;
  dp = R0.transpose() * (p1 - p0);
  dv = v1 - v0;
}

void deskew(const std::vector<LidarPoint>& points, double t_start, double t_end, const ImuTrajectory& traj,
            const Eigen::Matrix3d& R_I_L, const Eigen::Vector3d& p_I_L, std::vector<Eigen::Vector3f>& out,
            int threads) {
  out.resize(points.size());
  if (traj.empty()) {
    for (size_t i = 0; i < points.size(); ++i) out[i] = points[i].p_L;
    return;
  }
  Eigen::Matrix3d R_end;
  Eigen::Vector3d p_end, v_end;
  traj.at(t_end, R_end, p_end, v_end);
  const Eigen::Matrix3d R_L_I = R_I_L.transpose();
  parallel_for(points.size(), threads, [&](size_t i) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p, v;
    traj.at(t_start + static_cast<double>(points[i].dt), R, p, v);
    const Eigen::Vector3d p_I = R_I_L * points[i].p_L.cast<double>() + p_I_L;
    const Eigen::Vector3d p_Iend = R_end.transpose() * (R * p_I + p - p_end);
    out[i] = (R_L_I * (p_Iend - p_I_L)).cast<float>();
  });
}

std::vector<Eigen::Vector3f> deskew(const std::vector<LidarPoint>& points, double t_start, double t_end,
                                    const ImuTrajectory& traj, const Eigen::Matrix3d& R_I_L,
                                    const Eigen::Vector3d& p_I_L) {
  std::vector<Eigen::Vector3f> out;
  deskew(points, t_start, t_end, traj, R_I_L, p_I_L, out);
  return out;
}

}  // namespace liuw
