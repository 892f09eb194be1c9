// The tunnel world and its analytic ray caster. The roadway is a rectangular cross-section (width x height)
// extruded along a centreline of straights (optionally graded) and level horizontal arcs, closed by a back wall and
// an end wall. Straights carry structure (steel sets, cabinets, props, niches, cross-cuts) as boxes and cylinders
// in the segment's local frame (a along the axis, l to the left, zr above the floor), binned along a so that a ray
// only tests the objects it passes. Every surface has a reflectivity for the LiDAR's radiometric model.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "liuw/sim/scenario.hpp"

namespace liuw::sim {

/// What a ray hit: axis-invariant roadway surfaces, the walls/floor/roof of a bend, the back/end wall, structure.
enum class SurfaceKind : uint8_t { kPlain = 0, kBend = 1, kEndWall = 2, kStructure = 3 };

struct RayHit {
  double t = 0.0;                                   ///< distance along the unit ray [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit normal facing the ray origin
  float reflectivity = 0.0f;
  SurfaceKind kind = SurfaceKind::kPlain;
  int segment = 0;
};

/// One centreline piece in G.
struct Segment {
  bool arc = false;
  double s0 = 0.0, s1 = 0.0;     ///< centreline arc length at its ends [m]
  Eigen::Vector2d p0, p1;        ///< centreline ends (xy)
  Eigen::Vector2d t0, t1;        ///< unit tangents at the ends (the end caps' normals)
  double z0 = 0.0;               ///< floor height at s0
  double grade = 0.0;            ///< straight: floor dz/da
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< arc: centre of curvature
  double radius = 0.0;           ///< arc: centreline radius
  bool pipe = false;
};

class World {
 public:
  World(const TunnelSpec& tunnel, uint64_t seed);

  /// Index of the segment containing p (by its end caps), -1 if outside the tunnel's length.
  int segment_of(const Eigen::Vector3d& p) const;
  /// First surface along o + t d (d unit) with t in (0, t_max]; false if none. `segment` = segment_of(o).
  bool cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int segment, RayHit& hit) const;

  const std::vector<Segment>& segments() const { return segments_; }
  /// Centreline point (floor level) at arc length s.
  Eigen::Vector3d centreline(double s) const;
  double width() const { return width_; }
  double height() const { return height_; }
  /// Arc-length range [s_begin, s_end] that holds structure objects; (0, 0) if none.
  std::pair<double, double> structure_extent() const { return structure_extent_; }

 private:
  struct Box {
    Eigen::Vector3d lo, hi;  // local (a, l, zr)
    float reflectivity;
    bool cavity;             // niche / cross-cut: the ray is inside it after crossing the wall
  };
  struct Cylinder {          // vertical, local (a, l) centre, zr in [0, top]
    Eigen::Vector2d c;
    double r, top;
    float reflectivity;
  };
  struct Bins {              // structure of one straight, binned along a
    std::vector<Box> boxes;
    std::vector<Cylinder> cylinders;
    std::vector<Box> cavities;
    std::vector<std::vector<uint32_t>> box_bins, cyl_bins;
  };
  void build_segments(const TunnelSpec& tunnel);
  void build_structure(const TunnelSpec& tunnel, uint64_t seed);
  bool cast_straight(int k, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_in, double t_out,
                     RayHit& hit) const;
  bool cast_arc(int k, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_in, double t_out,
                RayHit& hit) const;

  std::vector<Segment> segments_;
  std::vector<Bins> bins_;   // one per segment (empty for arcs)
  std::vector<int> spec_to_segment_;  // tunnel.segments[i] -> first index in segments_
  double width_ = 4.5, height_ = 3.2, bin_size_ = 1.0;
  bool back_wall_ = true, end_wall_ = true;
  std::pair<double, double> structure_extent_{0.0, 0.0};
};

}  // namespace liuw::sim
