// The UWB's part of an epoch (eq. 5-9): buffers ranges and tag positions, and in LIU mode turns those taken in
// the epoch's window into range and position models, each compensated to t_k with the IMU trajectory. In every
// mode it tells which zones (uwb_zones.hpp) were heard: those of the anchors that ranged, or whose sphere holds a
// tag position.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/epoch_result.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/timed_buffer.hpp"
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
  /// In LIU (and with UWB enabled), the models of the measurements taken in (t_prev - max_age, t_k], appended to
  /// `models`. Returns the number of ranges from unknown anchors.
  size_t collect(double t_prev, double t_k, const ImuTrajectory& traj, Mode mode,
                 std::vector<MeasurementModel*>& models);
  /// The zones (0-based) heard in the window of the last collect, in any mode.
  const std::vector<int>& heard() const { return heard_; }
  /// What this epoch's models used and rejected in `update`: the uwb_* counts of `result`.
  void record(const UpdateResult& update, const std::vector<MeasurementModel*>& models, EpochResult& result) const;
  /// Drops the measurements at or before t (consumed).
  void prune_through(double t);

 private:
  /// Fills heard_ from the measurements of (t_prev - max_age, t_k].
  void note_heard(double t_prev, double t_k);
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
  TimedBuffer<UwbRange> ranges_;
  TimedBuffer<UwbPosition> positions_;
  std::unique_ptr<UwbRangeModel> range_model_;
  std::unique_ptr<UwbPositionModel> position_model_;
};

}  // namespace liuw
