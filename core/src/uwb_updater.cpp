#include "liuw/core/uwb_updater.hpp"

#include "liuw/core/uwb_reentry.hpp"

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

void UwbUpdater::begin_reentry(double t) {
  rejected_streak_ = 0;
  if (cfg_.measurement == UwbMeasurement::kPosition) return;  // the check is of ranges
  checking_ = true;
  check_t0_ = t;
  held_.clear();
  reentry_ = Reentry{};
}

size_t UwbUpdater::collect(double t_prev, double t_k, const ImuTrajectory& traj, const State& x, const StateMat& P,
                           Mode mode, std::vector<MeasurementModel*>& models) {
  range_model_.reset();
  position_model_.reset();
  heard_.clear();
  reentry_.done = false;
  heading_.done = false;
  if (!cfg_.enabled) return 0;
  note_heard(t_prev, t_k);
  if (mode != Mode::kLIU) {
    checking_ = false;
    rejected_streak_ = 0;
    return 0;
  }
  size_t unknown = 0;
  if (checking_) {
    collect_reentry(t_prev - cfg_.max_age, t_k, traj, x, P, models, unknown);
    return unknown;
  }
  if (heading_hold_) {
    collect_heading(t_prev - cfg_.max_age, t_k, traj, x, unknown);
    return unknown;
  }
  const bool want_ranges = cfg_.measurement != UwbMeasurement::kPosition;
  const bool want_positions = cfg_.measurement != UwbMeasurement::kRanges;
  auto rel_of = [&](double t) {  // T_G_I(t) = T_G_I(t_k) (dR, dp)
    RelativePose rp;
    Eigen::Vector3d dv;
    traj.relative(t_k, t, rp.dR, rp.dp, dv);
    return rp;
  };
  const double t_from = t_prev - cfg_.max_age;
  std::vector<UwbRangeMeas> ranges;
  if (want_ranges) {
    for (const auto& [r, a] : known_ranges(t_from, t_k, unknown)) ranges.push_back({a->p_G, r->range, rel_of(r->t), a->bias});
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

std::vector<std::pair<const UwbRange*, const UwbUpdater::AnchorInfo*>> UwbUpdater::known_ranges(double t_from,
                                                                                             double t_k,
                                                                                             size_t& unknown) const {
  std::vector<std::pair<const UwbRange*, const AnchorInfo*>> out;
  const auto [b, e] = ranges_.window(t_from, t_k);
  for (auto it = b; it != e; ++it) {
    const auto a = anchors_.find(it->anchor_id);
    if (a == anchors_.end()) {
      ++unknown;
    } else {
      out.emplace_back(&*it, &a->second);
    }
  }
  return out;
}

void UwbUpdater::hold(double t_from, double t_k, const ImuTrajectory& traj, const State& x, size_t& unknown,
                      std::vector<HeldRange>& into) const {
  for (const auto& [r, a] : known_ranges(t_from, t_k, unknown)) {
    HeldRange h;
    h.meas = {a->p_G, r->range, RelativePose{}, a->bias};
    h.range_unbiased = r->range - a->bias.value_or(cfg_.range_bias);
    h.anchor_id = r->anchor_id;
    Eigen::Matrix3d dR;
    Eigen::Vector3d dp, dv;
    traj.relative(t_k, r->t, dR, dp, dv);  // T_G_I(t) = T_G_I(t_k) (dR, dp), as predicted now
    h.R_G_I = x.R_G_I * dR;
    h.p_G_I = x.R_G_I * dp + x.p_G_I;
    into.push_back(h);
  }
}

std::vector<ReentryRange> UwbUpdater::as_checked(const std::vector<HeldRange>& held, const Eigen::Vector3d& p_I_U) {
  std::vector<ReentryRange> rs;
  for (const HeldRange& h : held) rs.push_back({h.meas.p_G_anchor, h.range_unbiased, h.R_G_I * p_I_U + h.p_G_I, h.anchor_id});
  return rs;
}

void UwbUpdater::begin_heading(const Eigen::Vector3d& p0_G) {
  heading_hold_ = true;
  heading_held_.clear();
  heading_ = Heading{};
  heading_.p0 = p0_G;
  heading_next_fit_ = cfg_.heading_distance;
}

void UwbUpdater::withdraw(std::vector<MeasurementModel*>& models) {
  for (MeasurementModel* m : {static_cast<MeasurementModel*>(range_model_.get()),
                              static_cast<MeasurementModel*>(position_model_.get())}) {
    if (m) models.erase(std::remove(models.begin(), models.end(), m), models.end());
  }
  range_model_.reset();
  position_model_.reset();
}

void UwbUpdater::collect_heading(double t_from, double t_k, const ImuTrajectory& traj, const State& x,
                                 size_t& unknown) {
  const Eigen::Vector3d tag = x.R_G_I * x.p_I_U + x.p_G_I;
  const double moved = (tag - heading_.p0).head<2>().norm();
  // Standing near p0 the ranges say nothing of the heading: only those since the robot left a metre around it are
  // held (a bounded hold however long it stands).
  if (moved < 1.0) heading_held_.clear();
  hold(t_from, t_k, traj, x, unknown, heading_held_);
  if (moved < heading_next_fit_) return;
  heading_next_fit_ = moved + 1.0;  // tried again a metre further if it fails
  heading_.done = true;
  heading_.held = static_cast<int>(heading_held_.size());
  heading_.fit = solve_heading(as_checked(heading_held_, x.p_I_U), heading_.p0,
                               {cfg_.range_std, cfg_.reentry_gate, cfg_.reentry_min_ranges, cfg_.reentry_min_share});
  heading_.ok = heading_.fit.ok;
  heading_.gave_up = !heading_.ok && (moved >= 3.0 * cfg_.heading_distance || heading_held_.size() > 20000);
  if (heading_.ok || heading_.gave_up) {
    heading_hold_ = false;
    heading_held_.clear();
  }
}

void UwbUpdater::collect_reentry(double t_from, double t_k, const ImuTrajectory& traj, const State& x,
                                 const StateMat& P, std::vector<MeasurementModel*>& models, size_t& unknown) {
  hold(t_from, t_k, traj, x, unknown, held_);
  if (t_k - check_t0_ < cfg_.reentry_window - 1e-9) return;
  const std::vector<ReentryRange> rs = as_checked(held_, x.p_I_U);
  // The prior of the offset: the predicted position's covariance widened by reentry_prior_std per axis.
  const double s = cfg_.reentry_prior_std;
  const Eigen::Matrix3d P_p = P.block<3, 3>(idx::kPos, idx::kPos) + s * s * Eigen::Matrix3d::Identity();
  const ReentryResult check = check_reentry(
      rs, P_p, {cfg_.range_std, cfg_.reentry_gate, cfg_.reentry_min_ranges, cfg_.reentry_min_share});
  reentry_.done = true;
  reentry_.ok = check.ok;
  reentry_.held = static_cast<int>(held_.size());
  reentry_.anchors = check.anchors;
  reentry_.offset = check.offset;
  reentry_.offset_cov = check.cov;
  ++reentry_.tries;
  if (!check.ok) {
    // Too few consistent ranges: the next window, three at most; then the ranges go through the gate.
    reentry_.rejected = reentry_.held;
    checking_ = reentry_.tries < 3;
    check_t0_ = t_k;
    held_.clear();
    return;
  }
  // The consistent ranges, compensated to t_k with the predicted track (T_G_I(t_k)^-1 T_G_I(t)), without the gate.
  std::vector<UwbRangeMeas> ranges;
  for (size_t i = 0; i < held_.size(); ++i) {
    if (!check.inlier[i]) continue;
    UwbRangeMeas m = held_[i].meas;
    m.rel.dR = x.R_G_I.transpose() * held_[i].R_G_I;
    m.rel.dp = x.R_G_I.transpose() * (held_[i].p_G_I - x.p_G_I);
    ranges.push_back(m);
  }
  reentry_.used = static_cast<int>(ranges.size());
  reentry_.rejected = reentry_.held - reentry_.used;
  checking_ = false;
  held_.clear();
  range_model_ = std::make_unique<UwbRangeModel>(cfg_, estimate_lever_arm_, std::move(ranges), false);
  models.push_back(range_model_.get());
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
                        EpochResult& res) {
  const RowCounts ranges = counts_of(update, models, range_model_.get());
  const RowCounts positions = counts_of(update, models, position_model_.get());
  res.uwb_ranges_used = ranges.used;
  res.uwb_ranges_rejected = ranges.rejected + (reentry_.done ? reentry_.rejected : 0);
  res.uwb_positions_used = positions.used;
  res.uwb_positions_rejected = positions.rejected;
  // Every gated range rejected for reentry_window (and at least reentry_min_ranges of them): the prediction is off by
  // more than the covariance says (a start surveyed wrong, a drift inside a zone); they are checked jointly instead
  // of being rejected forever.
  rejected_streak_ = ranges.used > 0 ? 0 : rejected_streak_ + ranges.rejected;
  if (rejected_streak_ == 0) streak_t0_ = res.t;
  rejection_check_ = !checking_ && rejected_streak_ >= cfg_.reentry_min_ranges &&
                     res.t - streak_t0_ >= cfg_.reentry_window - 1e-9;
  if (rejection_check_) {
    begin_reentry(res.t);
    rejected_streak_ = 0;
  }
}

void UwbUpdater::prune_through(double t) {
  ranges_.prune_through(t);
  positions_.prune_through(t);
}

}  // namespace liuw
