#include "bench_scene.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace liuw::bench {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Intersection with the plane n^T x + d = 0 if it is nearer than best and inside the face (checked by `inside`).
template <class Inside>
void try_plane(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, const Eigen::Vector3d& n, double d,
               Inside inside, double& best, Hit& hit) {
  const double den = n.dot(dir);
  if (std::abs(den) < 1e-12) return;
  const double t = -(n.dot(o) + d) / den;
  if (t <= 1e-6 || t >= best) return;
  const Eigen::Vector3d p = o + t * dir;
  if (!inside(p)) return;
  best = t;
  hit.p_G = p;
  hit.plane.n = n;
  hit.plane.d = d;
}

}  // namespace

bool raycast(const Tunnel& tn, const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double max_range, Hit& hit) {
  double best = max_range;
  const double w = tn.half_width, h = tn.height, L = tn.length;
  auto in_xy = [&](const Eigen::Vector3d& p) { return p.x() >= 0.0 && p.x() <= L && std::abs(p.y()) <= w; };
  auto in_xz = [&](const Eigen::Vector3d& p) { return p.x() >= 0.0 && p.x() <= L && p.z() >= 0.0 && p.z() <= h; };
  auto in_yz = [&](const Eigen::Vector3d& p) { return std::abs(p.y()) <= w && p.z() >= 0.0 && p.z() <= h; };
  try_plane(o, dir, Eigen::Vector3d::UnitZ(), 0.0, in_xy, best, hit);  // floor z = 0
  try_plane(o, dir, Eigen::Vector3d::UnitZ(), -h, in_xy, best, hit);   // roof z = h
  try_plane(o, dir, Eigen::Vector3d::UnitY(), -w, in_xz, best, hit);   // wall y = w
  try_plane(o, dir, Eigen::Vector3d::UnitY(), w, in_xz, best, hit);    // wall y = -w
  try_plane(o, dir, Eigen::Vector3d::UnitX(), 0.0, in_yz, best, hit);  // end wall x = 0
  try_plane(o, dir, Eigen::Vector3d::UnitX(), -L, in_yz, best, hit);   // end wall x = L
  // Rib plates at x = k * rib_spacing, |y| in [w - rib_depth, w]; only those the ray can reach are tested.
  if (std::abs(dir.x()) > 1e-9) {
    const double x_far = o.x() + dir.x() * best;
    const int k0 = static_cast<int>(std::ceil(std::min(o.x(), x_far) / tn.rib_spacing));
    const int k1 = static_cast<int>(std::floor(std::max(o.x(), x_far) / tn.rib_spacing));
    auto on_rib = [&](const Eigen::Vector3d& p) {
      return std::abs(p.y()) >= w - tn.rib_depth && std::abs(p.y()) <= w && p.z() >= 0.0 && p.z() <= h;
    };
    for (int k = std::max(k0, 1); k <= k1; ++k)
      try_plane(o, dir, Eigen::Vector3d::UnitX(), -k * tn.rib_spacing, on_rib, best, hit);
  }
  return best < max_range;
}

std::vector<Eigen::Vector3f> surface_points(const Tunnel& tn, double s, std::mt19937& rng) {
  std::uniform_real_distribution<double> jit(-0.25 * s, 0.25 * s);
  std::vector<Eigen::Vector3f> pts;
  const double w = tn.half_width, h = tn.height;
  auto add = [&](double x, double y, double z) { pts.emplace_back(Eigen::Vector3d(x, y, z).cast<float>()); };
  for (double x = 0.5 * s; x < tn.length; x += s) {
    for (double y = -w + 0.5 * s; y < w; y += s) {
      add(x + jit(rng), y + jit(rng), 0.0);
      add(x + jit(rng), y + jit(rng), h);
    }
    for (double z = 0.5 * s; z < h; z += s) {
      add(x + jit(rng), -w, z + jit(rng));
      add(x + jit(rng), w, z + jit(rng));
    }
  }
  for (double xr = tn.rib_spacing; xr < tn.length; xr += tn.rib_spacing)
    for (double d = 0.5 * s; d < tn.rib_depth; d += s)
      for (double z = 0.5 * s; z < h; z += s) {
        add(xr, w - d, z + jit(rng));
        add(xr, -w + d, z + jit(rng));
      }
  return pts;
}

LidarScan rs32_scan(const Tunnel& tn, const Eigen::Isometry3d& T_G_L, double noise_std, std::mt19937& rng,
                    std::vector<Hit>* hits, double scan_period) {
  constexpr int kRings = 32, kAzimuths = 900;
  std::normal_distribution<double> noise(0.0, noise_std);
  LidarScan scan;
  scan.t_start = 100.0;
  scan.t_end = scan.t_start + scan_period;
  scan.points.reserve(kRings * kAzimuths);
  if (hits) hits->clear();
  const Eigen::Vector3d o = T_G_L.translation();
  for (int a = 0; a < kAzimuths; ++a) {
    const double az = 2.0 * kPi * a / kAzimuths;
    const float dt = static_cast<float>(scan_period * a / kAzimuths);
    for (int r = 0; r < kRings; ++r) {
      const double el = (-25.0 + 40.0 * r / (kRings - 1)) * kPi / 180.0;
      const Eigen::Vector3d d_L(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Eigen::Vector3d d_G = T_G_L.linear() * d_L;
      Hit hit;
      if (!raycast(tn, o, d_G, 200.0, hit)) continue;
      const double range = (hit.p_G - o).norm() + noise(rng);
      LidarPoint pt;
      pt.p_L = (d_L * range).cast<float>();
      pt.dt = dt;
      pt.ring = static_cast<uint16_t>(r);
      pt.intensity = 10.0f;
      scan.points.push_back(pt);
      if (hits) hits->push_back(hit);
    }
  }
  return scan;
}

std::vector<size_t> random_subset(size_t total, size_t n, std::mt19937& rng) {
  std::vector<size_t> idx(total);
  std::iota(idx.begin(), idx.end(), size_t{0});
  std::shuffle(idx.begin(), idx.end(), rng);
  idx.resize(std::min(n, total));
  std::sort(idx.begin(), idx.end());
  return idx;
}

}  // namespace liuw::bench
