#include "liuw/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace liuw::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-12;
constexpr double kDeg = M_PI / 180.0;
// Reflectivities (Lambertian, 905 nm): coal and rock 6-8 %, steel sets, painted cabinets and props brighter.
constexpr float kWall = 0.07f, kFloor = 0.06f, kRoof = 0.08f, kSteel = 0.35f, kCabinet = 0.55f, kProp = 0.40f,
                kPipe = 0.30f;
// The optional pipe along the right wall of a straight (axis-invariant): centre (l, zr) and radius.
constexpr double kPipeRadius = 0.15, kPipeInset = 0.30, kPipeHeight = 2.2;

Eigen::Vector2d left_of(const Eigen::Vector2d& t) { return {-t.y(), t.x()}; }
Eigen::Vector2d rotate(const Eigen::Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// Smaller and larger roots of A t^2 + B t + C = 0; false if none.
bool roots(double A, double B, double C, double& t1, double& t2) {
  if (A < kEps) return false;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  t1 = (-B - sq) / (2.0 * A);
  t2 = (-B + sq) / (2.0 * A);
  return true;
}

// Slab test of a ray (o + t d, local coordinates) against an axis-aligned box: entry and exit parameters and the
// axes they happen on.
bool slab(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
          double& t_near, double& t_far, int& ax_near, int& ax_far) {
  t_near = -kInf, t_far = kInf, ax_near = ax_far = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < kEps) {
      if (o[i] < lo[i] || o[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - o[i]) / d[i], tb = (hi[i] - o[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t_near) t_near = ta, ax_near = i;
    if (tb < t_far) t_far = tb, ax_far = i;
  }
  return t_near <= t_far;
}

}  // namespace

World::World(const TunnelSpec& tunnel, uint64_t seed)
    : width_(tunnel.width), height_(tunnel.height), back_wall_(tunnel.back_wall), end_wall_(tunnel.end_wall) {
  if (!(width_ > 0.5) || !(height_ > 0.5)) throw ScenarioError("tunnel: width and height must be > 0.5 m");
  build_segments(tunnel);
  build_structure(tunnel, seed);
}

void World::build_segments(const TunnelSpec& tunnel) {
  Eigen::Vector2d p = tunnel.start.head<2>();
  Eigen::Vector2d dir(std::cos(tunnel.heading_deg * kDeg), std::sin(tunnel.heading_deg * kDeg));
  double z = tunnel.start.z(), s = 0.0;
  for (size_t i = 0; i < tunnel.segments.size(); ++i) {
    const SegmentSpec& spec = tunnel.segments[i];
    spec_to_segment_.push_back(static_cast<int>(segments_.size()));
    const std::string where = "tunnel.segments[" + std::to_string(i) + "]";
    if (spec.type == "straight") {
      if (!(spec.length > 0.0)) throw ScenarioError(where + ".length must be > 0");
      Segment seg;
      seg.s0 = s, seg.s1 = s + spec.length, seg.p0 = p, seg.p1 = p + spec.length * dir, seg.t0 = seg.t1 = dir;
      seg.z0 = z, seg.grade = spec.grade, seg.pipe = spec.pipe;
      segments_.push_back(seg);
      p = seg.p1, z += spec.grade * spec.length, s = seg.s1;
    } else if (spec.type == "arc") {
      if (!(spec.radius > 0.5 * width_ + 0.2)) throw ScenarioError(where + ".radius must exceed width / 2");
      if (spec.angle_deg == 0.0) throw ScenarioError(where + ".angle_deg must not be 0");
      // Arcs are split into pieces of at most 90 degrees so that each piece is a convex wedge.
      const int pieces = static_cast<int>(std::ceil(std::abs(spec.angle_deg) / 90.0));
      const double sign = spec.angle_deg > 0.0 ? 1.0 : -1.0;
      const double piece = std::abs(spec.angle_deg) * kDeg / pieces;
      for (int j = 0; j < pieces; ++j) {
        Segment seg;
        seg.arc = true, seg.radius = spec.radius, seg.z0 = z;
        seg.centre = p + sign * spec.radius * left_of(dir);
        seg.s0 = s, seg.s1 = s + spec.radius * piece, seg.p0 = p, seg.t0 = dir;
        seg.p1 = seg.centre + rotate(p - seg.centre, sign * piece);
        seg.t1 = rotate(dir, sign * piece);
        segments_.push_back(seg);
        p = seg.p1, dir = seg.t1, s = seg.s1;
      }
    } else {
      throw ScenarioError(where + ".type must be straight or arc, not '" + spec.type + "'");
    }
  }
  if (segments_.empty()) throw ScenarioError("tunnel.segments is empty");
  bins_.resize(segments_.size());
}

void World::build_structure(const TunnelSpec& tunnel, uint64_t seed) {
  const double w2 = 0.5 * width_, H = height_;
  double s_min = kInf, s_max = -kInf;
  for (size_t zi = 0; zi < tunnel.structure.size(); ++zi) {
    const StructureZone& z = tunnel.structure[zi];
    const int k = (z.segment >= 0 && static_cast<size_t>(z.segment) < spec_to_segment_.size())
                      ? spec_to_segment_[static_cast<size_t>(z.segment)]
                      : -1;
    const std::string where = "tunnel.structure[" + std::to_string(zi) + "]";
    if (k < 0 || segments_[static_cast<size_t>(k)].arc) throw ScenarioError(where + ".segment must name a straight");
    const Segment& seg = segments_[static_cast<size_t>(k)];
    const double len = seg.s1 - seg.s0;
    const double a0 = std::max(0.0, z.s_begin), a1 = std::min(len, z.s_end);
    if (!(a1 > a0)) throw ScenarioError(where + ": s_begin/s_end outside the segment");
    Bins& b = bins_[static_cast<size_t>(k)];
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + zi + 17);
    std::uniform_real_distribution<double> jitter(-0.15, 0.15);
    auto box = [&](double alo, double ahi, double llo, double lhi, double zlo, double zhi, float refl) {
      b.boxes.push_back({{alo, llo, zlo}, {ahi, lhi, zhi}, refl, false});
    };
    // Steel roof-support sets: two legs against the walls and a roof beam.
    if (z.arch_spacing > 0.0) {
      for (double a = a0 + 0.5; a <= a1; a += z.arch_spacing) {
        box(a - 0.06, a + 0.06, w2 - 0.14, w2, 0.0, H, kSteel);
        box(a - 0.06, a + 0.06, -w2, -w2 + 0.14, 0.0, H, kSteel);
        box(a - 0.06, a + 0.06, -w2, w2, H - 0.16, H, kSteel);
      }
    }
    // Cabinets against alternating walls.
    if (z.cabinet_spacing > 0.0) {
      int side = 1;
      for (double a = a0 + 2.5; a + 1.2 <= a1; a += z.cabinet_spacing, side = -side) {
        const double aa = a + jitter(rng), depth = 0.6 + jitter(rng), h = 1.6 + jitter(rng);
        if (side > 0) box(aa, aa + 1.2, w2 - depth, w2, 0.0, h, kCabinet);
        else box(aa, aa + 1.2, -w2, -w2 + depth, 0.0, h, kCabinet);
      }
    }
    // Hydraulic props: vertical cylinders near alternating walls.
    if (z.prop_spacing > 0.0) {
      int side = -1;
      for (double a = a0 + 4.0; a <= a1; a += z.prop_spacing, side = -side) {
        b.cylinders.push_back({{a + jitter(rng), side * (w2 - 0.6)}, 0.09, H, kProp});
      }
    }
    // Niches in alternating walls and cross-cut openings in the left wall (cavities behind the wall).
    if (z.niche_spacing > 0.0) {
      int side = 1;
      for (double a = a0 + 6.0; a + 2.0 <= a1; a += z.niche_spacing, side = -side) {
        if (side > 0) b.cavities.push_back({{a, w2 - 1e-6, 0.0}, {a + 2.0, w2 + 1.2, 2.2}, kWall, true});
        else b.cavities.push_back({{a, -w2 - 1.2, 0.0}, {a + 2.0, -w2 + 1e-6, 2.2}, kWall, true});
      }
    }
    for (double c : z.crosscuts) {
      b.cavities.push_back({{c - 2.0, w2 - 1e-6, 0.0}, {c + 2.0, w2 + 10.0, H}, kWall, true});
    }
    s_min = std::min(s_min, seg.s0 + a0);
    s_max = std::max(s_max, seg.s0 + a1);
  }
  if (s_max > s_min) structure_extent_ = {s_min, s_max};
  // Bins along a: each object is listed in every bin it overlaps.
  for (size_t k = 0; k < segments_.size(); ++k) {
    Bins& b = bins_[k];
    const double len = segments_[k].s1 - segments_[k].s0;
    const size_t n = static_cast<size_t>(std::ceil(len / bin_size_)) + 1;
    b.box_bins.assign(n, {});
    b.cyl_bins.assign(n, {});
    auto bin_of = [&](double a) { return std::min(n - 1, static_cast<size_t>(std::max(0.0, a / bin_size_))); };
    for (uint32_t i = 0; i < b.boxes.size(); ++i) {
      for (size_t j = bin_of(b.boxes[i].lo.x()); j <= bin_of(b.boxes[i].hi.x()); ++j) b.box_bins[j].push_back(i);
    }
    for (uint32_t i = 0; i < b.cylinders.size(); ++i) {
      const auto& c = b.cylinders[i];
      for (size_t j = bin_of(c.c.x() - c.r); j <= bin_of(c.c.x() + c.r); ++j) b.cyl_bins[j].push_back(i);
    }
  }
}

int World::segment_of(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d xy = p.head<2>();
  for (size_t k = 0; k < segments_.size(); ++k) {
    const Segment& s = segments_[k];
    if ((xy - s.p0).dot(s.t0) < -1e-9 || (xy - s.p1).dot(s.t1) > 1e-9) continue;
    const double off = s.arc ? (xy - s.centre).norm() - s.radius : (xy - s.p0).dot(left_of(s.t0));
    if (std::abs(off) <= 0.5 * width_ + 0.5) return static_cast<int>(k);
  }
  return -1;
}

Eigen::Vector3d World::centreline(double s) const {
  size_t k = 0;
  while (k + 1 < segments_.size() && s > segments_[k].s1) ++k;
  const Segment& g = segments_[k];
  const double ds = s - g.s0;
  if (!g.arc) {
    const Eigen::Vector2d xy = g.p0 + ds * g.t0;
    return {xy.x(), xy.y(), g.z0 + g.grade * ds};
  }
  const double sign = left_of(g.t0).dot(g.centre - g.p0) > 0.0 ? 1.0 : -1.0;
  const Eigen::Vector2d xy = g.centre + rotate(g.p0 - g.centre, sign * ds / g.radius);
  return {xy.x(), xy.y(), g.z0};
}

bool World::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int segment, RayHit& hit) const {
  if (segment < 0) return false;
  int k = segment;
  double t_in = 0.0;
  const Eigen::Vector2d dxy = d.head<2>();
  for (size_t guard = 0; guard < 2 * segments_.size() + 2; ++guard) {
    const Segment& s = segments_[static_cast<size_t>(k)];
    // Leaving the segment through its end cap (moving along t1) or its start cap (moving against t0).
    double t_end = kInf, t_start = kInf;
    const double de = dxy.dot(s.t1), ds = dxy.dot(s.t0);
    if (de > kEps) t_end = std::max(t_in, (s.p1 - o.head<2>()).dot(s.t1) / de);
    if (ds < -kEps) t_start = std::max(t_in, (s.p0 - o.head<2>()).dot(s.t0) / ds);
    const double t_out = std::min(t_end, t_start);
    const double t_lim = std::min(t_out, t_max);
    const bool found = s.arc ? cast_arc(k, o, d, t_in, t_lim, hit) : cast_straight(k, o, d, t_in, t_lim, hit);
    if (found) return hit.t <= t_max;
    if (t_out >= t_max) return false;
    const bool forward = t_end <= t_start;
    const bool last = static_cast<size_t>(k) + 1 == segments_.size();
    if ((forward && last) || (!forward && k == 0)) {
      if (!(forward ? end_wall_ : back_wall_)) return false;
      const Eigen::Vector2d n = forward ? Eigen::Vector2d(-s.t1) : s.t0;
      hit.t = t_out, hit.normal = Eigen::Vector3d(n.x(), n.y(), 0.0), hit.reflectivity = kWall;
      hit.kind = SurfaceKind::kEndWall, hit.segment = k;
      return true;
    }
    k += forward ? 1 : -1;
    t_in = t_out;
  }
  return false;
}

bool World::cast_straight(int k, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_in, double t_out,
                          RayHit& hit) const {
  const Segment& s = segments_[static_cast<size_t>(k)];
  const Eigen::Vector2d n0 = left_of(s.t0);
  const double g = s.grade, w2 = 0.5 * width_;
  // Local affine coordinates (a along, l left, zr above the floor); t is preserved.
  const Eigen::Vector2d oxy = o.head<2>() - s.p0;
  const double ao = oxy.dot(s.t0), ad = d.head<2>().dot(s.t0);
  const Eigen::Vector3d lo(ao, oxy.dot(n0), o.z() - s.z0 - g * ao);
  const Eigen::Vector3d ld(ad, d.head<2>().dot(n0), d.z() - g * ad);
  // Local normal -> world normal: the rows of the local map A (a = t0.xy, l = n0.xy, zr = z - g a).
  auto to_world = [&](const Eigen::Vector3d& nl) {
    const Eigen::Vector3d w(nl.x() * s.t0.x() + nl.y() * n0.x() - nl.z() * g * s.t0.x(),
                            nl.x() * s.t0.y() + nl.y() * n0.y() - nl.z() * g * s.t0.y(), nl.z());
    return w.normalized();
  };
  // 1) The roadway prism: walls l = +-w2, floor zr = 0, roof zr = H.
  double t_surf = kInf;
  Eigen::Vector3d n_surf = Eigen::Vector3d::Zero();
  float refl = kWall;
  int wall_side = 0;
  auto consider = [&](double t, const Eigen::Vector3d& nl, float r, int side) {
    if (t < t_surf) t_surf = t, n_surf = nl, refl = r, wall_side = side;
  };
  if (ld.y() > kEps) consider((w2 - lo.y()) / ld.y(), {0, -1, 0}, kWall, 1);
  if (ld.y() < -kEps) consider((-w2 - lo.y()) / ld.y(), {0, 1, 0}, kWall, -1);
  if (ld.z() < -kEps) consider(-lo.z() / ld.z(), {0, 0, 1}, kFloor, 0);
  if (ld.z() > kEps) consider((height_ - lo.z()) / ld.z(), {0, 0, -1}, kRoof, 0);
  t_surf = std::max(t_surf, t_in);
  SurfaceKind kind = SurfaceKind::kPlain;
  if (s.pipe) {  // a cylinder along a: circle in the (l, zr) plane
    const double cl = -w2 + kPipeInset, cz = kPipeHeight;
    const double py = lo.y() - cl, pz = lo.z() - cz;
    double t1, t2;
    if (roots(ld.y() * ld.y() + ld.z() * ld.z(), 2.0 * (py * ld.y() + pz * ld.z()),
              py * py + pz * pz - kPipeRadius * kPipeRadius, t1, t2) &&
        t1 >= t_in && t1 < t_surf) {
      t_surf = t1, refl = kPipe, wall_side = 0;
      n_surf = Eigen::Vector3d(0.0, py + t1 * ld.y(), pz + t1 * ld.z()) / kPipeRadius;
    }
  }
  const Bins& b = bins_[static_cast<size_t>(k)];
  // 2) A wall hit inside a niche or cross-cut opening continues into that cavity to its far face.
  if (wall_side != 0 && t_surf <= t_out && !b.cavities.empty()) {
    const Eigen::Vector3d ph = lo + t_surf * ld;
    for (const Box& c : b.cavities) {
      const bool side_ok = wall_side > 0 ? c.lo.y() > 0.0 : c.hi.y() < 0.0;
      if (!side_ok || ph.x() < c.lo.x() || ph.x() > c.hi.x() || ph.z() < c.lo.z() || ph.z() > c.hi.z()) continue;
      double tn, tf;
      int an, af;
      if (!slab(c.lo, c.hi, lo, ld, tn, tf, an, af)) continue;
      Eigen::Vector3d nl = Eigen::Vector3d::Zero();
      nl[af] = ld[af] > 0.0 ? -1.0 : 1.0;
      t_surf = tf, n_surf = nl, refl = c.reflectivity, kind = SurfaceKind::kStructure;
      break;
    }
  }
  // 3) Structure objects in the bins the ray passes, nearest first.
  double t_obj = std::min(t_surf, t_out);
  Eigen::Vector3d n_obj = Eigen::Vector3d::Zero();
  float refl_obj = 0.0f;
  bool obj = false;
  if (!b.boxes.empty() || !b.cylinders.empty()) {
    const long nb = static_cast<long>(b.box_bins.size());
    auto bin_of = [&](double a) { return std::clamp(static_cast<long>(std::floor(a / bin_size_)), 0L, nb - 1); };
    const long step = ad >= 0.0 ? 1 : -1;
    const long j_end = bin_of(lo.x() + t_obj * ld.x());
    for (long j = bin_of(lo.x() + t_in * ld.x());; j += step) {
      for (uint32_t i : b.box_bins[static_cast<size_t>(j)]) {
        const Box& bx = b.boxes[i];
        double tn, tf;
        int an, af;
        if (!slab(bx.lo, bx.hi, lo, ld, tn, tf, an, af) || tn < t_in || tn >= t_obj) continue;
        Eigen::Vector3d nl = Eigen::Vector3d::Zero();
        nl[an] = ld[an] > 0.0 ? -1.0 : 1.0;
        t_obj = tn, n_obj = nl, refl_obj = bx.reflectivity, obj = true;
      }
      for (uint32_t i : b.cyl_bins[static_cast<size_t>(j)]) {
        const Cylinder& c = b.cylinders[i];
        const double pa = lo.x() - c.c.x(), pl = lo.y() - c.c.y();
        double t1, t2;
        if (!roots(ld.x() * ld.x() + ld.y() * ld.y(), 2.0 * (pa * ld.x() + pl * ld.y()),
                   pa * pa + pl * pl - c.r * c.r, t1, t2) ||
            t1 < t_in || t1 >= t_obj) {
          continue;
        }
        const double zr = lo.z() + t1 * ld.z();
        if (zr < 0.0 || zr > c.top) continue;
        t_obj = t1, n_obj = Eigen::Vector3d(pa + t1 * ld.x(), pl + t1 * ld.y(), 0.0) / c.r, refl_obj = c.reflectivity;
        obj = true;
      }
      if (j == j_end) break;
      const double a_leave = (step > 0 ? j + 1 : j) * bin_size_;
      if (std::abs(ad) > kEps && (a_leave - lo.x()) / ad >= t_obj) break;
    }
  }
  if (obj) {
    hit.t = t_obj, hit.normal = to_world(n_obj), hit.reflectivity = refl_obj, hit.kind = SurfaceKind::kStructure;
    hit.segment = k;
    return true;
  }
  if (t_surf > t_out) return false;
  hit.t = t_surf, hit.normal = to_world(n_surf), hit.reflectivity = refl, hit.kind = kind, hit.segment = k;
  return true;
}

bool World::cast_arc(int k, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_in, double t_out,
                     RayHit& hit) const {
  const Segment& s = segments_[static_cast<size_t>(k)];
  const Eigen::Vector2d q = o.head<2>() - s.centre, dq = d.head<2>();
  const double A = dq.squaredNorm(), B = 2.0 * q.dot(dq), w2 = 0.5 * width_;
  double t_hit = kInf;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  float refl = kWall;
  double t1, t2;
  if (roots(A, B, q.squaredNorm() - (s.radius + w2) * (s.radius + w2), t1, t2) && t2 >= t_in) {
    const Eigen::Vector2d r = (q + t2 * dq).normalized();
    t_hit = t2, n = Eigen::Vector3d(-r.x(), -r.y(), 0.0);  // outer wall, seen from inside
  }
  if (roots(A, B, q.squaredNorm() - (s.radius - w2) * (s.radius - w2), t1, t2) && t1 >= t_in && t1 < t_hit) {
    const Eigen::Vector2d r = (q + t1 * dq).normalized();
    t_hit = t1, n = Eigen::Vector3d(r.x(), r.y(), 0.0);  // inner wall, seen from outside
  }
  if (d.z() < -kEps) {
    const double t = (s.z0 - o.z()) / d.z();
    if (t >= t_in && t < t_hit) t_hit = t, n = Eigen::Vector3d::UnitZ(), refl = kFloor;
  }
  if (d.z() > kEps) {
    const double t = (s.z0 + height_ - o.z()) / d.z();
    if (t >= t_in && t < t_hit) t_hit = t, n = -Eigen::Vector3d::UnitZ(), refl = kRoof;
  }
  if (t_hit > t_out) return false;
  hit.t = t_hit, hit.normal = n, hit.reflectivity = refl, hit.kind = SurfaceKind::kBend, hit.segment = k;
  return true;
}

}  // namespace liuw::sim
