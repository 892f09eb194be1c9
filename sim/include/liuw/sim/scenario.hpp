// A simulation scenario: the tunnel, the drive, the sensors and the injected faults, as a plain struct with
// defaults (the paper's field layout) and its YAML form (scenarios/*.yaml, keys in brackets; docs/simulator.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "liuw/core/config.hpp"

namespace liuw::sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One piece of the tunnel centreline: a straight or a horizontal arc.  [tunnel.segments]
struct SegmentSpec {
  std::string type = "straight";  ///< [type] "straight" or "arc"
  double length = 10.0;           ///< [length] straight: length [m]
  double radius = 10.0;           ///< [radius] arc: centreline radius [m]
  double angle_deg = 0.0;         ///< [angle_deg] arc: signed turn, + = left (counter-clockwise) [deg]
  double grade = 0.0;             ///< [grade] straight: dz/ds of the floor (arcs are level) [-]
  bool pipe = false;              ///< [pipe] straight: a pipe along the right wall (axis-invariant)
};

/// A stretch of structure (steel sets, cabinets, props, niches, cross-cuts) on a straight segment.  [structure]
struct StructureZone {
  int segment = 0;               ///< [segment] index into tunnel.segments (must be a straight)
  double s_begin = 0.0;          ///< [s_begin] arc length along that segment [m]
  double s_end = 10.0;           ///< [s_end]
  double arch_spacing = 2.0;     ///< [arch_spacing] steel roof-support sets every ... [m] (0 = none)
  double cabinet_spacing = 9.0;  ///< [cabinet_spacing] cabinets, alternating walls (0 = none)
  double prop_spacing = 7.0;     ///< [prop_spacing] hydraulic props (vertical cylinders) (0 = none)
  double niche_spacing = 12.0;   ///< [niche_spacing] wall niches (0 = none)
  std::vector<double> crosscuts; ///< [crosscuts] s of cross-cut openings (left wall, 4 m wide, 10 m deep)
};

struct TunnelSpec {
  double width = 4.5;                        ///< [width] [m]
  double height = 3.2;                       ///< [height] [m]
  Eigen::Vector3d start{6.0, 0.0, 0.0};      ///< [start] centreline start on the floor, in G [m]
  double heading_deg = 0.0;                  ///< [heading_deg] direction of the first segment
  bool back_wall = true;                     ///< [back_wall] close the tunnel behind the start
  bool end_wall = true;                      ///< [end_wall] close the tunnel at its far end
  std::vector<SegmentSpec> segments;         ///< [segments]
  std::vector<StructureZone> structure;      ///< [structure]
};

/// A slip zone of the wheel along the drive (distance travelled).  [wheel.slip_zones]
struct SlipZone {
  double d_begin = 0.0;  ///< [d_begin] [m]
  double d_end = 0.0;    ///< [d_end] [m]
  double slip = 0.2;     ///< [slip] measured = true * (1 + slip)
  double ramp = 0.0;     ///< [ramp] the slip grows linearly over this distance inside each end (0 = a step) [m]
};

struct MotionSpec {
  Eigen::Vector3d p_G_I{11.490, -0.019, 0.971};  ///< [p_G_I] IMU start position (on the first straight)
  double speed = 0.3;           ///< [speed] cruise speed of the wheel-frame origin [m/s]
  double still_start = 5.0;     ///< [still_start] standing still at the start [s]
  double still_end = 2.0;       ///< [still_end] [s]
  double accel_time = 3.0;      ///< [accel_time] smooth speed ramps [s]
  double travel = 150.0;        ///< [travel] distance driven [m]
  double turn_transition = 2.0; ///< [turn_transition] curvature ramps at segment joins [m]
  double roll_amp_deg = 0.6;    ///< [roll_amp_deg] floor bumps (roll)
  double pitch_amp_deg = 0.5;   ///< [pitch_amp_deg] floor bumps (pitch)
  double bump_wavelength = 3.7; ///< [bump_wavelength] [m]
};

/// A rigid extrinsic T_I_X.  [*.extrinsic: translation, rpy_deg]
struct Extrinsic {
  Eigen::Vector3d p_I_X = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_I_X = Eigen::Quaterniond::Identity();
};

struct LidarSpec {
  std::string layout = "robosense";  ///< [layout] "robosense" (/rslidar_points) or "velodyne" (/velodyne_points)
  double rate = 10.0;                ///< [rate] [Hz]
  double azimuth_step_deg = 0.4;     ///< [azimuth_step_deg] 0.2 = native RS-32, 0.4 default
  double range_noise = 0.02;         ///< [range_noise] [m]
  double roughness = 0.0;            ///< [roughness] std of the surfaces' deviation from their ideal shape [m]
  double roughness_scale = 0.25;     ///< [roughness_scale] its correlation length [m]
  double dropout = 0.02;             ///< [dropout] random loss of valid returns
  double min_range = 0.4;            ///< [min_range] [m]
  double dust_cap = 60.0;            ///< [dust_cap] no return beyond [m]
  double extinction = 0.025;         ///< [extinction] dust extinction coefficient alpha, P ~ exp(-2 alpha r) [1/m]
  double ref_reflectivity = 0.2;     ///< [ref_reflectivity] the sensor sees this target head-on ...
  double ref_range = 200.0;          ///< [ref_range] ... at this range in clear air (threshold)
  Extrinsic extrinsic;               ///< [extrinsic]
};

struct ImuSpec {
  double rate = 200.0;
  double gyro_noise = 1.75e-4;     ///< [gyro_noise] rad/s/sqrt(Hz)
  double accel_noise = 5.9e-4;     ///< [accel_noise] m/s^2/sqrt(Hz)
  double gyro_bias_rw = 2.0e-6;    ///< [gyro_bias_rw] rad/s^2/sqrt(Hz)
  double accel_bias_rw = 4.0e-5;   ///< [accel_bias_rw] m/s^3/sqrt(Hz)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< [gyro_bias] mean of the initial bias, rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< [accel_bias] mean of the initial bias, m/s^2
  double gravity = 9.81;           ///< [gravity]
};

struct WheelSpec {
  double rate = 50.0;
  double scale_error = 0.02;       ///< [scale_error] measured = (1 + e) * true
  double speed_noise = 0.01;       ///< [speed_noise] [m/s]
  double speed_noise_per_speed = 0.0;  ///< [speed_noise_per_speed] noise std grows by this times |speed| [m/s per m/s]
  double yaw_rate_noise = 0.005;   ///< [yaw_rate_noise] [rad/s]
  std::vector<SlipZone> slip_zones;///< [slip_zones]
  Extrinsic extrinsic;             ///< [extrinsic] T_I_W (W origin on the axle centre)
};

/// An anchor cluster with its own range sphere (a UWB coverage zone).  [uwb.clusters]
struct UwbCluster {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [center] P0 of its sphere [m]
  double radius = 21.0;                              ///< [radius] r_max [m]
  /// [anchors] {id, position, bias}; bias = this anchor's true range offset (absent: uwb.range_bias) [m]
  std::vector<Anchor> anchors;
  std::optional<double> nlos_prob;  ///< [nlos_prob] probability of an NLOS outlier here (absent: uwb.nlos_prob)
};

struct UwbSpec {
  bool enabled = true;
  std::vector<Anchor> anchors;          ///< [anchors] {id, position, bias}: the first cluster (may be empty)
  std::vector<int> silent;              ///< [silent] anchor ids that never answer
  Eigen::Vector3d sphere_center{13.963, 0.0, 2.249};  ///< [sphere_center] P0 of the first cluster
  double sphere_radius = 21.0;          ///< [sphere_radius] r_max of the first cluster
  std::vector<UwbCluster> clusters;     ///< [clusters] further clusters {center, radius, anchors, nlos_prob}
  double rate = 10.0;                   ///< [rate] ranges per second (round robin)
  double position_rate = 5.0;           ///< [position_rate] trilaterated positions per second
  double range_std = 0.04;              ///< [range_std] [m]
  double range_bias = 0.02;             ///< [range_bias] [m]
  double nlos_prob = 0.02;              ///< [nlos_prob] probability of a positive NLOS outlier
  double nlos_min = 0.3;                ///< [nlos_min] [m]
  double nlos_max = 2.0;                ///< [nlos_max] [m]
  Extrinsic extrinsic;                  ///< [extrinsic] T_I_U
};

/// What a user's config knows of the start, and how wrong it is: the simulator draws (seeded) the initial IMU biases
/// around imu.gyro_bias / imu.accel_bias and the error of the surveyed start pose, and writes these stds into
/// config.yaml as the filter's priors, so that the prior is honest.  [prior]
struct PriorSpec {
  double pos_std = 0.01;         ///< [pos_std] error of the surveyed start position, per axis [m]
  double yaw_std_deg = 0.3;      ///< [yaw_std_deg] error of the surveyed start heading [deg]
  double gyro_bias_std = 3e-4;   ///< [gyro_bias_std] initial gyro bias ~ N(imu.gyro_bias, std^2) per axis [rad/s]
  double accel_bias_std = 0.02;  ///< [accel_bias_std] initial accelerometer bias ~ N(imu.accel_bias, std^2) [m/s^2]
};

/// The drawn start of one drive (sim/src/simulator.cpp draw_start).
struct StartTruth {
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero(), accel_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();  ///< config's p_G_I minus the true start [m]
  double yaw_error_deg = 0.0;                               ///< config's yaw minus the true start heading
};

/// A time window [t_begin, t_end) relative to the start of the data [s].
struct TimeWindow {
  double t_begin = 0.0;
  double t_end = 0.0;
  bool contains(double t) const { return t >= t_begin && t < t_end; }
};

struct FaultSpec {
  std::vector<TimeWindow> lidar_blackout;  ///< [lidar_blackout] no scans
  std::vector<TimeWindow> imu_gap;         ///< [imu_gap] no IMU samples
  struct AnchorDropout { TimeWindow window; int anchor = -1; };  ///< anchor -1 = all anchors
  std::vector<AnchorDropout> uwb_dropout;  ///< [uwb_dropout] {t_begin, t_end, anchor}
  struct NlosBurst { TimeWindow window; double prob = 0.5; };
  std::vector<NlosBurst> uwb_nlos_burst;   ///< [uwb_nlos_burst] {t_begin, t_end, prob}
  struct SlipWindow { TimeWindow window; double slip = 0.3; };
  std::vector<SlipWindow> wheel_slip;      ///< [wheel_slip] {t_begin, t_end, slip}
  std::vector<TimeWindow> wheel_stuck;     ///< [wheel_stuck] speed reads 0 while moving
};

struct Scenario {
  std::string name = "default";
  std::string description;
  uint64_t seed = 1;            ///< [seed]
  double t0 = 1700000000.0;     ///< [t0] ROS time of the first sample [s]
  double duration = 0.0;        ///< [duration] cut the data after this many seconds (0 = whole drive)
  int control_points = 15;      ///< [control_points] total-station points, evenly spaced along the distance driven
  bool noise_free = false;      ///< [noise_free] all noise, biases, dropouts, outliers and scale errors off (an
                                ///< anchor's own bias stays: a surveyed calibration)
  TunnelSpec tunnel;
  MotionSpec motion;
  LidarSpec lidar;
  ImuSpec imu;
  PriorSpec prior;
  WheelSpec wheel;
  UwbSpec uwb;
  FaultSpec faults;
};

/// The anchor clusters of `uwb` in order: the top-level anchors with sphere_center / sphere_radius first (unless it
/// has no anchors), then uwb.clusters; a cluster's nlos_prob is filled in (uwb.nlos_prob where absent).
std::vector<UwbCluster> uwb_clusters(const UwbSpec& uwb);

/// The initial biases and the error of the configured start pose of `scenario` (zero when noise_free), drawn from
/// its seed.
StartTruth draw_start(const Scenario& scenario);

/// The paper's field layout (also scenarios/default.yaml).
Scenario default_scenario();
/// Parses a scenario file; keys missing from it keep default_scenario()'s values, an unknown key or a bad value is
/// a ScenarioError naming the file, key and line.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source = "<scenario>");
Scenario load_scenario(const std::string& path);
/// Folders searched for shipped scenarios: LIUW_SOURCE_DIR/scenarios, <exe>/../share/liuw/scenarios.
std::vector<std::string> scenario_dirs(const std::string& exe_path = "");
/// Names of the shipped scenarios (file stems), sorted.
std::vector<std::string> list_scenarios(const std::string& exe_path = "");
/// A path to a file, or a shipped name ("default", "test_short"); throws ScenarioError if neither.
std::string resolve_scenario(const std::string& name_or_path, const std::string& exe_path = "");

}  // namespace liuw::sim
