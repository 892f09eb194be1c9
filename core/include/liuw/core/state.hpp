// The filter state of the paper's eq. (2) and its manifold operations, plus the map anchor (beyond the paper).
//
// Error-state layout: the paper's 36 dims (gravity is a free 3-vector in R^3: FAST-LIO2 keeps it on S2 with 2 dims;
// the paper's count of 36 implies R^3, and the prior on g keeps its magnitude), then 6 for the map anchor:
//   [ dtheta_G_I (0-2) | dp_G_I (3-5) | dv_G_I (6-8) | db_g (9-11) | db_a (12-14) | dg_G (15-17) |
//     dtheta_I_L (18-20) | dp_I_L (21-23) | dtheta_I_U (24-26) | dp_I_U (27-29) | dtheta_I_W (30-32) | dp_I_W (33-35) |
//     dtheta_G_M (36-38) | dp_G_M (39-41) ]
// Rotations of eq. (2) are perturbed on the right: R (+) d = R Exp(d); vectors additively.
//
// The map anchor T_G_M: the local map is stored in its own frame M, built from estimated poses, so it carries their
// past errors. The LiDAR measures the pose in M (T_M_I = T_M_G T_G_I); UWB measures it in G. Keeping T_G_M in the
// state lets the LiDAR's scan-to-map information constrain the pose relative to the map only, so the covariance of
// the pose in G keeps the map's uncertainty (its drift per metre travelled), and UWB can correct the map and the pose
// together. Its error is a rotation and translation about the reference point p_G_ref (the robot's position at the
// epoch, not estimated): a stored map point m is truly at p_G_ref + Exp(dtheta_G_M) (T_G_M m - p_G_ref) + dp_G_M,
// so dp_G_M is the map's error at the robot and dtheta_G_M its rotation error, both in G.
#pragma once

#include <Eigen/Core>

namespace liuw {

constexpr int kPaperStateDim = 36;  ///< eq. (2)
constexpr int kStateDim = 42;       ///< eq. (2) and the map anchor
using StateVec = Eigen::Matrix<double, kStateDim, 1>;
using StateMat = Eigen::Matrix<double, kStateDim, kStateDim>;

namespace idx {
constexpr int kRot = 0, kPos = 3, kVel = 6, kBg = 9, kBa = 12, kGrav = 15;
constexpr int kRotIL = 18, kPosIL = 21, kRotIU = 24, kPosIU = 27, kRotIW = 30, kPosIW = 33;
constexpr int kRotGM = 36, kPosGM = 39;
/// The right-perturbed rotation blocks (their boxminus Jacobian is Jr^{-1}, not identity); the anchor's rotation is
/// perturbed on the left, about p_G_ref.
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
  Eigen::Matrix3d R_G_M = Eigen::Matrix3d::Identity();  ///< the map anchor (beyond the paper)
  Eigen::Vector3d p_G_M = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_G_ref = Eigen::Vector3d::Zero();    ///< reference point of the anchor's error (not estimated)

  /// x (+) dx.
  State boxplus(const StateVec& dx) const;
  /// this (-) other, so that other.boxplus(this->boxminus(other)) == *this (both with the same p_G_ref).
  StateVec boxminus(const State& other) const;
  bool all_finite() const;
  /// A map point stored in M, in G (T_G_M m), and a point of G in M.
  Eigen::Vector3d map_to_G(const Eigen::Vector3d& m) const { return R_G_M * m + p_G_M; }
  Eigen::Vector3d G_to_map(const Eigen::Vector3d& g) const { return R_G_M.transpose() * (g - p_G_M); }
};

/// d(x (+) dx (-) x0)/d(dx) at dx = 0, where e = x (-) x0: block-diagonal but for the anchor, Jr^{-1}(e_R) on the
/// right-perturbed rotations, Jl^{-1}(e_R) on the anchor's, and -[e_p]x between the anchor's translation and rotation.
StateMat boxminus_jacobian(const StateVec& e);

/// Moves the anchor's reference point to `p_G_ref` (the nominal T_G_M is unchanged): its translation error becomes
/// dp' = dp - [p_G_ref' - p_G_ref]x dtheta, applied to P.
void move_anchor_reference(State& x, StateMat& P, const Eigen::Vector3d& p_G_ref);

/// Adds Q [m^2] to the position covariance of the robot and of the map anchor as one common shift (the robot and
/// the map built from it move together; their relative position stays as certain).
void add_common_position_noise(StateMat& P, const Eigen::Matrix3d& Q);

}  // namespace liuw
