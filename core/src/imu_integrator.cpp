#include "liuw/core/imu_integrator.hpp"

#include "liuw/core/imu_propagator.hpp"
#include "liuw/core/so3.hpp"

namespace liuw {

ImuIntegrator::ImuIntegrator(const ImuConfig& config) : cfg_(config) {}

void ImuIntegrator::start(const ImuSample& last_sample, double t) {
  u_last_ = last_sample;
  t_last_imu_ = last_sample.t;
  buffer_.prune_through(t);
}

void ImuIntegrator::record(const FilterState& b, const ImuSample& a, const ImuSample& c) {
  TrajectorySample s;
  s.t = b.t;
  s.R_G_I = b.x.R_G_I;
  s.p_G_I = b.x.p_G_I;
  s.v_G_I = b.x.v_G_I;
  const Eigen::Vector3d w = 0.5 * (a.gyro + c.gyro) - b.x.b_g;
  s.omega_I = w;
  s.a_G = b.x.R_G_I * so3::Exp(0.5 * w * 1e-3) * (0.5 * (a.accel + c.accel) - b.x.b_a) + b.x.g_G;
  traj_.push(s);
}

const ImuTrajectory& ImuIntegrator::propagate_to(double t_k, FilterState& b, bool& gap) {
  traj_.clear();
  gap = false;
  while (!buffer_.empty() && buffer_.front().t <= t_k) {
    const ImuSample s = buffer_.take_front();
    const double dt = s.t - b.t;
    // The gap between consecutive IMU samples (the state time advances every epoch, so dt alone misses a gap that
    // spans several scan epochs).
    if (dt > cfg_.max_gap || s.t - t_last_imu_ > cfg_.max_gap) gap = true;
    t_last_imu_ = s.t;
    if (dt > 0.0) {
      record(b, u_last_, s);
      propagate(b.x, b.P, 0.5 * (u_last_.gyro + s.gyro), 0.5 * (u_last_.accel + s.accel), dt, cfg_);
      b.t = s.t;
    }
    u_last_ = s;
  }
  // Final partial step with the input interpolated at t_k (held when the next sample is not there yet).
  const double dt = t_k - b.t;
  const ImuSample next = buffer_.empty() ? u_last_ : buffer_.front();
  ImuSample mid = u_last_;
  if (!buffer_.empty() && next.t > u_last_.t) {
    const double a = (t_k - u_last_.t) / (next.t - u_last_.t);
    mid.gyro = u_last_.gyro + a * (next.gyro - u_last_.gyro);
    mid.accel = u_last_.accel + a * (next.accel - u_last_.accel);
  }
  record(b, u_last_, mid);
  if (dt > 0.0) {
    propagate(b.x, b.P, 0.5 * (u_last_.gyro + mid.gyro), 0.5 * (u_last_.accel + mid.accel), dt, cfg_);
    b.t = t_k;
    mid.t = t_k;
    u_last_ = mid;
  }
  // A closing sample at t_k so that lookups at t_k use the propagated end state.
  TrajectorySample end;
  end.t = b.t;
  end.R_G_I = b.x.R_G_I;
  end.p_G_I = b.x.p_G_I;
  end.v_G_I = b.x.v_G_I;
  end.omega_I = traj_.samples().back().omega_I;
  end.a_G = traj_.samples().back().a_G;
  traj_.push(end);
  return traj_;
}

}  // namespace liuw
