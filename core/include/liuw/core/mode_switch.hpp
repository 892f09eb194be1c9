// Adaptive motion-mode switching, eq. (18)-(19), with hysteresis so that the mode does not chatter:
//   LIU: robot inside the UWB range sphere R_U = {P : |P - P0| <= r_max} (and UWB enabled);
//   LIW: outside R_U and degenerate (and wheel enabled);  LIO: otherwise.
// Entering R_U needs |P - P0| <= r_max - margin, leaving it |P - P0| > r_max; entering LIW needs the
// degeneracy flag, leaving it sigma_max < exit_ratio * threshold; each change must hold min_scans scans.
#pragma once

#include <Eigen/Core>

#include "liuw/core/config.hpp"
#include "liuw/core/degeneracy.hpp"
#include "liuw/core/mode.hpp"

namespace liuw {

class ModeSwitch {
 public:
  ModeSwitch(const UwbConfig& uwb, const WheelConfig& wheel, const DegeneracyConfig& degeneracy,
             const ModeConfig& modes);
  /// The mode for the next epoch, from the robot position and the last posterior's degeneracy.
  Mode update(const Eigen::Vector3d& p_G_robot, const DegeneracyResult& degeneracy);
  Mode mode() const { return mode_; }
  /// LIW's exit level: sigma_max < exit_ratio * threshold (on the axes `combine` names). Below it the LiDAR pins
  /// the pose clearly, not only just.
  bool clear_of_degeneracy(const DegeneracyResult& degeneracy) const;
  bool inside_sphere() const { return inside_; }

 private:
  UwbConfig uwb_;
  WheelConfig wheel_;
  DegeneracyConfig deg_;
  ModeConfig cfg_;
  Mode mode_ = Mode::kLIO;
  bool inside_ = false, degenerate_ = false;
  int inside_count_ = 0, degenerate_count_ = 0;
  bool first_ = true;
};

}  // namespace liuw
