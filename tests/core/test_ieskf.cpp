// The iterated update of eq. (4): a linear-Gaussian case equals the closed-form Kalman update, and a nonlinear
// case (UWB ranges with a lever arm plus the prior) equals an independent batch Gauss-Newton solution.
#include <gtest/gtest.h>

#include <random>

#include "liuw/core/ieskf.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/uwb_model.hpp"

using namespace liuw;

namespace {

/// z = A p + B v + n (linear in two vector blocks).
class LinearModel : public MeasurementModel {
 public:
  Eigen::Matrix<double, 4, 3> A, B;
  Eigen::Matrix<double, 4, 1> z;
  Eigen::Matrix4d W;
  RowCounts linearize(const State& x, const LinearizeContext&, NormalEquations& ne) override {
    Eigen::Matrix<double, 4, 6> H;
    H << A, B;
    const Eigen::Vector4d r = z - A * x.p_G_I - B * x.v_G_I;
    ne.add(H, r, W, {idx::kPos, idx::kVel});
    return {4, 0};
  }
};

/// The linear model with no information in its first linearisation (as a model whose first-iteration weights
/// differ from its final ones); it asks for another iteration when a step from that linearisation converged.
class LateModel : public LinearModel {
 public:
  bool ask = true;
  RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override {
    return ctx.iteration > 0 ? LinearModel::linearize(x, ctx, ne) : RowCounts{};
  }
  bool wants_another_iteration(const State&, const LinearizeContext& ctx) override {
    return ask && ctx.iteration == 0;
  }
};

StateMat random_spd(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  StateMat A;
  for (int i = 0; i < kStateDim; ++i)
    for (int j = 0; j < kStateDim; ++j) A(i, j) = n(rng);
  return scale * (A * A.transpose() / kStateDim + 0.1 * StateMat::Identity());
}

}  // namespace

TEST(Ieskf, LinearGaussianEqualsKalmanUpdate) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  State x;
  x.p_G_I = Eigen::Vector3d(1, 2, 3);
  x.v_G_I = Eigen::Vector3d(-0.5, 0.2, 0.1);
  StateMat P = random_spd(rng, 0.5);
  // A vector-space problem: rotations (and the map anchor, whose translation error is about a point) uncorrelated
  // with the rest, so the manifold terms vanish.
  for (int b : {idx::kRot, idx::kRotIL, idx::kRotIU, idx::kRotIW, idx::kRotGM, idx::kPosGM}) {
    const Eigen::Matrix3d Pbb = P.block<3, 3>(b, b);
    P.middleRows<3>(b).setZero();
    P.middleCols<3>(b).setZero();
    P.block<3, 3>(b, b) = Pbb;
  }
  LinearModel m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      m.A(i, j) = n(rng);
      m.B(i, j) = n(rng);
    }
  m.z << 1.0, -2.0, 0.5, 3.0;
  const Eigen::Vector4d sig(0.1, 0.2, 0.3, 0.4);
  m.W = sig.cwiseProduct(sig).cwiseInverse().asDiagonal();
  // Closed form over the full 36-dim state.
  Eigen::Matrix<double, 4, kStateDim> H = Eigen::Matrix<double, 4, kStateDim>::Zero();
  H.block<4, 3>(0, idx::kPos) = m.A;
  H.block<4, 3>(0, idx::kVel) = m.B;
  const Eigen::Matrix4d R = m.W.inverse();
  const Eigen::Matrix<double, kStateDim, 4> K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
  const Eigen::Vector4d innov = m.z - m.A * x.p_G_I - m.B * x.v_G_I;
  const StateVec dx = K * innov;
  const StateMat P_kf = (StateMat::Identity() - K * H) * P;

  State xe = x;
  StateMat Pe = P;
  IekfOptions opt;
  opt.max_iterations = 10;
  opt.convergence_eps = 1e-12;
  const UpdateResult res = iterated_update(xe, Pe, {&m}, opt);
  ASSERT_TRUE(res.ok);
  EXPECT_TRUE(res.converged);
  EXPECT_LE(res.iterations, 3);
  EXPECT_NEAR((xe.boxminus(x) - dx).norm(), 0.0, 1e-10);
  EXPECT_NEAR((Pe - P_kf).norm() / P_kf.norm(), 0.0, 1e-9);
  EXPECT_LT(res.cost_after, res.cost_before);
}

TEST(Ieskf, NonlinearEqualsBatchGaussNewton) {
  // Prior on the pose (rotation + position); ranges from a tag with a 0.6 m lever arm to six anchors.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  State x_true;
  x_true.R_G_I = so3::Exp(Eigen::Vector3d(0.05, -0.03, 0.8));
  x_true.p_G_I = Eigen::Vector3d(12.0, 0.5, 1.0);
  x_true.p_I_U = Eigen::Vector3d(0.3, -0.2, 0.6);
  State x_prior = x_true;
  x_prior.R_G_I = x_true.R_G_I * so3::Exp(Eigen::Vector3d(0.02, -0.01, 0.15));
  x_prior.p_G_I += Eigen::Vector3d(0.4, -0.3, 0.2);
  StateMat P = StateMat::Identity() * 1e-4;
  P.topLeftCorner<6, 6>() = random_spd(rng, 0.05).topLeftCorner<6, 6>();

  UwbConfig cfg;
  cfg.range_std = 0.05;
  cfg.gate_chi2_range = 1e12;
  std::vector<UwbRangeMeas> meas;
  const Eigen::Vector3d anchors[6] = {{11.4, 1.7, 2.2}, {16.7, 1.8, 2.2}, {16.5, -1.5, 2.2},
                                      {11.5, -1.5, 0.1}, {14.0, 0.0, 3.0}, {9.0, 1.0, 0.5}};
  for (const auto& a : anchors) {
    const Eigen::Vector3d tag = x_true.R_G_I * x_true.p_I_U + x_true.p_G_I;
    meas.push_back({a, (tag - a).norm() + 0.05 * n(rng), RelativePose{}, std::nullopt});
  }
  UwbRangeModel model(cfg, false, meas);
  IekfOptions opt;
  opt.max_iterations = 50;
  opt.convergence_eps = 1e-13;
  opt.active.assign(kStateDim, false);
  for (int i = 0; i < 6; ++i) opt.active[static_cast<size_t>(i)] = true;
  State x_est = x_prior;
  StateMat P_est = P;
  const UpdateResult res = iterated_update(x_est, P_est, {&model}, opt);
  ASSERT_TRUE(res.ok);
  EXPECT_TRUE(res.converged);

  // Independent batch Gauss-Newton over xi = x (-) x_prior (6 dims) with finite-difference Jacobians.
  const Eigen::Matrix<double, 6, 6> Pinv = P.topLeftCorner<6, 6>().inverse();
  auto residuals = [&](const Eigen::Matrix<double, 6, 1>& xi) {
    StateVec d = StateVec::Zero();
    d.head<6>() = xi;
    const State x = x_prior.boxplus(d);
    Eigen::Matrix<double, 12, 1> r;  // whitened: [L^T xi (6); ranges (6)]
    const Eigen::Matrix<double, 6, 6> L = Pinv.llt().matrixU();
    r.head<6>() = L * xi;
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector3d tag = x.R_G_I * x.p_I_U + x.p_G_I;
      r(6 + i) = (meas[static_cast<size_t>(i)].range - (tag - anchors[i]).norm()) / cfg.range_std;
    }
    return r;
  };
  Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
  for (int it = 0; it < 100; ++it) {
    const auto r0 = residuals(xi);
    Eigen::Matrix<double, 12, 6> J;
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
      e(k) = 1e-7;
      J.col(k) = (residuals(xi + e) - residuals(xi - e)) / 2e-7;
    }
    const Eigen::Matrix<double, 6, 1> step = -(J.transpose() * J).ldlt().solve(J.transpose() * r0);
    xi += step;
    if (step.norm() < 1e-14) break;
  }
  EXPECT_NEAR((x_est.boxminus(x_prior).head<6>() - xi).norm(), 0.0, 1e-8);
  // And the estimate moved towards the truth.
  EXPECT_LT((x_est.p_G_I - x_true.p_G_I).norm(), (x_prior.p_G_I - x_true.p_G_I).norm());
}

TEST(Ieskf, HeldStatesDoNotMove) {
  State x;
  x.p_I_U = Eigen::Vector3d(0.1, 0.2, 0.3);
  StateMat P = StateMat::Identity() * 0.01;
  UwbConfig cfg;
  cfg.gate_chi2_range = 1e12;
  UwbRangeModel model(cfg, true,
                      {{Eigen::Vector3d(5, 0, 0), 4.0, RelativePose{}, std::nullopt}, {Eigen::Vector3d(0, 5, 0), 4.5, RelativePose{}, std::nullopt}});
  IekfOptions opt;
  for (int i = idx::kPosIU; i < idx::kPosIU + 3; ++i) opt.active[static_cast<size_t>(i)] = false;
  const UpdateResult res = iterated_update(x, P, {&model}, opt);
  ASSERT_TRUE(res.ok);
  EXPECT_EQ(x.p_I_U, Eigen::Vector3d(0.1, 0.2, 0.3));
  // Held states keep their prior variance and lose their cross-covariances.
  EXPECT_NEAR((P.block<3, 3>(idx::kPosIU, idx::kPosIU) - Eigen::Matrix3d::Identity() * 0.01).norm(), 0.0, 1e-15);
  EXPECT_EQ((P.block<3, 3>(idx::kPos, idx::kPosIU).norm()), 0.0);
  EXPECT_LT(P(idx::kPos, idx::kPos), 0.01);
}

// A zero first step is not convergence when a model says its linearisation will change: the update goes on and
// reaches the closed-form Kalman solution; without the request it stops at the prior.
TEST(Ieskf, ModelCanAskForAnotherIteration) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  State x;
  x.p_G_I = Eigen::Vector3d(1, 2, 3);
  StateMat P = StateMat::Identity() * 0.3;
  LateModel m;
  m.A.setZero();
  m.B.setZero();
  for (int i = 0; i < 3; ++i) m.A(i, i) = 1.0;
  m.A(3, 0) = 1.0;
  m.z << 1.5, 1.7, 3.4, 1.2;
  m.W = Eigen::Matrix4d::Identity() * 100.0;
  // Closed form: only the position block is observed and P is diagonal.
  const Eigen::Matrix3d Pp = P.block<3, 3>(idx::kPos, idx::kPos);
  const Eigen::Matrix3d Lambda = Pp.inverse() + m.A.transpose() * m.W * m.A;
  const Eigen::Vector3d p_kf = x.p_G_I + Lambda.ldlt().solve(m.A.transpose() * m.W * (m.z - m.A * x.p_G_I));
  IekfOptions opt;  // defaults: 5 iterations, 1e-4
  State xe = x;
  StateMat Pe = P;
  UpdateResult res = iterated_update(xe, Pe, {&m}, opt);
  ASSERT_TRUE(res.ok);
  EXPECT_TRUE(res.converged);
  EXPECT_GE(res.iterations, 2);
  EXPECT_NEAR((xe.p_G_I - p_kf).norm(), 0.0, 1e-10);

  m.ask = false;
  xe = x;
  Pe = P;
  res = iterated_update(xe, Pe, {&m}, opt);
  ASSERT_TRUE(res.ok);
  EXPECT_EQ(res.iterations, 1);
  EXPECT_NEAR((xe.p_G_I - x.p_G_I).norm(), 0.0, 1e-12);
}
