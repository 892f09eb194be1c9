#include "liuw/core/uwb_model.hpp"

#include "liuw/core/so3.hpp"

namespace liuw {
namespace {

/// Projection of P onto the columns [rot, pos, p_I_U] -> 9 x 9.
Eigen::Matrix<double, 9, 9> pose_lever_cov(const StateMat& P) {
  const int c[3] = {idx::kRot, idx::kPos, idx::kPosIU};
  Eigen::Matrix<double, 9, 9> S;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) S.block<3, 3>(3 * i, 3 * j) = P.block<3, 3>(c[i], c[j]);
  return S;
}

}  // namespace

Eigen::Vector3d tag_position(const State& x, const RelativePose& rel, Eigen::Matrix<double, 3, 9>* H) {
  const Eigen::Vector3d q = rel.dR * x.p_I_U + rel.dp;  // tag at t_u expressed in I(t_k)
  if (H) {
    H->block<3, 3>(0, 0) = -x.R_G_I * so3::hat(q);
    H->block<3, 3>(0, 3).setIdentity();
    H->block<3, 3>(0, 6) = x.R_G_I * rel.dR;
  }
  return x.R_G_I * q + x.p_G_I;
}

double predicted_range(const State& x, const UwbRangeMeas& m, Eigen::Matrix<double, 1, 9>* H) {
  Eigen::Matrix<double, 3, 9> Hp;
  const Eigen::Vector3d d = tag_position(x, m.rel, H ? &Hp : nullptr) - m.p_G_anchor;
  const double r = d.norm();
  if (H) *H = (d / std::max(r, 1e-9)).transpose() * Hp;
  return r;
}

UwbRangeModel::UwbRangeModel(const UwbConfig& config, bool estimate_lever_arm, std::vector<UwbRangeMeas> ranges,
                             bool gate)
    : cfg_(config),
      estimate_lever_arm_(estimate_lever_arm),
      ranges_(std::move(ranges)),
      gate_on_(gate),
      ok_(ranges_.size(), 1) {}

RowCounts UwbRangeModel::linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) {
  const int nc = estimate_lever_arm_ ? 9 : 6;
  const BlockList cols = BlockList{idx::kRot, idx::kPos, idx::kPosIU}.prefix(nc / 3);
  Eigen::Matrix<double, 9, 9> Pk;
  if (ctx.iteration == 0 && ctx.P_prior) Pk = pose_lever_cov(*ctx.P_prior);
  if (ctx.iteration == 0) gate_ = RowCounts{};
  const double wr = 1.0 / (cfg_.range_std * cfg_.range_std);
  for (size_t i = 0; i < ranges_.size(); ++i) {
    Eigen::Matrix<double, 1, 9> H;
    const double r = ranges_[i].range - ranges_[i].bias.value_or(cfg_.range_bias) - predicted_range(x, ranges_[i], &H);  // eq. (9)
    if (!estimate_lever_arm_) H.tail<3>().setZero();
    if (ctx.iteration == 0) {  // innovation gate
      const double S = (H * Pk * H.transpose())(0, 0) + cfg_.range_std * cfg_.range_std;
      ok_[i] = !gate_on_ || (r * r / S) <= cfg_.gate_chi2_range;
      (ok_[i] ? gate_.used : gate_.rejected)++;
    }
    if (!ok_[i]) continue;
    Eigen::Matrix<double, 9, 9> A = wr * H.transpose() * H;
    Eigen::Matrix<double, 9, 1> b = wr * r * H.transpose();
    ne.add_reduced(A.topLeftCorner(nc, nc), b.head(nc), wr * r * r, 1, cols);
  }
  return gate_;
}

UwbPositionModel::UwbPositionModel(const UwbConfig& config, bool estimate_lever_arm,
                                   std::vector<UwbPositionMeas> positions)
    : cfg_(config), estimate_lever_arm_(estimate_lever_arm), positions_(std::move(positions)), ok_(positions_.size(), 1) {}

RowCounts UwbPositionModel::linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) {
  const int nc = estimate_lever_arm_ ? 9 : 6;
  const BlockList cols = BlockList{idx::kRot, idx::kPos, idx::kPosIU}.prefix(nc / 3);
  Eigen::Matrix<double, 9, 9> Pk;
  if (ctx.iteration == 0 && ctx.P_prior) Pk = pose_lever_cov(*ctx.P_prior);
  if (ctx.iteration == 0) gate_ = RowCounts{};
  const Eigen::Matrix3d W = Eigen::Matrix3d::Identity() / (cfg_.position_std * cfg_.position_std);
  for (size_t i = 0; i < positions_.size(); ++i) {
    Eigen::Matrix<double, 3, 9> H;
    const Eigen::Vector3d r = positions_[i].p_G_U - tag_position(x, positions_[i].rel, &H);  // eq. (6)
    if (!estimate_lever_arm_) H.rightCols<3>().setZero();
    if (ctx.iteration == 0) {
      const Eigen::Matrix3d S = H * Pk * H.transpose() + W.inverse();
      const double m2 = r.dot(S.ldlt().solve(r));
      ok_[i] = m2 <= cfg_.gate_chi2_position;
      (ok_[i] ? gate_.used : gate_.rejected)++;
    }
    if (!ok_[i]) continue;
    const Eigen::Matrix<double, 9, 9> A = H.transpose() * W * H;
    const Eigen::Matrix<double, 9, 1> b = H.transpose() * W * r;
    ne.add_reduced(A.topLeftCorner(nc, nc), b.head(nc), r.dot(W * r), 3, cols);
  }
  return gate_;
}

}  // namespace liuw
