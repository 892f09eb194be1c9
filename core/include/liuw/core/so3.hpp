// SO(3) utilities: hat/vee, Exp/Log and the right Jacobian with its inverse.
// Convention: right perturbation, R (+) dtheta = R * Exp(dtheta); Exp(phi + dphi) ~ Exp(phi) Exp(Jr(phi) dphi).
#pragma once

#include <Eigen/Core>

namespace liuw::so3 {

Eigen::Matrix3d hat(const Eigen::Vector3d& v);
Eigen::Vector3d vee(const Eigen::Matrix3d& S);
/// Exponential map (Rodrigues), exact to machine precision near zero.
Eigen::Matrix3d Exp(const Eigen::Vector3d& phi);
/// Logarithm, with |result| in [0, pi]; robust near identity and near a rotation of pi.
Eigen::Vector3d Log(const Eigen::Matrix3d& R);
/// Right Jacobian Jr(phi): Exp(phi + d) = Exp(phi) Exp(Jr(phi) d) to first order.
Eigen::Matrix3d Jr(const Eigen::Vector3d& phi);
/// Inverse of the right Jacobian: Log(Exp(phi) Exp(d)) = phi + Jr^{-1}(phi) d to first order.
Eigen::Matrix3d JrInv(const Eigen::Vector3d& phi);
/// Re-orthonormalises a nearly orthonormal matrix.
Eigen::Matrix3d normalize(const Eigen::Matrix3d& R);

}  // namespace liuw::so3
