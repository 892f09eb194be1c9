// A random filter state for Jacobian tests: rotations anywhere, extrinsics near identity.
#pragma once

#include <random>

#include "liuw/core/so3.hpp"
#include "liuw/core/state.hpp"

namespace liuw::test {

inline State random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  auto v3 = [&](double s) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) v(i) = n(rng) * s;
    return v;
  };
  State x;
  x.R_G_I = so3::Exp(v3(1.0));
  x.p_G_I = v3(10.0);
  x.v_G_I = v3(1.0);
  x.b_g = v3(0.01);
  x.b_a = v3(0.1);
  x.g_G = Eigen::Vector3d(0, 0, -9.81) + v3(0.01);
  x.R_I_L = so3::Exp(v3(0.1));
  x.p_I_L = v3(0.3);
  x.R_I_U = so3::Exp(v3(0.1));
  x.p_I_U = v3(0.4);
  x.R_I_W = so3::Exp(v3(0.1));
  x.p_I_W = v3(0.4);
  x.R_G_M = so3::Exp(v3(0.05));
  x.p_G_M = v3(0.5);
  x.p_G_ref = x.p_G_I + v3(2.0);
  return x;
}

}  // namespace liuw::test
