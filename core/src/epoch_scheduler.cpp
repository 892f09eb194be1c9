#include "liuw/core/epoch_scheduler.hpp"

#include <cmath>

namespace liuw {

bool EpochScheduler::add(LidarScan scan) {
  if (!std::isfinite(scan.t_end) || scan.t_end <= last_scan_t_ || scan.t_end < scan.t_start) return false;
  last_scan_t_ = scan.t_end;
  return scans_.insert(std::move(scan));
}

std::optional<EpochScheduler::Epoch> EpochScheduler::next(double t_prev, size_t& late) {
  late += scans_.prune_through(t_prev);
  if (!scans_.empty()) {
    if (imu_t_ < scans_.front().t_end) return std::nullopt;  // wait for the IMU to pass the scan end
    Epoch e;
    e.t_k = scans_.front().t_end;
    e.scan = scans_.take_front();
    return e;
  }
  if (imu_t_ - t_prev > cfg_.max_lidar_gap + 1e-9) return Epoch{t_prev + cfg_.max_lidar_gap, std::nullopt};
  return std::nullopt;
}

size_t EpochScheduler::drop_all() {
  const size_t n = scans_.size();
  scans_.clear();
  return n;
}

}  // namespace liuw
