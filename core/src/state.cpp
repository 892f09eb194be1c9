#include "liuw/core/state.hpp"

#include "liuw/core/so3.hpp"

namespace liuw {

State State::boxplus(const StateVec& dx) const {
  State x = *this;
  x.R_G_I = so3::normalize(R_G_I * so3::Exp(dx.segment<3>(idx::kRot)));
  x.p_G_I += dx.segment<3>(idx::kPos);
  x.v_G_I += dx.segment<3>(idx::kVel);
  x.b_g += dx.segment<3>(idx::kBg);
  x.b_a += dx.segment<3>(idx::kBa);
  x.g_G += dx.segment<3>(idx::kGrav);
  x.R_I_L = so3::normalize(R_I_L * so3::Exp(dx.segment<3>(idx::kRotIL)));
  x.p_I_L += dx.segment<3>(idx::kPosIL);
  x.R_I_U = so3::normalize(R_I_U * so3::Exp(dx.segment<3>(idx::kRotIU)));
  x.p_I_U += dx.segment<3>(idx::kPosIU);
  x.R_I_W = so3::normalize(R_I_W * so3::Exp(dx.segment<3>(idx::kRotIW)));
  x.p_I_W += dx.segment<3>(idx::kPosIW);
  const Eigen::Matrix3d dR_M = so3::Exp(dx.segment<3>(idx::kRotGM));
  x.R_G_M = so3::normalize(dR_M * R_G_M);
  x.p_G_M = dR_M * (p_G_M - p_G_ref) + p_G_ref + dx.segment<3>(idx::kPosGM);
  return x;
}

StateVec State::boxminus(const State& o) const {
  StateVec d;
  d.segment<3>(idx::kRot) = so3::Log(o.R_G_I.transpose() * R_G_I);
  d.segment<3>(idx::kPos) = p_G_I - o.p_G_I;
  d.segment<3>(idx::kVel) = v_G_I - o.v_G_I;
  d.segment<3>(idx::kBg) = b_g - o.b_g;
  d.segment<3>(idx::kBa) = b_a - o.b_a;
  d.segment<3>(idx::kGrav) = g_G - o.g_G;
  d.segment<3>(idx::kRotIL) = so3::Log(o.R_I_L.transpose() * R_I_L);
  d.segment<3>(idx::kPosIL) = p_I_L - o.p_I_L;
  d.segment<3>(idx::kRotIU) = so3::Log(o.R_I_U.transpose() * R_I_U);
  d.segment<3>(idx::kPosIU) = p_I_U - o.p_I_U;
  d.segment<3>(idx::kRotIW) = so3::Log(o.R_I_W.transpose() * R_I_W);
  d.segment<3>(idx::kPosIW) = p_I_W - o.p_I_W;
  const Eigen::Vector3d e_M = so3::Log(R_G_M * o.R_G_M.transpose());
  d.segment<3>(idx::kRotGM) = e_M;
  d.segment<3>(idx::kPosGM) = p_G_M - o.p_G_ref - so3::Exp(e_M) * (o.p_G_M - o.p_G_ref);
  return d;
}

bool State::all_finite() const {
  return R_G_I.allFinite() && p_G_I.allFinite() && v_G_I.allFinite() && b_g.allFinite() &&
         b_a.allFinite() && g_G.allFinite() && R_I_L.allFinite() && p_I_L.allFinite() &&
         R_I_U.allFinite() && p_I_U.allFinite() && R_I_W.allFinite() && p_I_W.allFinite() && R_G_M.allFinite() &&
         p_G_M.allFinite() && p_G_ref.allFinite();
}

StateMat boxminus_jacobian(const StateVec& e) {
  StateMat J = StateMat::Identity();
  for (int b : idx::kRotationBlocks) J.block<3, 3>(b, b) = so3::JrInv(e.segment<3>(b));
  J.block<3, 3>(idx::kRotGM, idx::kRotGM) = so3::JrInv(-e.segment<3>(idx::kRotGM));  // Jl^{-1}(e) = Jr^{-1}(-e)
  J.block<3, 3>(idx::kPosGM, idx::kRotGM) = -so3::hat(e.segment<3>(idx::kPosGM));
  return J;
}

void move_anchor_reference(State& x, StateMat& P, const Eigen::Vector3d& p_G_ref) {
  const Eigen::Matrix3d S = so3::hat(p_G_ref - x.p_G_ref);
  // F = I except F(dp_M, dtheta_M) = -S: P' = F P F^T.
  const Eigen::Matrix<double, 3, kStateDim> rows = P.middleRows<3>(idx::kRotGM);
  P.middleRows<3>(idx::kPosGM) -= S * rows;
  const Eigen::Matrix<double, kStateDim, 3> cols = P.middleCols<3>(idx::kRotGM);
  P.middleCols<3>(idx::kPosGM) -= cols * S.transpose();
  x.p_G_ref = p_G_ref;
}

void add_common_position_noise(StateMat& P, const Eigen::Matrix3d& Q) {
  for (const int a : {idx::kPos, idx::kPosGM}) {
    for (const int b : {idx::kPos, idx::kPosGM}) P.block<3, 3>(a, b) += Q;
  }
}

}  // namespace liuw
