#include "liuw/core/mode_switch.hpp"

namespace liuw {

ModeSwitch::ModeSwitch(const UwbConfig& uwb, const WheelConfig& wheel, const DegeneracyConfig& degeneracy,
                       const ModeConfig& modes)
    : uwb_(uwb), wheel_(wheel), deg_(degeneracy), cfg_(modes) {}

bool ModeSwitch::clear_of_degeneracy(const DegeneracyResult& d) const {
  const bool clear_p = d.sigma_p_max() / deg_.threshold_p < cfg_.exit_ratio;
  const bool clear_r = d.sigma_r_max() / deg_.threshold_r < cfg_.exit_ratio;
  if (deg_.combine == DegeneracyCombine::kAnd) return clear_p || clear_r;
  if (deg_.combine == DegeneracyCombine::kTranslation) return clear_p;
  return clear_p && clear_r;
}

Mode ModeSwitch::update(const Eigen::Vector3d& p, const DegeneracyResult& d) {
  const double dist = (p - uwb_.sphere_center).norm();  // eq. (18)
  const bool want_inside = inside_ ? dist <= uwb_.sphere_radius : dist <= uwb_.sphere_radius - cfg_.sphere_margin;
  const bool want_degenerate = degenerate_ ? !clear_of_degeneracy(d) : d.degenerate;  // hysteresis
  if (first_) {
    inside_ = dist <= uwb_.sphere_radius;
    degenerate_ = want_degenerate;
    first_ = false;
  } else {
    inside_count_ = (want_inside != inside_) ? inside_count_ + 1 : 0;
    if (inside_count_ >= cfg_.min_scans) {
      inside_ = want_inside;
      inside_count_ = 0;
    }
    degenerate_count_ = (want_degenerate != degenerate_) ? degenerate_count_ + 1 : 0;
    if (degenerate_count_ >= cfg_.min_scans) {
      degenerate_ = want_degenerate;
      degenerate_count_ = 0;
    }
  }
  // eq. (19)
  if (uwb_.enabled && inside_)
    mode_ = Mode::kLIU;
  else if (wheel_.enabled && degenerate_)
    mode_ = Mode::kLIW;
  else
    mode_ = Mode::kLIO;
  return mode_;
}

}  // namespace liuw
