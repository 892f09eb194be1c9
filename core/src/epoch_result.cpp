#include "liuw/core/epoch_result.hpp"

namespace liuw {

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
