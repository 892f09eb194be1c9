// IMU forward propagation of eq. (1): x_{i+1} = x_i (+) (dt f(x_i, u_i, w_i)), with FAST-LIO2's f, F_x, F_w.
//
// Discretisation over one IMU interval [t_i, t_i + dt] with the mean input u = (gyro, accel) of the two samples:
//   w = gyro - b_g, phi = w dt, R_mid = R Exp(phi / 2), a_G = R_mid (accel - b_a) + g_G
//   R' = R Exp(phi),  p' = p + v dt + a_G dt^2 / 2,  v' = v + a_G dt;  biases: random walks; the rest constant.
// The mid-point rotation makes the mean second-order accurate (a noise-free 200 Hz drive stays within a
// millimetre over 10 s). F_x below is the exact Jacobian of this map (tested against finite differences).
#pragma once

#include <Eigen/Core>

#include "liuw/core/config.hpp"
#include "liuw/core/state.hpp"

namespace liuw {

/// Noise vector w = [n_g (rad/s), n_a (m/s^2), n_bg, n_ba (per-step bias increments)].
using NoiseJacobian = Eigen::Matrix<double, kStateDim, 12>;

/// Mean propagation (the discrete f of eq. 1).
State propagate_mean(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt);
/// F_x = d x' / d dx (error-state transition), exact for propagate_mean.
StateMat propagation_jacobian(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                              double dt);
/// F_w = d x' / d w.
NoiseJacobian noise_jacobian(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                             double dt);
/// Discrete covariance of w over dt from the continuous densities of ImuConfig.
Eigen::Matrix<double, 12, 1> noise_variances(const ImuConfig& noise, double dt);

/// Propagates mean and covariance: P' = F_x P F_x^T + F_w Q F_w^T, exploiting that F_x differs from the
/// identity only in the rows of R, p, v (O(n^2) per step instead of O(n^3)).
void propagate(State& x, StateMat& P, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt,
               const ImuConfig& noise);

}  // namespace liuw
