#include "liuw/core/uwb_reentry.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <random>
#include <set>

namespace liuw {
namespace {

/// Gauss-Newton on the common offset over the ranges `use` with the prior information `L` (dp ~ N(0, L^-1));
/// false when it does not converge. `cov`: the offset's covariance at the solution.
bool solve_offset(const std::vector<ReentryRange>& rs, const std::vector<size_t>& use, const Eigen::Matrix3d& L,
                  double w, Eigen::Vector3d& dp, Eigen::Matrix3d* cov = nullptr) {
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix3d A = L;
    Eigen::Vector3d b = -L * dp;
    for (const size_t i : use) {
      const Eigen::Vector3d d = rs[i].q_G + dp - rs[i].p_G_anchor;
      const double n = d.norm();
      if (n < 1e-6) return false;
      const Eigen::Vector3d J = d / n;
      A += w * J * J.transpose();
      b += w * J * (rs[i].range - n);
    }
    const Eigen::Vector3d step = A.ldlt().solve(b);
    if (!step.allFinite()) return false;
    dp += step;
    if (cov) *cov = A.inverse();
    if (step.norm() < 1e-5) return dp.allFinite();
  }
  return false;
}

double residual(const ReentryRange& r, const Eigen::Vector3d& dp) {
  return r.range - (r.q_G + dp - r.p_G_anchor).norm();
}

/// The ranges consistent with dp.
std::vector<size_t> consistent(const std::vector<ReentryRange>& rs, const Eigen::Vector3d& dp, double gate) {
  std::vector<size_t> in;
  for (size_t i = 0; i < rs.size(); ++i) {
    if (std::abs(residual(rs[i], dp)) <= gate) in.push_back(i);
  }
  return in;
}

/// The triples of ranges from three different anchors that RANSAC tries: all of them up to kAllUpTo ranges (a
/// second at 10 Hz has about 10), else kSampled drawn at random (a fixed seed: runs are repeatable).
std::vector<std::array<size_t, 3>> triples(const std::vector<ReentryRange>& rs) {
  constexpr size_t kAllUpTo = 30, kSampled = 3000;
  const size_t n = rs.size();
  auto distinct = [&](size_t a, size_t b, size_t c) {
    return rs[a].anchor_id != rs[b].anchor_id && rs[a].anchor_id != rs[c].anchor_id &&
           rs[b].anchor_id != rs[c].anchor_id;
  };
  std::vector<std::array<size_t, 3>> out;
  if (n <= kAllUpTo) {
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b)
        for (size_t c = b + 1; c < n; ++c)
          if (distinct(a, b, c)) out.push_back({a, b, c});
    return out;
  }
  std::mt19937 rng(1);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  for (size_t k = 0; k < 20 * kSampled && out.size() < kSampled; ++k) {
    const size_t a = pick(rng), b = pick(rng), c = pick(rng);
    if (distinct(a, b, c)) out.push_back({a, b, c});
  }
  return out;
}

int distinct_anchors(const std::vector<ReentryRange>& rs, const std::vector<size_t>& use) {
  std::set<int> ids;
  for (const size_t i : use) ids.insert(rs[i].anchor_id);
  return static_cast<int>(ids.size());
}

}  // namespace

ReentryResult check_reentry(const std::vector<ReentryRange>& rs, const Eigen::Matrix3d& P_p,
                            const ReentryCriteria& crit) {
  ReentryResult out;
  const double w = 1.0 / (crit.range_std * crit.range_std), gate = crit.gate_sigmas * crit.range_std;
  const Eigen::Matrix3d L = P_p.inverse();
  out.inlier.assign(rs.size(), 0);
  Eigen::Vector3d best_dp = Eigen::Vector3d::Zero();
  std::vector<size_t> best = consistent(rs, best_dp, gate);  // the prediction
  for (const std::array<size_t, 3>& tri : triples(rs)) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    if (!solve_offset(rs, {tri[0], tri[1], tri[2]}, L, w, dp)) continue;
    std::vector<size_t> in = consistent(rs, dp, gate);
    if (in.size() > best.size()) {
      best = std::move(in);
      best_dp = dp;
    }
  }
  if (best.size() < 3) return out;
  // Refined on the consistent set, which is then taken again with the refined offset.
  Eigen::Vector3d dp = best_dp;
  if (solve_offset(rs, best, L, w, dp, &out.cov)) {
    std::vector<size_t> in = consistent(rs, dp, gate);
    if (in.size() >= best.size()) best = std::move(in);
    else dp = best_dp;
  } else {
    dp = best_dp;
  }
  out.offset = dp;
  for (const size_t i : best) out.inlier[i] = 1;
  out.inliers = static_cast<int>(best.size());
  out.anchors = distinct_anchors(rs, best);
  out.ok = out.inliers >= crit.min_ranges && out.anchors >= 3 &&
           static_cast<double>(out.inliers) >= crit.min_share * static_cast<double>(rs.size()) - 1e-9;
  return out;
}

}  // namespace liuw
