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

double nlos_probability(const Scenario& sc, double base, double t) {
  double p = sc.noise_free ? 0.0 : base;
  for (const auto& b : sc.faults.uwb_nlos_burst) {
    if (b.window.contains(t)) p = std::max(p, b.prob);
  }
  return p;
}

}  // namespace

UwbData simulate_uwb(const Scenario& sc, const Trajectory& traj, double duration) {
  UwbData out;
  const UwbSpec& u = sc.uwb;
  const std::vector<UwbCluster> clusters = uwb_clusters(u);
  if (!u.enabled || clusters.empty()) return out;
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
  // The cluster whose sphere the tag is in (the first of several), -1 outside all.
  auto cluster_of = [&](const Eigen::Vector3d& p) {
    for (size_t k = 0; k < clusters.size(); ++k) {
      if ((p - clusters[k].center).norm() <= clusters[k].radius) return static_cast<int>(k);
    }
    return -1;
  };
  // Ranges and positions interleaved in time; the position solver uses the latest range of each anchor of the
  // tag's cluster.
  std::map<int, std::pair<double, double>> latest;  // id -> (t, range)
  const double dt_r = 1.0 / u.rate, dt_p = 1.0 / u.position_rate;
  size_t i_r = 0, i_p = 1;
  std::vector<Eigen::Vector3d> guess;  // per cluster
  for (const UwbCluster& c : clusters) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const Anchor& a : c.anchors) g += a.p_G / static_cast<double>(c.anchors.size());
    g.z() -= 1.0;  // the tag is below most roof-mounted anchors: pick that side of a 3-anchor ambiguity
    guess.push_back(g);
  }
  while (true) {
    const double t_r = static_cast<double>(i_r) * dt_r, t_p = static_cast<double>(i_p) * dt_p;
    if (std::min(t_r, t_p) >= duration) break;
    if (t_r <= t_p) {
      const size_t slot = i_r++;
      const double n = gauss(rng), x = unif(rng), y = unif(rng);  // drawn for every slot, answered or not
      const Eigen::Vector3d tag = tag_at(t_r);
      const int k = cluster_of(tag);
      if (k < 0) continue;
      const UwbCluster& c = clusters[static_cast<size_t>(k)];
      const Anchor& a = c.anchors[slot % c.anchors.size()];  // round robin over the cluster's anchors
      const bool silent = std::find(u.silent.begin(), u.silent.end(), a.id) != u.silent.end();
      if (silent || anchor_dropped(sc.faults, a.id, t_r)) continue;
      const double true_range = (tag - a.p_G).norm();
      double r = true_range;
      if (!sc.noise_free) {
        r += a.bias.value_or(u.range_bias) + u.range_std * n;
      } else if (a.bias) {
        r += *a.bias;  // a surveyed property of the anchor, kept without noise (config.yaml states it)
      }
      const bool nlos = x < nlos_probability(sc, c.nlos_prob.value_or(u.nlos_prob), t_r);
      if (nlos) r += u.nlos_min + (u.nlos_max - u.nlos_min) * y;
      out.ranges.push_back({sc.t0 + t_r, a.id, r});
      out.range_truth.push_back({k + 1, true_range, nlos});
      latest[a.id] = {t_r, r};
    } else {
      ++i_p;
      const int k = cluster_of(tag_at(t_p));
      if (k < 0) continue;
      std::vector<Eigen::Vector3d> anchors;
      std::vector<double> ranges;
      for (const Anchor& a : clusters[static_cast<size_t>(k)].anchors) {
        const auto it = latest.find(a.id);
        if (it != latest.end() && t_p - it->second.first <= 1.0) {
          anchors.push_back(a.p_G);
          ranges.push_back(it->second.second);
        }
      }
      Eigen::Vector3d& g = guess[static_cast<size_t>(k)];
      const auto p = trilaterate(anchors, ranges, g);
      if (!p) continue;
      g = *p;
      out.positions.push_back({sc.t0 + t_p, *p});
    }
  }
  return out;
}

}  // namespace liuw::sim
