// IMU forward propagation over one epoch (eq. 1): owns the IMU buffer and moves the filter's belief to the epoch
// time t_k with the mean input of consecutive samples (the input interpolated at t_k for the last partial step),
// recording the IMU trajectory that the deskew (backward propagation) and the UWB / wheel compensation use.
#pragma once

#include <string>

#include "liuw/core/config.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/filter_state.hpp"
#include "liuw/core/timed_buffer.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

class ImuIntegrator {
 public:
  /// `config` must outlive the integrator.
  explicit ImuIntegrator(const ImuConfig& config);
  /// Starts at the initial belief's time with the input of the sample taken then.
  void start(const ImuSample& last_sample, double t);
  /// Buffers a sample (the caller drops out-of-order ones); samples at or before the state time are skipped.
  void add(const ImuSample& sample) { buffer_.insert(sample); }
  /// Propagates `belief` to t_k with every buffered sample up to t_k and returns the IMU trajectory of the epoch
  /// (valid until the next call). `gap` is set when consecutive IMU samples are more than imu.max_gap apart.
  const ImuTrajectory& propagate_to(double t_k, FilterState& belief, bool& gap);
  /// Drops buffered samples at or before t (at initialisation).
  void drop_through(double t) { buffer_.prune_through(t); }
  size_t buffered() const { return buffer_.size(); }

 private:
  void record(const FilterState& belief, const ImuSample& a, const ImuSample& b);
  const ImuConfig& cfg_;
  TimedBuffer<ImuSample> buffer_;
  ImuSample u_last_;          // input at the state time (the last sample consumed, or the interpolated one at t_k)
  double t_last_imu_ = 0.0;   // stamp of the last real IMU sample consumed
  ImuTrajectory traj_;
};

}  // namespace liuw
