// Configuration: plain structs with their defaults. The YAML key of every field is given in brackets; its
// documentation, unit and allowed range are in the one key table io/src/config_table.hpp, from which the reader,
// the writer, the validator and docs/config.md are produced. Units are SI unless a name says otherwise.
// The paper's gaps (noise values, r_max, eigenvalue normalisation, the and/or of eq. 17) are chosen here;
// docs/config.md explains each choice.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace liuw {

/// How a cloud without per-point times is treated.
enum class TimePolicy { kRequire, kUniform };
/// Robust weight of the LiDAR rows from the second iteration on.
enum class RobustKernel { kGemanMcClure, kCauchy };
/// Which UWB measurements enter the update: ranges (eq. 7-9), the tag position (eq. 5-6), or both.
enum class UwbMeasurement { kRanges, kPosition, kBoth };
/// When the wheel is fused: only in LIW (the paper) or in every mode.
enum class WheelFusion { kLiw, kAlways };
/// The matrix of eq. (15): M = B^T B (the paper) or B.
enum class DegeneracyMatrix { kBtB, kB };
/// How the eigenvalues of eq. (16) are normalised.
enum class EigenNormalization { kTrace, kSqrt, kNone };
/// Which pose covariance eq. (15)-(17) decompose.
enum class DegeneracyCovariance { kScan, kPosterior, kInformation };
/// How eq. (17)'s two conditions combine.
enum class DegeneracyCombine { kTranslation, kOr, kAnd };

/// A rigid extrinsic T_I_X (maps points from sensor frame X to the IMU frame I) and how it is estimated.
struct ExtrinsicConfig {
  Eigen::Vector3d p_I_X = Eigen::Vector3d::Zero();                    ///< [translation]
  Eigen::Quaterniond q_I_X = Eigen::Quaterniond::Identity();          ///< [rpy_deg] or [quaternion_xyzw]
  bool estimate = false;   ///< [estimate] true: refined online in the state; false: held fixed
  double rot_std = 0.01;   ///< [rot_std] prior std of the rotation when estimated [rad]
  double pos_std = 0.01;   ///< [pos_std] prior std of the translation when estimated [m]
};

/// Topics and message types read from a bag / subscribed by the node.  [topics]
struct TopicsConfig {
  std::string imu = "/imu/data";                ///< [imu] sensor_msgs/Imu
  std::string lidar = "/rslidar_points";        ///< [lidar] sensor_msgs/PointCloud2
  std::string wheel = "/odom";                  ///< [wheel] nav_msgs/Odometry or geometry_msgs/TwistStamped
  std::string uwb_range = "/uwb/range";         ///< [uwb_range] sensor_msgs/Range, frame_id "anchor_<id>"
  std::string uwb_position = "/uwb/position";   ///< [uwb_position] geometry_msgs/PointStamped in G
};

/// IMU noise of the filter's process model (continuous-time densities), eq. (1).  [imu]
/// Defaults are inflated over an Xsens MTi-G-710 datasheet (1.75e-4 rad/s/sqrt(Hz), 5.9e-4 m/s^2/sqrt(Hz)),
/// as FAST-LIO2 does, to absorb vibration and unmodelled effects; see docs/config.md.
struct ImuConfig {
  double gyro_noise = 2.0e-3;     ///< [gyro_noise] rad/s/sqrt(Hz)
  double accel_noise = 2.0e-2;    ///< [accel_noise] m/s^2/sqrt(Hz)
  double gyro_bias_rw = 2.0e-5;   ///< [gyro_bias_rw] rad/s^2/sqrt(Hz)
  double accel_bias_rw = 2.0e-4;  ///< [accel_bias_rw] m/s^3/sqrt(Hz)
  double gravity = 9.81;          ///< [gravity] local gravity magnitude used at initialisation [m/s^2]
  double max_gap = 0.5;           ///< [max_gap] an IMU gap longer than this [s] is reported as an event
  /// [accel_scale] factor applied to every accelerometer sample (9.80665 for an IMU that reports in g); absent:
  /// detected at initialisation (a specific force of about 1 at rest is taken as g units, with a warning)
  std::optional<double> accel_scale;
  /// [gravity_tolerance] at initialisation, |accel| at rest (after accel_scale) more than this fraction away from
  /// `gravity` stops the run with an error (wrong units or a broken IMU)
  double gravity_tolerance = 0.15;
};

/// Initialisation from the stationary start.  [init]
struct InitConfig {
  double stationary_time = 1.0;      ///< [stationary_time] seconds of IMU averaged for gravity and gyro bias
  double max_accel_std = 0.2;        ///< [max_accel_std] stationarity check on the accel norm std [m/s^2]
  std::optional<Eigen::Vector3d> p_G_I;  ///< [p_G_I] surveyed initial IMU position in G (absent: the origin)
  std::optional<double> yaw_deg;         ///< [yaw_deg] initial heading in G (absent: 0); roll, pitch from gravity
  double pos_std = 0.01;             ///< [pos_std] initial position std [m]
  double rot_std = 0.01;             ///< [rot_std] initial roll/pitch std [rad]
  double yaw_std = 0.01;             ///< [yaw_std] initial yaw std [rad]
  double vel_std = 0.01;             ///< [vel_std] [m/s]
  double gyro_bias_std = 1e-3;       ///< [gyro_bias_std] [rad/s]
  double accel_bias_std = 5e-2;      ///< [accel_bias_std] [m/s^2]
  double gravity_std = 1e-3;         ///< [gravity_std] per axis [m/s^2]
};

/// LiDAR preprocessing and point-to-plane model, eq. (14).  [lidar]
struct LidarConfig {
  TimePolicy time_policy = TimePolicy::kRequire;  ///< [time_policy] require | uniform
  double scan_period = 0.1;      ///< [scan_period] sweep duration for time_policy uniform [s]
  double blind = 0.5;            ///< [blind] points closer than this to the LiDAR are dropped [m]
  double max_range = 100.0;      ///< [max_range] [m]
  int point_stride = 2;          ///< [point_stride] keep every n-th raw point (FAST-LIO2's point_filter_num)
  double voxel_size = 0.4;       ///< [voxel_size] downsampling leaf of the scan [m]
  double noise_std = 0.03;       ///< [noise_std] point-to-plane residual std [m]
  int num_neighbors = 5;         ///< [num_neighbors] k of the k-nearest-neighbour plane fit
  double max_neighbor_dist = 1.5;///< [max_neighbor_dist] farthest neighbour accepted [m]
  double plane_threshold = 0.1;  ///< [plane_threshold] max distance of a neighbour to its fitted plane [m]
  double plane_spread_factor = 2.0;  ///< [plane_spread_factor] k: a row's variance is noise_std^2 + (k e)^2, e the
                                     ///< largest distance of its neighbours to their plane (the plane's own error,
                                     ///< e.g. a neighbourhood across a structure's edge); 0 = every plane alike
                                     ///< (docs/design.md, "The plane's spread")
  double max_residual = 0.5;     ///< [max_residual] point-to-plane outlier rejection in the first iteration [m]
  bool deskew = true;            ///< [deskew] backward propagation of every point to the scan end
  int min_matches = 20;          ///< [min_matches] fewer matched planes than this: the scan brings no update
  double inlier_gate = 0.0;      ///< [inlier_gate] from the second iteration on, drop rows with |r| > gate *
                                 ///< noise_std (wrong associations at structure edges); 0 = off
  RobustKernel kernel = RobustKernel::kGemanMcClure;  ///< [kernel] gm | cauchy
  double kernel_scale = 1.5;     ///< [kernel_scale] u = r / (kernel_scale * noise_std); see docs/config.md
};

/// The incremental local map (hashed voxels, as Faster-LIO's iVox).  [map]
struct MapConfig {
  double voxel_size = 1.0;          ///< [voxel_size] hash cell edge [m]; kNN is exact within half of it
  int max_points_per_voxel = 20;    ///< [max_points_per_voxel]
  double min_point_distance = 0.15; ///< [min_point_distance] a new point closer than this to a stored one is dropped
  double local_radius = 100.0;      ///< [local_radius] voxels farther than this from the robot are removed [m]
  double output_resolution = 0.2;   ///< [output_resolution] leaf of the saved global map.pcd [m]
  double drift_rot = 5e-4;          ///< [drift_rot] map anchor roll / pitch random walk [rad/sqrt(m)] (not in paper)
  double drift_yaw = 1e-4;          ///< [drift_yaw] map anchor yaw (about G's vertical) random walk [rad/sqrt(m)]
  double drift_pos = 1e-3;          ///< [drift_pos] map anchor translation random walk [m/sqrt(m)]
  double drift_scan = 20.0;         ///< [drift_scan] map translation drift where the LiDAR is weak: per metre,
                                    ///< drift_scan sigma^4 / threshold_p^2 along each axis of the scan's own position
                                    ///< covariance (sigma^2 capped at threshold_p^2) [1/m] (docs/config.md)
};

/// The iterated update, eq. (4).  [iekf]
struct IekfConfig {
  int max_iterations = 5;           ///< [max_iterations]
  double convergence_eps = 1e-4;    ///< [convergence_eps] stop when max |delta x| is below this (docs/config.md)
};

struct Anchor {
  int id = 0;
  Eigen::Vector3d p_G = Eigen::Vector3d::Zero();  ///< surveyed position p_G_f in G
  int zone = 0;                  ///< [zone] 1-based index into uwb.zones; 0 = the zone whose sphere contains it
  std::optional<double> bias;    ///< [bias] this anchor's range bias (absent: uwb.range_bias) [m]
};

/// One UWB coverage zone (an anchor cluster): the range sphere of eq. (18), R_U = {P : |P - center| <= radius}.
struct UwbZone {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [center] P0 [m]
  double radius = 21.0;                              ///< [radius] r_max [m]
};

/// UWB measurements, eq. (5)-(9), and the range sphere of eq. (18).  [uwb]
struct UwbConfig {
  bool enabled = true;               ///< [enabled] false = the paper's "w/o UWB" ablation
  UwbMeasurement measurement = UwbMeasurement::kRanges;  ///< [measurement] ranges | position | both
  std::vector<Anchor> anchors;       ///< [anchors] list of {id, position: [x, y, z]}
  double range_std = 0.05;           ///< [range_std] [m]
  double range_bias = 0.0;           ///< [range_bias] subtracted from every range [m]
  double position_std = 0.10;        ///< [position_std] per axis [m]
  double gate_chi2_range = 6.63;     ///< [gate_chi2_range] 99% of chi2(1)
  double gate_chi2_position = 11.34; ///< [gate_chi2_position] 99% of chi2(3)
  std::vector<UwbZone> zones;        ///< [zones] the coverage zones (uwb_zones.hpp: which form applies)
  std::optional<Eigen::Vector3d> sphere_center;  ///< [sphere_center] P0 of eq. (18): the one-zone shorthand
  std::optional<double> sphere_radius;           ///< [sphere_radius] r_max of eq. (18) [m] (absent: 21)
  double max_age = 0.2;              ///< [max_age] measurements older than this at the update are dropped [s]
  double reentry_window = 1.0;       ///< [reentry_window] after entering a zone from outside, its ranges are held
                                     ///< this long and checked jointly before they enter the filter [s]
  double reentry_gate = 3.0;         ///< [reentry_gate] a held range is consistent within this many range_std
  int reentry_min_ranges = 6;        ///< [reentry_min_ranges] consistent ranges (from >= 3 anchors) the check needs
  double reentry_min_share = 0.75;   ///< [reentry_min_share] ... and this share of the held ranges at least
  double heading_distance = 5.0;     ///< [heading_distance] a start without survey and heading: the ranges of this
                                     ///< much horizontal motion after the start is located give the heading [m]
  double reentry_prior_std = 0.5;    ///< [reentry_prior_std] added per axis to the predicted position's std in the
                                     ///< check: the covariance after a long drive outside may not cover the drift [m]
};

/// Wheel odometer with NHC and lever arm, eq. (10)-(13).  [wheel]
struct WheelConfig {
  bool enabled = true;                ///< [enabled] false = the paper's "w/o wheel" ablation
  Eigen::Vector3d noise_std{0.05, 0.02, 0.02};  ///< [noise_std] sigma_x, sigma_y (NHC), sigma_z (NHC) [m/s]
  WheelFusion fuse_in = WheelFusion::kAlways;  ///< [fuse_in] always | liw (the paper: only in LIW; docs/config.md)
  bool estimate_scale = true;         ///< [estimate_scale] learn the wheel scale in LIU/LIO, use it where fused
  double scale_std = 0.05;            ///< [scale_std] prior std of the scale factor
  double scale_rw = 1e-4;             ///< [scale_rw] random walk of the scale per sqrt(s)
  double min_speed_for_scale = 0.1;   ///< [min_speed_for_scale] [m/s]
  double teach_ratio = 0.6;           ///< [teach_ratio] the scale is taught only where the scan's degeneracy measure
                                      ///< is below teach_ratio x degeneracy.threshold_p (0.6 x 0.0134 = 8 mm)
  double max_age = 0.2;               ///< [max_age] [s]
  // Slip and stuck-wheel detection (wheel_slip.hpp, docs/robustness.md): the change of the wheel's speed over
  // slip_window against the IMU's.
  bool slip_detect = true;            ///< [slip_detect] watch the wheel for slips and a stuck wheel in LIW: its
                                      ///< forward speed is not fused while it disagrees with the IMU, and its scale
                                      ///< is re-learnt (docs/robustness.md section 5)
  bool slip_watch = true;             ///< [slip_watch] with slip_detect off: a change the detector's test finds is
                                      ///< still fused, but the along-axis covariance grows by the error it
                                      ///< predicts (event wheel_change); a stuck wheel is not fused until it turns
                                      ///< again (event wheel_stuck; as with slip_detect; docs/robustness.md
                                      ///< section 5)
  double slip_window = 3.0;           ///< [slip_window] span over which the speed changes are compared [s]
  double slip_threshold = 5.0;        ///< [slip_threshold] a slip is a change beyond this many learnt sigmas ...
  double slip_min_change = 0.04;      ///< [slip_min_change] ... and beyond this fraction of the speed
  double slip_settle = 2.0;           ///< [slip_settle] the wheel must be steady this long before its scale is re-learnt [s]
  double stuck_speed = 0.02;          ///< [stuck_speed] a wheel below this while the IMU says it moves is stuck [m/s]
  double slip_max_time = 15.0;        ///< [slip_max_time] a slip not settled after this long: the wheel is fused again [s]
  double forward_delay = 0.0;         ///< [forward_delay] fuse the forward speed this late, after the slip detector
                                      ///< has seen the seconds after it (0 = at once, the paper; > 0 needs
                                      ///< fuse_in: liw) [s]
  double slip_max_change = 0.5;       ///< [slip_max_change] a re-learnt scale further than this fraction from the old is refused
};

/// Degeneracy detection from the pose covariance, eq. (15)-(17).  [degeneracy]
struct DegeneracyConfig {
  /// [covariance] scan | posterior | information. information (default): the scan's own LiDAR information, so
  /// that neither LIW's projection nor the wheel-held prior feeds back into the measure (docs/config.md).
  DegeneracyCovariance covariance = DegeneracyCovariance::kInformation;
  DegeneracyMatrix matrix = DegeneracyMatrix::kB;                    ///< [matrix] BtB | B
  EigenNormalization normalization = EigenNormalization::kSqrt;    ///< [normalization] trace | sqrt | none
  DegeneracyCombine combine = DegeneracyCombine::kTranslation;      ///< [combine] translation | or | and
  double threshold_p = 0.0134;         ///< [threshold_p] D_p: with B and sqrt, the largest position std [m] the
                                       ///< scan's LiDAR alone leaves (0.0134: fewer than ~5 planes' worth along an axis)
  double threshold_r = 0.01;           ///< [threshold_r] D_r (B + sqrt: the largest rotation std, rad)
  bool project_lidar = true;           ///< [project_lidar] in LIW, drop the LiDAR's translation information along
                                       ///< the degenerate direction (beyond the paper; false = the paper's LIW)
};

/// Adaptive mode switching, eq. (18)-(19), with hysteresis.  [modes]
struct ModeConfig {
  double sphere_margin = 0.5;   ///< [sphere_margin] leave LIU at r_max, re-enter at r_max - margin [m]
  double exit_ratio = 0.8;      ///< [exit_ratio] leave LIW when sigma_max < ratio * threshold
  int min_scans = 3;            ///< [min_scans] consecutive scans a new condition must hold before switching
  double zone_silence = 2.0;    ///< [zone_silence] ranges from a zone silent this long put the robot in LIU even
                                ///< while its estimate is outside the zone's sphere (re-entry after drift); LIU by
                                ///< ranges ends when the zone is silent this long again [s]
};

/// Time ordering and buffering.  [pipeline]
struct PipelineConfig {
  double max_lidar_gap = 0.3;   ///< [max_lidar_gap] with no scan for this long, UWB/wheel updates run alone [s]
  double buffer_window = 1.0;   ///< [buffer_window] late messages older than this behind the IMU are dropped [s]
  int threads = 1;              ///< [threads] worker threads for the per-point loops (0 = all cores)
  double clock_jump = 1.0;      ///< [clock_jump] a stamp this far before its stream's newest is a clock jump back:
                                ///< reported, and the later stamps re-based (0 = off: such stamps are dropped) [s]
};

struct Config {
  TopicsConfig topics;          ///< [topics]
  ImuConfig imu;                ///< [imu]
  InitConfig init;              ///< [init]
  LidarConfig lidar;            ///< [lidar]
  MapConfig map;                ///< [map]
  IekfConfig iekf;              ///< [iekf]
  UwbConfig uwb;                ///< [uwb]
  WheelConfig wheel;            ///< [wheel]
  DegeneracyConfig degeneracy;  ///< [degeneracy]
  ModeConfig modes;             ///< [modes]
  PipelineConfig pipeline;      ///< [pipeline]
  ExtrinsicConfig T_I_L;        ///< [extrinsics.T_I_L]
  ExtrinsicConfig T_I_U;        ///< [extrinsics.T_I_U]
  ExtrinsicConfig T_I_W;        ///< [extrinsics.T_I_W]
};

}  // namespace liuw
