#include "liuw/sim/uwb_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "liuw/sim/random.hpp"

namespace liuw::sim {

std::optional<Eigen::Vector3d> trilaterate(const std::vector<Eigen::Vector3d>& anchors,
                                           const std::vector<double>& ranges, const Eigen::Vector3d& guess) {
  if (anchors.size() < 3 || anchors.size() != ranges.size()) return std::nullopt;
  Eigen::Vector3d p = guess;
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < anchors.size(); ++i) {
      const Eigen::Vector3d diff = p - anchors[i];
      const double d = diff.norm();
      if (d < 1e-6) return std::nullopt;
      const Eigen::Vector3d J = diff / d;  // d(range)/dp
      H += J * J.transpose();
      b += J * (ranges[i] - d);
    }
    const Eigen::Vector3d dp = H.ldlt().solve(b);
    if (!dp.allFinite()) return std::nullopt;
    p += dp;
    if (dp.norm() < 1e-6) return p;
  }
  return std::nullopt;
}

namespace {

bool anchor_dropped(const FaultSpec& f, int id, double t) {
  for (const auto& d : f.uwb_dropout) {
    if (d.window.contains(t) && (d.anchor < 0 || d.anchor == id)) return true;
  }
  return false;
}

double nlos_probability(const Scenario& sc, double t) {
  double p = sc.noise_free ? 0.0 : sc.uwb.nlos_prob;
  for (const auto& b : sc.faults.uwb_nlos_burst) {
    if (b.window.contains(t)) p = std::max(p, b.prob);
  }
  return p;
}

}  // namespace

UwbData simulate_uwb(const Scenario& sc, const Trajectory& traj, double duration) {
  UwbData out;
  const UwbSpec& u = sc.uwb;
  if (!u.enabled || u.anchors.empty()) return out;
  if (!(u.rate > 0.0) || !(u.position_rate > 0.0)) {
    throw ScenarioError("scenario " + sc.name + ": uwb.rate and uwb.position_rate must be > 0");
  }
  Rng rng(derive_seed(sc.seed, Stream::kUwb));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  const Eigen::Vector3d p_I_U = u.extrinsic.p_I_X;
  auto tag_at = [&](double t) {
    const TrueState s = traj.state(t);
    return Eigen::Vector3d(s.p_G_I + s.R_G_I * p_I_U);
  };
  auto inside = [&](const Eigen::Vector3d& p) { return (p - u.sphere_center).norm() <= u.sphere_radius; };
  // Ranges and positions interleaved in time; the position solver uses the latest range of each anchor.
  std::map<int, std::pair<double, double>> latest;  // id -> (t, range)
  const double dt_r = 1.0 / u.rate, dt_p = 1.0 / u.position_rate;
  size_t i_r = 0, i_p = 1;
  Eigen::Vector3d guess = Eigen::Vector3d::Zero();
  for (const Anchor& a : u.anchors) guess += a.p_G / static_cast<double>(u.anchors.size());
  guess.z() -= 1.0;  // the tag is below most roof-mounted anchors: pick that side of a 3-anchor ambiguity
  while (true) {
    const double t_r = static_cast<double>(i_r) * dt_r, t_p = static_cast<double>(i_p) * dt_p;
    if (std::min(t_r, t_p) >= duration) break;
    if (t_r <= t_p) {
      const Anchor& a = u.anchors[i_r % u.anchors.size()];
      ++i_r;
      const double n = gauss(rng), x = unif(rng), y = unif(rng);
      const Eigen::Vector3d tag = tag_at(t_r);
      const bool silent = std::find(u.silent.begin(), u.silent.end(), a.id) != u.silent.end();
      if (silent || !inside(tag) || anchor_dropped(sc.faults, a.id, t_r)) continue;
      double r = (tag - a.p_G).norm();
      if (!sc.noise_free) r += u.range_bias + u.range_std * n;
      if (x < nlos_probability(sc, t_r)) r += u.nlos_min + (u.nlos_max - u.nlos_min) * y;
      out.ranges.push_back({sc.t0 + t_r, a.id, r});
      latest[a.id] = {t_r, r};
    } else {
      ++i_p;
      if (!inside(tag_at(t_p))) continue;
      std::vector<Eigen::Vector3d> anchors;
      std::vector<double> ranges;
      for (const Anchor& a : u.anchors) {
        const auto it = latest.find(a.id);
        if (it != latest.end() && t_p - it->second.first <= 1.0) {
          anchors.push_back(a.p_G);
          ranges.push_back(it->second.second);
        }
      }
      const auto p = trilaterate(anchors, ranges, guess);
      if (!p) continue;
      guess = *p;
      out.positions.push_back({sc.t0 + t_p, *p});
    }
  }
  return out;
}

}  // namespace liuw::sim
