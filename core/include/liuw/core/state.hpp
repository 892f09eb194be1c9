// The filter state of the paper's eq. (2) and its manifold operations.
//
// Error-state layout (36 dims, as the paper counts): gravity is a free 3-vector in R^3 (FAST-LIO2 keeps it on
// S2 with 2 dims; the paper's count of 36 implies R^3, and the prior on g keeps its magnitude).
//   [ dtheta_G_I (0-2) | dp_G_I (3-5) | dv_G_I (6-8) | db_g (9-11) | db_a (12-14) | dg_G (15-17) |
//     dtheta_I_L (18-20) | dp_I_L (21-23) | dtheta_I_U (24-26) | dp_I_U (27-29) | dtheta_I_W (30-32) | dp_I_W (33-35) ]
// Rotations are perturbed on the right: R (+) d = R Exp(d); vectors additively.
#pragma once

#include <Eigen/Core>

namespace liuw {

constexpr int kStateDim = 36;
using StateVec = Eigen::Matrix<double, kStateDim, 1>;
using StateMat = Eigen::Matrix<double, kStateDim, kStateDim>;

namespace idx {
constexpr int kRot = 0, kPos = 3, kVel = 6, kBg = 9, kBa = 12, kGrav = 15;
constexpr int kRotIL = 18, kPosIL = 21, kRotIU = 24, kPosIU = 27, kRotIW = 30, kPosIW = 33;
/// The rotation blocks (their boxminus Jacobian is Jr^{-1}, not identity).
constexpr int kRotationBlocks[] = {kRot, kRotIL, kRotIU, kRotIW};
}  // namespace idx

/// eq. (2): x = [R_G_I, p_G_I, v_G_I, b_g, b_a, g_G, T_I_L, T_I_U, T_I_W].
struct State {
  Eigen::Matrix3d R_G_I = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_G_I = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_G{0.0, 0.0, -9.81};
  Eigen::Matrix3d R_I_L = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_I_L = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_I_U = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_I_U = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_I_W = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_I_W = Eigen::Vector3d::Zero();

  /// x (+) dx.
  State boxplus(const StateVec& dx) const;
  /// this (-) other, so that other.boxplus(this->boxminus(other)) == *this.
  StateVec boxminus(const State& other) const;
  bool all_finite() const;
};

/// d(x (+) dx (-) x0)/d(dx) at dx = 0, where e = x (-) x0: block-diagonal, Jr^{-1}(e_R) on rotation blocks.
StateMat boxminus_jacobian(const StateVec& e);

}  // namespace liuw
