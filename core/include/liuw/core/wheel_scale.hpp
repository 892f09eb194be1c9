// Online wheel scale factor (beyond the paper). Real wheels on coal and mud read 1-2 % off, which dominates the
// drift along the tunnel in LIW mode. While UWB or a non-degenerate LiDAR constrains the motion (LIU, LIO), a
// scalar Kalman filter learns s in z_forward = s * v_forward_true from the filter's posterior velocity; in LIW
// the wheel model uses z / s, with the remaining scale variance added to the measurement noise (per sample) and,
// as one error for the stretch, to the position (WheelUpdater::add_scale_drift).
#pragma once

#include "liuw/core/config.hpp"

namespace liuw {

class WheelScaleEstimator {
 public:
  explicit WheelScaleEstimator(const WheelConfig& config);
  /// Random walk of s over dt seconds.
  void predict(double dt);
  /// One observation: measured forward speed z, filter's forward speed v with variance var_v; the noise variance is
  /// multiplied by `inflation` (>= 1) for samples whose errors are correlated in time.
  void update(double z, double v, double var_v, double inflation = 1.0);
  /// Replaces the estimate (a scale re-learnt after a slip, wheel_slip.hpp).
  void reset(double scale, double variance) {
    s_ = scale;
    var_ = variance;
  }
  double scale() const { return s_; }
  double variance() const { return var_; }
  int updates() const { return updates_; }

 private:
  WheelConfig cfg_;
  double s_ = 1.0, var_;
  int updates_ = 0;
};

}  // namespace liuw
