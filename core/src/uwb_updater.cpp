#include "liuw/core/uwb_updater.hpp"

#include <algorithm>
#include <cmath>

namespace liuw {
UwbUpdater::UwbUpdater(const UwbConfig& config, bool estimate_lever_arm)
    : cfg_(config), estimate_lever_arm_(estimate_lever_arm) {
  zones_ = uwb_zones(config);
  const std::vector<int> of = anchor_zones(config, zones_);
  for (size_t i = 0; i < config.anchors.size(); ++i) {
    const Anchor& a = config.anchors[i];
    anchors_[a.id] = {a.p_G, a.bias, of[i]};
  }
}

bool UwbUpdater::add(const UwbRange& r, double last_epoch) {
  return std::isfinite(r.range) && r.range > 0.0 && std::isfinite(r.t) && r.t > last_epoch - cfg_.max_age &&
         ranges_.insert(r);
}

bool UwbUpdater::add(const UwbPosition& p, double last_epoch) {
  return p.p_G_U.allFinite() && std::isfinite(p.t) && p.t > last_epoch - cfg_.max_age && positions_.insert(p);
}

size_t UwbUpdater::drop_before(double t) { return ranges_.prune_before(t) + positions_.prune_before(t); }

size_t UwbUpdater::collect(double t_prev, double t_k, const ImuTrajectory& traj, Mode mode,
                           std::vector<MeasurementModel*>& models) {
  range_model_.reset();
  position_model_.reset();
  heard_.clear();
  if (!cfg_.enabled) return 0;
  note_heard(t_prev, t_k);
  if (mode != Mode::kLIU) return 0;
  const bool want_ranges = cfg_.measurement != UwbMeasurement::kPosition;
  const bool want_positions = cfg_.measurement != UwbMeasurement::kRanges;
  auto rel_of = [&](double t) {  // T_G_I(t) = T_G_I(t_k) (dR, dp)
    RelativePose rp;
    Eigen::Vector3d dv;
    traj.relative(t_k, t, rp.dR, rp.dp, dv);
    return rp;
  };
  const double t_from = t_prev - cfg_.max_age;
  size_t unknown = 0;
  std::vector<UwbRangeMeas> ranges;
  if (want_ranges) {
    const auto [b, e] = ranges_.window(t_from, t_k);
    for (auto it = b; it != e; ++it) {
      const auto a = anchors_.find(it->anchor_id);
      if (a == anchors_.end()) {
        ++unknown;
        continue;
      }
      ranges.push_back({a->second.p_G, it->range, rel_of(it->t), a->second.bias});
    }
  }
  std::vector<UwbPositionMeas> positions;
  if (want_positions) {
    const auto [b, e] = positions_.window(t_from, t_k);
    for (auto it = b; it != e; ++it) positions.push_back({it->p_G_U, rel_of(it->t)});
  }
  if (!ranges.empty()) {
    range_model_ = std::make_unique<UwbRangeModel>(cfg_, estimate_lever_arm_, std::move(ranges));
    models.push_back(range_model_.get());
  }
  if (!positions.empty()) {
    position_model_ = std::make_unique<UwbPositionModel>(cfg_, estimate_lever_arm_, std::move(positions));
    models.push_back(position_model_.get());
  }
  return unknown;
}

void UwbUpdater::note_heard(double t_prev, double t_k) {
  const double t_from = t_prev - cfg_.max_age;
  auto add = [&](int zone) {
    if (zone >= 0 && std::find(heard_.begin(), heard_.end(), zone) == heard_.end()) heard_.push_back(zone);
  };
  const auto [rb, re] = ranges_.window(t_from, t_k);
  for (auto it = rb; it != re; ++it) {
    const auto a = anchors_.find(it->anchor_id);
    if (a != anchors_.end()) add(a->second.zone);
  }
  const auto [pb, pe] = positions_.window(t_from, t_k);
  for (auto it = pb; it != pe; ++it) {
    for (size_t k = 0; k < zones_.size(); ++k) {
      if ((it->p_G_U - zones_[k].center).norm() <= zones_[k].radius) add(static_cast<int>(k));
    }
  }
}

void UwbUpdater::record(const UpdateResult& update, const std::vector<MeasurementModel*>& models,
                        EpochResult& res) const {
  const RowCounts ranges = counts_of(update, models, range_model_.get());
  const RowCounts positions = counts_of(update, models, position_model_.get());
  res.uwb_ranges_used = ranges.used;
  res.uwb_ranges_rejected = ranges.rejected;
  res.uwb_positions_used = positions.used;
  res.uwb_positions_rejected = positions.rejected;
}

void UwbUpdater::prune_through(double t) {
  ranges_.prune_through(t);
  positions_.prune_through(t);
}

}  // namespace liuw
