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
  return d;
}

bool State::all_finite() const {
  return R_G_I.allFinite() && p_G_I.allFinite() && v_G_I.allFinite() && b_g.allFinite() &&
         b_a.allFinite() && g_G.allFinite() && R_I_L.allFinite() && p_I_L.allFinite() &&
         R_I_U.allFinite() && p_I_U.allFinite() && R_I_W.allFinite() && p_I_W.allFinite();
}

StateMat boxminus_jacobian(const StateVec& e) {
  StateMat J = StateMat::Identity();
  for (int b : idx::kRotationBlocks) J.block<3, 3>(b, b) = so3::JrInv(e.segment<3>(b));
  return J;
}

}  // namespace liuw
