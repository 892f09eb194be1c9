// The wheel's part of an epoch (eq. 10-13): buffers the samples, and per epoch compensates those taken in the
// window to t_k once (rotation and velocity change from the IMU trajectory, the gyro at the sample's time). In LIW
// (or with wheel.fuse_in "always") they become the NHC velocity model, the forward speed divided by the learnt
// wheel scale; in LIU / LIO they teach the wheel-scale estimator after the update (beyond the paper).
#pragma once

#include <memory>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/timed_buffer.hpp"
#include "liuw/core/wheel_model.hpp"
#include "liuw/core/wheel_scale.hpp"

namespace liuw {

class WheelUpdater {
 public:
  /// `config` must outlive the updater.
  WheelUpdater(const WheelConfig& config, bool estimate_extrinsic);
  /// Buffers a sample; false (dropped) when it is not finite, a duplicate, or taken more than wheel.max_age before
  /// the last processed epoch (a late sample within max_age joins the next epoch).
  bool add(const WheelSample& sample, double last_epoch);
  /// Compensates the samples of (t_prev - max_age, t_k] to t_k with the epoch's IMU trajectory and the prior's gyro bias, and
  /// appends the velocity model to `models` when `mode` fuses the wheel. Returns the number of samples fused.
  int collect(double t_prev, double t_k, const ImuTrajectory& traj, const State& x_prior, Mode mode,
              std::vector<MeasurementModel*>& models);
  /// After the update: the scale's random walk over the epoch, and in LIU / LIO (a `valid` posterior) one scale
  /// observation per collected sample against the posterior's forward velocity.
  void learn_scale(double dt, const State& x, const StateMat& P, Mode mode, bool valid);
  double scale() const { return scale_.scale(); }
  /// Drops the samples at or before t (consumed).
  void prune_through(double t) { buffer_.prune_through(t); }
  /// Drops samples older than t (a bounded buffer when the epochs stop); returns how many.
  size_t drop_before(double t) { return buffer_.prune_before(t); }

 private:
  bool fuses(Mode mode) const;
  const WheelConfig& cfg_;
  bool estimate_extrinsic_;
  TimedBuffer<WheelSample> buffer_;
  WheelScaleEstimator scale_;
  std::vector<WheelMeas> epoch_;    // this epoch's samples compensated to t_k, measured forward speed in v_W.x()
  std::unique_ptr<WheelModel> model_;
};

}  // namespace liuw
