#include "liuw/core/mode_switch.hpp"

namespace liuw {

ModeSwitch::ModeSwitch(const UwbConfig& uwb, const WheelConfig& wheel, const DegeneracyConfig& degeneracy,
                       const ModeConfig& modes)
    : uwb_(uwb), wheel_(wheel), deg_(degeneracy), cfg_(modes) {
  for (const UwbZone& z : uwb_zones(uwb_)) zones_.push_back({z});
}

bool ModeSwitch::below(const DegeneracyResult& d, double ratio) const {
  const bool clear_p = d.sigma_p_max() / deg_.threshold_p < ratio;
  const bool clear_r = d.sigma_r_max() / deg_.threshold_r < ratio;
  if (deg_.combine == DegeneracyCombine::kAnd) return clear_p || clear_r;
  if (deg_.combine == DegeneracyCombine::kTranslation) return clear_p;
  return clear_p && clear_r;
}

void ModeSwitch::hear(int zone, double t) {
  if (zone < 0 || zone >= static_cast<int>(zones_.size())) return;
  ZoneState& z = zones_[static_cast<size_t>(zone)];
  if (!z.inside && !z.by_ranges && t - z.last_heard > cfg_.zone_silence) z.by_ranges = true;
  z.last_heard = t;
}

bool ModeSwitch::silent(const ZoneState& z, double t) const {
  return t - (z.last_heard > -1e299 ? z.last_heard : t_start_) > cfg_.zone_silence;
}

Mode ModeSwitch::update(const Eigen::Vector3d& p, const DegeneracyResult& d, double t) {
  if (first_) t_start_ = t;
  zone_ = 0;
  for (size_t k = 0; k < zones_.size(); ++k) {
    ZoneState& z = zones_[k];
    const double dist = (p - z.sphere.center).norm();  // eq. (18)
    if (first_) {
      z.inside = dist <= z.sphere.radius;
    } else {
      const bool want_inside = z.inside ? dist <= z.sphere.radius : dist <= z.sphere.radius - cfg_.sphere_margin;
      z.count = (want_inside != z.inside) ? z.count + 1 : 0;
      if (z.count >= cfg_.min_scans) {
        z.inside = want_inside;
        z.count = 0;
      }
    }
    if (z.inside || t - z.last_heard > cfg_.zone_silence) z.by_ranges = false;
    if (zone_ == 0 && ((z.inside && !silent(z, t)) || z.by_ranges)) zone_ = static_cast<int>(k) + 1;
  }
  const bool want_degenerate = degenerate_ ? !clear_of_degeneracy(d) : d.degenerate;  // hysteresis
  if (first_) {
    degenerate_ = want_degenerate;
    first_ = false;
  } else {
    degenerate_count_ = (want_degenerate != degenerate_) ? degenerate_count_ + 1 : 0;
    if (degenerate_count_ >= cfg_.min_scans) {
      degenerate_ = want_degenerate;
      degenerate_count_ = 0;
    }
  }
  // eq. (19)
  if (uwb_.enabled && zone_ > 0)
    mode_ = Mode::kLIU;
  else if (wheel_.enabled && degenerate_)
    mode_ = Mode::kLIW;
  else
    mode_ = Mode::kLIO;
  return mode_;
}

}  // namespace liuw
