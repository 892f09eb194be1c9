#include "liuw/core/wheel_scale.hpp"

#include <cmath>

namespace liuw {

WheelScaleEstimator::WheelScaleEstimator(const WheelConfig& config)
    : cfg_(config), var_(config.scale_std * config.scale_std) {}

void WheelScaleEstimator::predict(double dt) { var_ += cfg_.scale_rw * cfg_.scale_rw * std::max(dt, 0.0); }

void WheelScaleEstimator::update(double z, double v, double var_v, double inflation) {
  if (std::abs(v) < cfg_.min_speed_for_scale || !std::isfinite(z) || !std::isfinite(v)) return;
  // z = s v + n, n ~ N(0, sigma_x^2 + s^2 var_v): a linear scalar Kalman update.
  const double R = inflation * (cfg_.noise_std.x() * cfg_.noise_std.x() + s_ * s_ * var_v);
  const double S = v * v * var_ + R;
  const double K = var_ * v / S;
  const double innov = z - s_ * v;
  if (innov * innov / S > 9.0) return;  // slip or stuck wheel: do not learn from it (3 sigma gate)
  s_ += K * innov;
  var_ = (1.0 - K * v) * var_;
  ++updates_;
}

}  // namespace liuw
