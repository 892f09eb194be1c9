#include "liuw/core/epoch_result.hpp"

#include <utility>

namespace liuw {

void add_event(std::string& events, const char* event) { events += (events.empty() ? "" : ";") + std::string(event); }

EpochResult start_epoch_result(double t_k, const LidarScan* scan, std::string events) {
  EpochResult res;
  res.t = t_k;
  res.event = std::move(events);
  res.has_lidar = scan != nullptr;
  res.points_in = scan ? scan->points.size() : 0;
  if (!scan) add_event(res.event, "lidar_blackout");
  return res;
}

void record_posterior(const FilterState& b, const DegeneracyResult& deg, double wheel_scale, EpochResult& res) {
  res.p_G_I = b.x.p_G_I;
  res.q_G_I = Eigen::Quaterniond(b.x.R_G_I).normalized();
  res.v_G_I = b.x.v_G_I;
  res.pose_cov = b.P.topLeftCorner<6, 6>();
  res.sigma_p_max = deg.sigma_p_max();
  res.sigma_r_max = deg.sigma_r_max();
  res.degenerate_dir_p = deg.V_p.col(0);
  res.degenerate = deg.degenerate;
  res.wheel_scale = wheel_scale;
}

}  // namespace liuw
