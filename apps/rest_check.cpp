#include "rest_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "liuw/core/static_initializer.hpp"

namespace liuw::apps {
namespace {

/// The initialiser's statistic over samples [s, k]: sqrt(mean((|a_i| - |mean a|)^2)).
double accel_std(const std::vector<ImuSample>& imu, std::size_t s, std::size_t k) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = s; i <= k; ++i) mean += imu[i].accel;
  const double n = static_cast<double>(k - s + 1);
  mean /= n;
  double var = 0.0;
  for (std::size_t i = s; i <= k; ++i) var += std::pow(imu[i].accel.norm() - mean.norm(), 2);
  return std::sqrt(var / n);
}

/// Largest wheel speed |v_W| in [t0, t1] and the number of samples there.
std::pair<double, std::size_t> wheel_speed_max(const std::vector<WheelSample>& wheel, double t0, double t1) {
  auto it = std::lower_bound(wheel.begin(), wheel.end(), t0, [](const WheelSample& w, double t) { return w.t < t; });
  double vmax = 0.0;
  std::size_t n = 0;
  for (; it != wheel.end() && it->t <= t1; ++it, ++n) vmax = std::max(vmax, it->v_W.norm());
  return {vmax, n};
}

RestVerdict test_at(const std::vector<ImuSample>& imu, const std::vector<WheelSample>& wheel, std::size_t s,
                    const RestTest& test) {
  // The decision on the IMU is the core's own initialiser's, fed from sample s until it decides.
  Config cfg;
  cfg.init.stationary_time = test.stationary_time;
  cfg.init.max_accel_std = test.max_accel_std;
  StaticInitializer initializer(cfg);
  StaticInitializer::Status status = StaticInitializer::Status::kWaiting;
  std::size_t k = s;
  for (; k < imu.size(); ++k) {
    status = initializer.add(imu[k]);
    if (status != StaticInitializer::Status::kWaiting) break;
  }
  RestVerdict v;
  char buf[200];
  if (status == StaticInitializer::Status::kWaiting) {
    v.imu_samples = imu.size() - s;
    std::snprintf(buf, sizeof buf, "the IMU data ends less than init.stationary_time = %g s after it", test.stationary_time);
    v.reason = buf;
    return v;
  }
  v.imu_samples = k - s + 1;
  v.accel_std = accel_std(imu, s, k);  // the initialiser's statistic, for the message
  const auto [vmax, n] = wheel_speed_max(wheel, imu[s].t, imu[k].t);
  v.wheel_speed_max = vmax;
  v.wheel_samples = n;
  if (status == StaticInitializer::Status::kMoving) {
    std::snprintf(buf, sizeof buf, "accel norm std %.3f m/s^2 over %g s > init.max_accel_std = %g", v.accel_std,
                  test.stationary_time, test.max_accel_std);
    v.reason = buf;
  } else if (n > 0 && !(vmax <= test.max_wheel_speed)) {
    std::snprintf(buf, sizeof buf, "wheel speed up to %.3f m/s; at rest below %g m/s", vmax, test.max_wheel_speed);
    v.reason = buf;
  } else {
    v.at_rest = true;
  }
  return v;
}

}  // namespace

RestVerdict test_rest(const std::vector<ImuSample>& imu, const std::vector<WheelSample>& wheel, double t,
                      const RestTest& test) {
  const auto it = std::lower_bound(imu.begin(), imu.end(), t, [](const ImuSample& a, double x) { return a.t < x; });
  if (it == imu.end()) {
    RestVerdict v;
    v.reason = "there is no IMU sample at or after it";
    return v;
  }
  return test_at(imu, wheel, static_cast<std::size_t>(it - imu.begin()), test);
}

std::vector<RestInterval> rest_intervals(const std::vector<ImuSample>& imu, const std::vector<WheelSample>& wheel,
                                         const RestTest& test) {
  // Sliding sums give the statistic of every start in O(n): with m = mean accel (vector) and r_i = |a_i|,
  // sum (r_i - |m|)^2 = sum r_i^2 - 2 |m| sum r_i + n |m|^2.
  const std::size_t n = imu.size();
  std::vector<Eigen::Vector3d> sum_a(n + 1, Eigen::Vector3d::Zero());
  std::vector<double> sum_r(n + 1, 0.0), sum_r2(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = imu[i].accel.norm();
    sum_a[i + 1] = sum_a[i] + imu[i].accel;
    sum_r[i + 1] = sum_r[i] + r;
    sum_r2[i + 1] = sum_r2[i] + r * r;
  }
  std::vector<RestInterval> out;
  bool open = false;
  std::size_t k = 0;
  for (std::size_t s = 0; s < n; ++s) {
    k = std::max(k, s);
    while (k < n && imu[k].t - imu[s].t < test.stationary_time) ++k;
    bool rest = false;
    if (k < n) {
      const double m = static_cast<double>(k - s + 1);
      const double mean_norm = ((sum_a[k + 1] - sum_a[s]) / m).norm();
      const double ss = (sum_r2[k + 1] - sum_r2[s]) - 2.0 * mean_norm * (sum_r[k + 1] - sum_r[s]) + m * mean_norm * mean_norm;
      rest = std::sqrt(std::max(ss, 0.0) / m) <= test.max_accel_std;
      if (rest) {
        const auto [vmax, nw] = wheel_speed_max(wheel, imu[s].t, imu[k].t);
        rest = nw == 0 || vmax <= test.max_wheel_speed;
      }
    }
    if (rest && !open) out.push_back({imu[s].t, imu[s].t});
    if (rest) out.back().last_start = imu[s].t;
    open = rest;
  }
  return out;
}

std::optional<double> nearest_rest_start(const std::vector<RestInterval>& intervals, double t) {
  std::optional<double> best;
  for (const RestInterval& r : intervals) {
    const double c = std::clamp(t, r.first_start, r.last_start);
    if (!best || std::abs(c - t) < std::abs(*best - t)) best = c;
  }
  return best;
}

}  // namespace liuw::apps
