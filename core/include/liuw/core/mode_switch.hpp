// Adaptive motion-mode switching, eq. (18)-(19), with hysteresis so that the mode does not chatter:
//   LIU: robot inside a UWB zone (and UWB enabled);
//   LIW: outside every zone and degenerate (and wheel enabled);  LIO: otherwise.
// A zone (uwb_zones.hpp) is a range sphere R_U = {P : |P - P0| <= r_max}: entering it needs |P - P0| <= r_max -
// margin, leaving it |P - P0| > r_max. Beyond the paper, a zone is also entered by its ranges: when they arrive
// after the zone was silent for modes.zone_silence (a robot that drifted may still be estimated outside the sphere
// it is in); that lasts until the estimate is inside the sphere, or the zone is silent that long again. A zone
// that is silent (no range for zone_silence, or none since the start that long ago) is not LIU even while the
// estimate is inside its sphere: a robot whose estimate ran ahead into a sphere it has not reached, or whose UWB
// stopped, keeps the wheel when it is degenerate (LIW), and its ranges, when they come, are checked as a re-entry
// (uwb_reentry.hpp). Entering
// LIW needs the degeneracy flag, leaving it sigma_max < exit_ratio * threshold; each change of a sphere or of the
// degeneracy must hold min_scans scans.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/degeneracy.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/uwb_zones.hpp"

namespace liuw {

class ModeSwitch {
 public:
  ModeSwitch(const UwbConfig& uwb, const WheelConfig& wheel, const DegeneracyConfig& degeneracy,
             const ModeConfig& modes);
  /// Ranges (or tag positions) of zone `zone` (0-based) arrived in the epoch ending at t; call before update.
  void hear(int zone, double t);
  /// The mode for the next epoch, from the robot position at t and the last posterior's degeneracy.
  Mode update(const Eigen::Vector3d& p_G_robot, const DegeneracyResult& degeneracy, double t = 0.0);
  Mode mode() const { return mode_; }
  /// LIW's exit level: sigma_max < exit_ratio * threshold (on the axes `combine` names). Below it the LiDAR pins
  /// the pose clearly, not only just.
  bool clear_of_degeneracy(const DegeneracyResult& degeneracy) const { return below(degeneracy, cfg_.exit_ratio); }
  /// sigma_max < ratio * threshold on the axes `combine` names (wheel.teach_ratio: the wheel scale's teaching level).
  bool below(const DegeneracyResult& degeneracy, double ratio) const;
  /// The degeneracy flag with its hysteresis (LIW's condition, also held inside a zone).
  bool degenerate() const { return degenerate_; }
  /// Inside a zone (by its sphere or by its ranges).
  bool inside_sphere() const { return zone_ > 0; }
  /// The 1-based zone the robot is in (the first when several), 0 outside every zone.
  int zone() const { return zone_; }
  /// Whether zone `zone` (0-based) was entered by its ranges while the estimate is outside its sphere.
  bool entered_by_ranges(int zone) const { return zones_[static_cast<size_t>(zone)].by_ranges; }

 private:
  struct ZoneState;
  /// No range of the zone for modes.zone_silence (counted from the first update while it was never heard).
  bool silent(const ZoneState& z, double t) const;
  struct ZoneState {
    UwbZone sphere;
    bool inside = false;     // the estimate inside the sphere (with hysteresis)
    int count = 0;           // scans the opposite condition has held
    bool by_ranges = false;  // entered by its ranges
    double last_heard = -1e300;
  };
  UwbConfig uwb_;
  WheelConfig wheel_;
  DegeneracyConfig deg_;
  ModeConfig cfg_;
  Mode mode_ = Mode::kLIO;
  std::vector<ZoneState> zones_;
  int zone_ = 0;
  double t_start_ = 0.0;
  bool degenerate_ = false;
  int degenerate_count_ = 0;
  bool first_ = true;
};

}  // namespace liuw
