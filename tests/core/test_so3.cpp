// SO(3): Exp/Log round trips and the right Jacobian against finite differences, at identity, near identity,
// at random rotations and near a rotation of pi.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "liuw/core/so3.hpp"

using namespace liuw;

namespace {

std::vector<Eigen::Vector3d> test_points() {
  std::vector<Eigen::Vector3d> v = {Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-9, -2e-9, 5e-10),
                                    Eigen::Vector3d(1e-5, 3e-5, -2e-5), Eigen::Vector3d(0, 0, M_PI - 1e-6),
                                    Eigen::Vector3d(M_PI - 1e-3, 0, 0) * 1.0,
                                    Eigen::Vector3d(1, 1, 1).normalized() * (M_PI - 1e-4)};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.8, 1.8);
  for (int i = 0; i < 20; ++i) v.emplace_back(u(rng), u(rng), u(rng));
  return v;
}

}  // namespace

TEST(So3, HatVee) {
  const Eigen::Vector3d a(1, -2, 3), b(-0.5, 4, 2);
  EXPECT_NEAR((so3::hat(a) * b - a.cross(b)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((so3::vee(so3::hat(a)) - a).norm(), 0.0, 1e-15);
}

TEST(So3, ExpLogRoundTripAndOrthonormal) {
  for (const auto& phi : test_points()) {
    const Eigen::Matrix3d R = so3::Exp(phi);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    if (phi.norm() < M_PI - 1e-5) {
      EXPECT_NEAR((so3::Log(R) - phi).norm(), 0.0, 1e-9 * std::max(1.0, phi.norm())) << phi.transpose();
    } else {  // near pi: Log may return -phi direction; the rotation must match
      EXPECT_NEAR((so3::Exp(so3::Log(R)) - R).norm(), 0.0, 1e-8);
    }
  }
}

TEST(So3, ExpMatchesAngleAxis) {
  for (const auto& phi : test_points()) {
    if (phi.norm() < 1e-12) continue;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    EXPECT_NEAR((so3::Exp(phi) - R).norm(), 0.0, 1e-12);
  }
}

TEST(So3, RightJacobianFiniteDifference) {
  const double h = 1e-6;
  for (const auto& phi : test_points()) {
    if (phi.norm() > M_PI - 1e-2) continue;  // Jr is fine but the FD through Log is ill-conditioned there
    Eigen::Matrix3d J_fd;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = Eigen::Vector3d::Unit(k) * h;
      // Exp(phi + d) = Exp(phi) Exp(Jr d)  =>  Jr d = Log(Exp(phi)^T Exp(phi + d))
      J_fd.col(k) = (so3::Log(so3::Exp(phi).transpose() * so3::Exp(phi + d)) -
                     so3::Log(so3::Exp(phi).transpose() * so3::Exp(phi - d))) / (2 * h);
    }
    EXPECT_NEAR((so3::Jr(phi) - J_fd).norm(), 0.0, 1e-7) << phi.transpose();
  }
}

TEST(So3, RightJacobianInverse) {
  for (const auto& phi : test_points()) {
    if (phi.norm() > M_PI - 1e-2) continue;
    EXPECT_NEAR((so3::Jr(phi) * so3::JrInv(phi) - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
    // JrInv is the derivative of Log(Exp(phi) Exp(d)) at d = 0.
    const double h = 1e-6;
    Eigen::Matrix3d J_fd;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = Eigen::Vector3d::Unit(k) * h;
      J_fd.col(k) = (so3::Log(so3::Exp(phi) * so3::Exp(d)) - so3::Log(so3::Exp(phi) * so3::Exp(-d))) / (2 * h);
    }
    EXPECT_NEAR((so3::JrInv(phi) - J_fd).norm(), 0.0, 1e-6) << phi.transpose();
  }
}
