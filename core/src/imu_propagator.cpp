#include "liuw/core/imu_propagator.hpp"

#include "liuw/core/so3.hpp"

namespace liuw {
namespace {

struct Terms {
  Eigen::Vector3d phi, f;  // phi = (gyro - b_g) dt, f = accel - b_a
  Eigen::Matrix3d Exp_phi, Exp_half, R_mid;
};

Terms terms(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt) {
  Terms t;
  t.phi = (gyro - x.b_g) * dt;
  t.f = accel - x.b_a;
  t.Exp_phi = so3::Exp(t.phi);
  t.Exp_half = so3::Exp(0.5 * t.phi);
  t.R_mid = x.R_G_I * t.Exp_half;
  return t;
}

}  // namespace

State propagate_mean(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt) {
  const Terms t = terms(x, gyro, accel, dt);
  const Eigen::Vector3d a_G = t.R_mid * t.f + x.g_G;
  State y = x;
  y.R_G_I = so3::normalize(x.R_G_I * t.Exp_phi);
  y.p_G_I = x.p_G_I + x.v_G_I * dt + 0.5 * a_G * dt * dt;
  y.v_G_I = x.v_G_I + a_G * dt;
  return y;
}

namespace {

// Jacobians of a_G = R Exp(phi/2) f + g w.r.t. dtheta, db_g, db_a, dg (rows of the acceleration).
struct AccelJac {
  Eigen::Matrix3d theta, bg, ba;
};

AccelJac accel_jacobian(const Terms& t, double dt) {
  AccelJac J;
  const Eigen::Matrix3d Rf_hat = t.R_mid * so3::hat(t.f);
  J.theta = -Rf_hat * t.Exp_half.transpose();
  J.bg = 0.5 * dt * Rf_hat * so3::Jr(0.5 * t.phi);
  J.ba = -t.R_mid;
  return J;
}

}  // namespace

StateMat propagation_jacobian(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                              double dt) {
  const Terms t = terms(x, gyro, accel, dt);
  const AccelJac Ja = accel_jacobian(t, dt);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  StateMat F = StateMat::Identity();
  using namespace idx;
  F.block<3, 3>(kRot, kRot) = t.Exp_phi.transpose();
  F.block<3, 3>(kRot, kBg) = -so3::Jr(t.phi) * dt;
  const double h = 0.5 * dt * dt;
  F.block<3, 3>(kPos, kRot) = h * Ja.theta;
  F.block<3, 3>(kPos, kVel) = I * dt;
  F.block<3, 3>(kPos, kBg) = h * Ja.bg;
  F.block<3, 3>(kPos, kBa) = h * Ja.ba;
  F.block<3, 3>(kPos, kGrav) = h * I;
  F.block<3, 3>(kVel, kRot) = dt * Ja.theta;
  F.block<3, 3>(kVel, kBg) = dt * Ja.bg;
  F.block<3, 3>(kVel, kBa) = dt * Ja.ba;
  F.block<3, 3>(kVel, kGrav) = dt * I;
  return F;
}

NoiseJacobian noise_jacobian(const State& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                             double dt) {
  // The true rates are (gyro - n_g) and (accel - n_a), so the noises enter exactly like +db_g and +db_a;
  // the bias increments n_bg, n_ba add to the biases.
  const StateMat F = propagation_jacobian(x, gyro, accel, dt);
  NoiseJacobian G = NoiseJacobian::Zero();
  using namespace idx;
  G.middleCols<3>(0) = F.middleCols<3>(kBg);
  G.middleCols<3>(0).middleRows<3>(kBg).setZero();
  G.middleCols<3>(3) = F.middleCols<3>(kBa);
  G.middleCols<3>(3).middleRows<3>(kBa).setZero();
  G.block<3, 3>(kBg, 6).setIdentity();
  G.block<3, 3>(kBa, 9).setIdentity();
  return G;
}

Eigen::Matrix<double, 12, 1> noise_variances(const ImuConfig& n, double dt) {
  Eigen::Matrix<double, 12, 1> q;
  q.segment<3>(0).setConstant(n.gyro_noise * n.gyro_noise / dt);
  q.segment<3>(3).setConstant(n.accel_noise * n.accel_noise / dt);
  q.segment<3>(6).setConstant(n.gyro_bias_rw * n.gyro_bias_rw * dt);
  q.segment<3>(9).setConstant(n.accel_bias_rw * n.accel_bias_rw * dt);
  return q;
}

void propagate(State& x, StateMat& P, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt,
               const ImuConfig& noise) {
  if (dt <= 0.0) return;
  const StateMat F = propagation_jacobian(x, gyro, accel, dt);
  const NoiseJacobian G = noise_jacobian(x, gyro, accel, dt);
  // F = I + E with E non-zero only in rows 0..8 (R, p, v) and columns 0..17.
  Eigen::Matrix<double, 9, 18> E = F.block<9, 18>(0, 0);
  E -= Eigen::Matrix<double, 9, 18>::Identity();
  const Eigen::Matrix<double, 9, kStateDim> X = E * P.topRows<18>();  // E P
  const Eigen::Matrix<double, 9, 9> EPEt = X.leftCols<18>() * E.transpose();
  P.topRows<9>() += X;
  P.leftCols<9>() += X.transpose();
  P.topLeftCorner<9, 9>() += EPEt;
  // Noise: G Q G^T, with G non-zero in rows 0..14.
  const Eigen::Matrix<double, 12, 1> q = noise_variances(noise, dt);
  const Eigen::Matrix<double, 15, 12> Gs = G.topRows<15>();
  P.topLeftCorner<15, 15>() += Gs * q.asDiagonal() * Gs.transpose();
  x = propagate_mean(x, gyro, accel, dt);
}

}  // namespace liuw
