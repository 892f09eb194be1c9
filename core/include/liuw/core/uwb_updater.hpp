// The UWB's part of an epoch (eq. 5-9): buffers ranges and tag positions, and in LIU mode turns those taken in
// the epoch's window into range and position models, each compensated to t_k with the IMU trajectory. In every
// mode it tells which zones (uwb_zones.hpp) were heard: those of the anchors that ranged, or whose sphere holds a
// tag position.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/epoch_result.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/timed_buffer.hpp"
#include "liuw/core/uwb_heading.hpp"
#include "liuw/core/uwb_model.hpp"
#include "liuw/core/uwb_zones.hpp"

namespace liuw {


class UwbUpdater {
 public:
  /// `config` must outlive the updater.
  UwbUpdater(const UwbConfig& config, bool estimate_lever_arm);
  /// Buffers a measurement; false (dropped) when it is not finite (or a range not positive), a duplicate, or taken
  /// more than uwb.max_age before the last processed epoch (a late one within max_age joins the next epoch).
  bool add(const UwbRange& range, double last_epoch);
  bool add(const UwbPosition& position, double last_epoch);
  /// Drops measurements older than t (a bounded buffer when the epochs stop); returns how many.
  size_t drop_before(double t);
  /// LIU was entered from outside every zone at t: the ranges of the next uwb.reentry_window are held and checked
  /// jointly (uwb_reentry.hpp) before any UWB measurement enters the filter.
  void begin_reentry(double t);
  /// The joint check's outcome, in the epoch it ran (`done`).
  struct Reentry {
    bool done = false, ok = false;
    int held = 0, used = 0, rejected = 0, anchors = 0, tries = 0;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< the predicted track's error the ranges found [m]
    Eigen::Matrix3d offset_cov = Eigen::Matrix3d::Zero();  ///< its covariance [m^2]
  };
  const Reentry& reentry() const { return reentry_; }
  /// A start without a survey or heading, located at p0_G (the tag's position): from now on the ranges are held,
  /// not fused, until the robot has moved uwb.heading_distance, and then give the heading (uwb_heading.hpp).
  void begin_heading(const Eigen::Vector3d& p0_G);
  /// The heading fit's outcome, in the epoch it ran (`done`); `gave_up`: no fit within 3x heading_distance (the
  /// ranges are fused again, the heading stays unknown).
  struct Heading {
    bool done = false, ok = false, gave_up = false;
    HeadingResult fit;
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    int held = 0;
  };
  const Heading& heading() const { return heading_; }
  bool holding_for_heading() const { return heading_hold_; }
  /// Takes this epoch's UWB models back out of `models` (the start was just located: they wait for its check).
  void withdraw(std::vector<MeasurementModel*>& models);
  /// In LIU (and with UWB enabled), the models of the measurements taken in (t_prev - max_age, t_k], appended to
  /// `models`; during a re-entry check, the held ranges once checked. Returns the number
  /// of ranges from unknown anchors. `x`, `P`: the prior at t_k.
  size_t collect(double t_prev, double t_k, const ImuTrajectory& traj, const State& x, const StateMat& P, Mode mode,
                 std::vector<MeasurementModel*>& models);
  /// The zones (0-based) heard in the window of the last collect, in any mode.
  const std::vector<int>& heard() const { return heard_; }
  /// What this epoch's models used and rejected in `update`: the uwb_* counts of `result`. When the gate has
  /// rejected every range for uwb.reentry_window (at least reentry_min_ranges of them), the next ones are checked
  /// jointly as at a re-entry (rejection_check() is then true for this epoch).
  void record(const UpdateResult& update, const std::vector<MeasurementModel*>& models, EpochResult& result);
  bool rejection_check() const { return rejection_check_; }
  /// Drops the measurements at or before t (consumed).
  void prune_through(double t);

 private:
  /// Fills heard_ from the measurements of (t_prev - max_age, t_k].
  void note_heard(double t_prev, double t_k);
  /// The re-entry check's epoch: holds this epoch's ranges; at the window's end checks them and appends the
  /// consistent ones as an ungated range model.
  void collect_reentry(double t_from, double t_k, const ImuTrajectory& traj, const State& x, const StateMat& P,
                       std::vector<MeasurementModel*>& models, size_t& unknown);
  /// The heading's epoch: holds this epoch's ranges; after heading_distance, fits the heading.
  void collect_heading(double t_from, double t_k, const ImuTrajectory& traj, const State& x, size_t& unknown);
  struct HeldRange;
  /// Appends the ranges of (t_from, t_k] with their predicted poses (from x and the epoch's IMU trajectory).
  void hold(double t_from, double t_k, const ImuTrajectory& traj, const State& x, size_t& unknown,
            std::vector<HeldRange>& into) const;
  /// The held ranges as the checks take them (the tag's predicted position from the lever arm p_I_U).
  static std::vector<ReentryRange> as_checked(const std::vector<HeldRange>& held, const Eigen::Vector3d& p_I_U);
  const UwbConfig& cfg_;
  bool estimate_lever_arm_;
  struct AnchorInfo {
    Eigen::Vector3d p_G;
    std::optional<double> bias;
    int zone = -1;  // 0-based
  };
  std::map<int, AnchorInfo> anchors_;
  std::vector<UwbZone> zones_;
  std::vector<int> heard_;
  struct HeldRange {
    UwbRangeMeas meas;                     // rel filled at the check
    double range_unbiased = 0.0;
    int anchor_id = 0;
    Eigen::Matrix3d R_G_I = Eigen::Matrix3d::Identity();  // the predicted pose at the range's time
    Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
  };
  /// The ranges of (t_from, t_k] from known anchors, with their anchor; the others are counted in `unknown`.
  std::vector<std::pair<const UwbRange*, const AnchorInfo*>> known_ranges(double t_from, double t_k,
                                                                          size_t& unknown) const;
  bool checking_ = false;
  int rejected_streak_ = 0;  // gated ranges rejected since the last one used
  double streak_t0_ = 0.0;   // the epoch the streak began after
  bool rejection_check_ = false;
  double check_t0_ = 0.0;
  std::vector<HeldRange> held_;
  Reentry reentry_;
  bool heading_hold_ = false;
  double heading_next_fit_ = 0.0;  // the distance from p0 at which the fit is tried (again)
  std::vector<HeldRange> heading_held_;
  Heading heading_;
  TimedBuffer<UwbRange> ranges_;
  TimedBuffer<UwbPosition> positions_;
  std::unique_ptr<UwbRangeModel> range_model_;
  std::unique_ptr<UwbPositionModel> position_model_;
};

}  // namespace liuw
