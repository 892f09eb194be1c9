#include "liuw/core/uwb_heading.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <set>

namespace liuw {
namespace {

Eigen::Matrix3d rz(double psi) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(0, 0) = std::cos(psi);
  R(0, 1) = -std::sin(psi);
  R(1, 0) = std::sin(psi);
  R(1, 1) = std::cos(psi);
  return R;
}

struct Fit {
  double psi = 0.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
};

/// The tag at range i under (psi, t), and its derivative in psi.
Eigen::Vector3d tag(const ReentryRange& r, const Eigen::Vector3d& p0, const Fit& f, Eigen::Vector3d* d_psi) {
  const Eigen::Vector3d u = r.q_G - p0;
  if (d_psi) *d_psi = rz(f.psi) * Eigen::Vector3d(-u.y(), u.x(), 0.0);
  return p0 + rz(f.psi) * u + f.t;
}

double residual(const ReentryRange& r, const Eigen::Vector3d& p0, const Fit& f) {
  return r.range - (tag(r, p0, f, nullptr) - r.p_G_anchor).norm();
}

/// Gauss-Newton over t (with psi fixed: `with_psi` false) or over (psi, t), on the ranges `use`. A weak prior
/// (1 m on t, 1 rad on psi) keeps a direction the ranges do not see in place.
bool refine(const std::vector<ReentryRange>& rs, const std::vector<size_t>& use, const Eigen::Vector3d& p0,
            double w, bool with_psi, Fit& f) {
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix4d A = Eigen::Vector4d(with_psi ? 1.0 : 1e12, 1.0, 1.0, 1.0).asDiagonal();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    b.tail<3>() = -f.t;
    for (const size_t i : use) {
      Eigen::Vector3d dpsi;
      const Eigen::Vector3d d = tag(rs[i], p0, f, &dpsi) - rs[i].p_G_anchor;
      const double n = d.norm();
      if (n < 1e-6) return false;
      const Eigen::Vector3d e = d / n;
      Eigen::Vector4d J;
      J << e.dot(dpsi), e;
      A += w * J * J.transpose();
      b += w * J * (rs[i].range - n);
    }
    const Eigen::Vector4d step = A.ldlt().solve(b);
    if (!step.allFinite()) return false;
    if (with_psi) f.psi += step(0);
    f.t += step.tail<3>();
    f.cov = A.inverse();
    if (step.norm() < 1e-6) return true;
  }
  return false;
}

std::vector<size_t> consistent(const std::vector<ReentryRange>& rs, const Eigen::Vector3d& p0, const Fit& f,
                               double gate) {
  std::vector<size_t> in;
  for (size_t i = 0; i < rs.size(); ++i) {
    if (std::abs(residual(rs[i], p0, f)) <= gate) in.push_back(i);
  }
  return in;
}

}  // namespace

HeadingResult solve_heading(const std::vector<ReentryRange>& rs, const Eigen::Vector3d& p0,
                            const ReentryCriteria& crit) {
  HeadingResult out;
  const double w = 1.0 / (crit.range_std * crit.range_std), gate = crit.gate_sigmas * crit.range_std;
  std::vector<size_t> all(rs.size());
  for (size_t i = 0; i < rs.size(); ++i) all[i] = i;
  Fit best;
  std::vector<size_t> best_in;
  constexpr int kSteps = 180;  // every 2 deg
  for (int k = 0; k < kSteps; ++k) {
    Fit f;
    f.psi = -M_PI + 2.0 * M_PI * k / kSteps;
    if (!refine(rs, all, p0, w, false, f)) continue;
    if (!refine(rs, all, p0, w, true, f)) continue;
    std::vector<size_t> in = consistent(rs, p0, f, gate);
    if (in.size() > best_in.size()) {
      best_in = std::move(in);
      best = f;
    }
  }
  if (best_in.size() < 3) return out;
  Fit f = best;
  if (refine(rs, best_in, p0, w, true, f)) {
    std::vector<size_t> in = consistent(rs, p0, f, gate);
    if (in.size() >= best_in.size()) {
      best = f;
      best_in = std::move(in);
    }
  }
  out.psi = std::remainder(best.psi, 2.0 * M_PI);
  out.psi_std = std::sqrt(best.cov(0, 0));
  out.t = best.t;
  out.cov = best.cov;
  out.inliers = static_cast<int>(best_in.size());
  std::set<int> ids;
  for (const size_t i : best_in) ids.insert(rs[i].anchor_id);
  out.anchors = static_cast<int>(ids.size());
  constexpr double kMaxPsiStd = 1.0 * M_PI / 180.0;  // a heading known worse than this is not a heading
  out.ok = out.inliers >= crit.min_ranges && out.anchors >= 3 && out.psi_std < kMaxPsiStd &&
           static_cast<double>(out.inliers) >= crit.min_share * static_cast<double>(rs.size()) - 1e-9;
  return out;
}

}  // namespace liuw
