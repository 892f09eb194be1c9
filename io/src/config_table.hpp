// The one table of configuration keys: every field of liuw::Config, once, with its YAML key, unit and allowed
// range, and its documentation. The YAML reader (config_yaml.cpp), the writer (config_emit.cpp), the validator
// (config_validate.cpp), the reference in docs/config.md (`liuw config --markdown`, config_doc.cpp) and the
// field-by-field test (tests/io/test_config_yaml.cpp) are all visitors of `visit_config`. Adding a key is one line
// here plus the code that uses it. (Not installed: a private header of io.)
#pragma once

#include "liuw/core/config.hpp"
#include "liuw/io/yaml_fields.hpp"

namespace liuw::io::detail {

inline const Choices<TimePolicy>& time_policies() {
  static const Choices<TimePolicy> c = {{TimePolicy::kRequire, "require"}, {TimePolicy::kUniform, "uniform"}};
  return c;
}
inline const Choices<RobustKernel>& kernels() {
  static const Choices<RobustKernel> c = {{RobustKernel::kGemanMcClure, "gm"}, {RobustKernel::kCauchy, "cauchy"}};
  return c;
}
inline const Choices<UwbMeasurement>& uwb_measurements() {
  static const Choices<UwbMeasurement> c = {{UwbMeasurement::kRanges, "ranges"}, {UwbMeasurement::kPosition, "position"}, {UwbMeasurement::kBoth, "both"}};
  return c;
}
inline const Choices<WheelFusion>& wheel_fusions() {
  static const Choices<WheelFusion> c = {{WheelFusion::kLiw, "liw"}, {WheelFusion::kAlways, "always"}};
  return c;
}
inline const Choices<DegeneracyCovariance>& degeneracy_covariances() {
  static const Choices<DegeneracyCovariance> c = {{DegeneracyCovariance::kScan, "scan"},
                                                  {DegeneracyCovariance::kPosterior, "posterior"},
                                                  {DegeneracyCovariance::kInformation, "information"}};
  return c;
}
inline const Choices<DegeneracyMatrix>& degeneracy_matrices() {
  static const Choices<DegeneracyMatrix> c = {{DegeneracyMatrix::kBtB, "BtB"}, {DegeneracyMatrix::kB, "B"}};
  return c;
}
inline const Choices<EigenNormalization>& normalizations() {
  static const Choices<EigenNormalization> c = {{EigenNormalization::kTrace, "trace"}, {EigenNormalization::kSqrt, "sqrt"}, {EigenNormalization::kNone, "none"}};
  return c;
}
inline const Choices<DegeneracyCombine>& combines() {
  static const Choices<DegeneracyCombine> c = {{DegeneracyCombine::kTranslation, "translation"}, {DegeneracyCombine::kOr, "or"}, {DegeneracyCombine::kAnd, "and"}};
  return c;
}

template <class V, class E>
void visit_extrinsic(V& v, E& e) {
  v.vec3("translation", e.p_I_X, any("m"), "p_I_X: the sensor origin in I");
  v.rotation(e.q_I_X, "R_I_X: `rpy_deg: [r, p, y]` (R = Rz(y) Ry(p) Rx(r), degrees) or `quaternion_xyzw` (not both; "
                      "normalised when its norm is within 1% of 1, else an error); written as quaternion_xyzw");
  v.flag("estimate", e.estimate, "true: refined online in the state; false: held fixed");
  v.number("rot_std", e.rot_std, non_negative("rad"), "prior std of the rotation when estimated");
  v.number("pos_std", e.pos_std, non_negative("m"), "prior std of the translation when estimated");
}

template <class V, class A>
void visit_anchor(V& v, A& a) {
  v.integer("id", a.id, required(any()), "anchor id, as in the range messages' frame_id \"anchor_<id>\"");
  v.vec3("position", a.p_G, required(any("m")), "surveyed position p_G_f in G");
  v.integer("zone", a.zone, at_least(0), "1-based index into uwb.zones (0: the zone whose sphere contains it)");
  v.number("bias", a.bias, any("m"), "this anchor's range bias (absent: uwb.range_bias)");
}

template <class V, class Z>
void visit_zone(V& v, Z& z) {
  v.vec3("center", z.center, required(any("m")), "P0 of eq. (18)");
  v.number("radius", z.radius, required(positive("m")), "r_max of eq. (18)");
}

/// Every key of Config. C is Config or const Config.
template <class V, class C>
void visit_config(V& v, C& c) {
  v.section("topics", "Topics and message types read from a bag / subscribed by the node; an empty wheel or UWB "
                      "topic disables that sensor.", [&] {
    v.text("imu", c.topics.imu, non_empty(), "sensor_msgs/Imu");
    v.text("lidar", c.topics.lidar, non_empty(), "sensor_msgs/PointCloud2");
    v.text("wheel", c.topics.wheel, any(), "nav_msgs/Odometry or geometry_msgs/TwistStamped");
    v.text("uwb_range", c.topics.uwb_range, any(), "sensor_msgs/Range, frame_id \"anchor_<id>\"");
    v.text("uwb_position", c.topics.uwb_position, any(), "geometry_msgs/PointStamped in G");
  });
  v.section("imu", "IMU noise of the filter's process model (continuous-time densities), eq. (1).", [&] {
    v.number("gyro_noise", c.imu.gyro_noise, positive("rad/s/sqrt(Hz)"), "gyro white-noise density");
    v.number("accel_noise", c.imu.accel_noise, positive("m/s^2/sqrt(Hz)"), "accelerometer white-noise density");
    v.number("gyro_bias_rw", c.imu.gyro_bias_rw, positive("rad/s^2/sqrt(Hz)"), "gyro bias random walk");
    v.number("accel_bias_rw", c.imu.accel_bias_rw, positive("m/s^3/sqrt(Hz)"), "accelerometer bias random walk");
    v.number("gravity", c.imu.gravity, positive("m/s^2"), "local gravity magnitude used at initialisation");
    v.number("max_gap", c.imu.max_gap, positive("s"), "an IMU gap longer than this is reported as an event");
    v.number("accel_scale", c.imu.accel_scale, positive(""),
             "factor applied to every accelerometer sample (9.80665 for an IMU in g; absent: detected at rest)");
    v.number("gravity_tolerance", c.imu.gravity_tolerance, in_range(0.0, 1.0, true, true),
             "|accel| at rest (scaled) further than this fraction from gravity stops the run with an error");
  });
  v.section("init", "Initialisation from the stationary start.", [&] {
    v.number("stationary_time", c.init.stationary_time, positive("s"), "seconds of IMU averaged for gravity and gyro bias");
    v.number("max_accel_std", c.init.max_accel_std, positive("m/s^2"), "stationarity check on the accel norm std");
    v.vec3("p_G_I", c.init.p_G_I, any("m"), "surveyed initial IMU position in G (absent: the start is the origin)");
    v.number("yaw_deg", c.init.yaw_deg, any("deg"), "initial heading in G (absent: 0); roll and pitch come from gravity");
    v.number("pos_std", c.init.pos_std, non_negative("m"), "initial position std");
    v.number("rot_std", c.init.rot_std, non_negative("rad"), "initial roll/pitch std");
    v.number("yaw_std", c.init.yaw_std, non_negative("rad"), "initial yaw std");
    v.number("vel_std", c.init.vel_std, non_negative("m/s"), "initial velocity std");
    v.number("gyro_bias_std", c.init.gyro_bias_std, non_negative("rad/s"), "initial gyro bias std");
    v.number("accel_bias_std", c.init.accel_bias_std, non_negative("m/s^2"), "initial accelerometer bias std");
    v.number("gravity_std", c.init.gravity_std, non_negative("m/s^2"), "initial gravity std per axis (0: held)");
  });
  v.section("lidar", "LiDAR preprocessing and the point-to-plane model, eq. (14).", [&] {
    v.choice("time_policy", c.lidar.time_policy, time_policies(),
             "require: a cloud without a per-point time field is an error; uniform: assume a uniform sweep of "
             "scan_period");
    v.number("scan_period", c.lidar.scan_period, positive("s"), "sweep duration for time_policy uniform");
    v.number("blind", c.lidar.blind, non_negative("m"), "points closer than this to the LiDAR are dropped");
    v.number("max_range", c.lidar.max_range, positive("m"), "points farther than this are dropped (> blind)");
    v.integer("point_stride", c.lidar.point_stride, at_least(1), "keep every n-th raw point (FAST-LIO2's point_filter_num)");
    v.number("voxel_size", c.lidar.voxel_size, non_negative("m"), "downsampling leaf of the scan (0: none)");
    v.number("noise_std", c.lidar.noise_std, positive("m"), "point-to-plane residual std");
    v.integer("num_neighbors", c.lidar.num_neighbors, in_range(3, 16, false, false), "k of the k-nearest-neighbour plane fit");
    v.number("max_neighbor_dist", c.lidar.max_neighbor_dist, positive("m"), "farthest neighbour accepted");
    v.number("plane_threshold", c.lidar.plane_threshold, positive("m"), "max distance of a neighbour to its fitted plane");
    v.number("plane_spread_factor", c.lidar.plane_spread_factor, non_negative(),
             "k: a row's variance is noise_std^2 + (k e)^2, e the largest distance of the plane's neighbours to it; "
             "0 = every plane alike (docs/design.md, \"The plane's spread\")");
    v.number("max_residual", c.lidar.max_residual, positive("m"), "point-to-plane outlier rejection at association");
    v.flag("deskew", c.lidar.deskew, "backward propagation of every point to the scan end");
    v.integer("min_matches", c.lidar.min_matches, at_least(0), "fewer matched planes than this: the scan brings no update");
    v.number("inlier_gate", c.lidar.inlier_gate, non_negative(),
             "from the second iteration on, drop rows with |r| > gate * noise_std; 0 = off");
    v.choice("kernel", c.lidar.kernel, kernels(),
             "robust weight from the second iteration on: gm (Geman-McClure, w/(1+u^2)^2) or cauchy (w/(1+u^2)); "
             "the first iteration is always Cauchy at 3 sigma");
    v.number("kernel_scale", c.lidar.kernel_scale, positive(), "u = r / (kernel_scale * noise_std)");
  });
  v.section("map", "The incremental local map (hashed voxels, as Faster-LIO's iVox).", [&] {
    v.number("voxel_size", c.map.voxel_size, positive("m"), "hash cell edge; kNN is exact within half of it");
    v.integer("max_points_per_voxel", c.map.max_points_per_voxel, at_least(1), "points kept per hash cell");
    v.number("min_point_distance", c.map.min_point_distance, non_negative("m"),
             "a new point closer than this to a stored one is dropped");
    v.number("local_radius", c.map.local_radius, positive("m"), "voxels farther than this from the robot are removed");
    v.number("output_resolution", c.map.output_resolution, non_negative("m"), "leaf of the saved global map.pcd");
    v.number("drift_rot", c.map.drift_rot, non_negative("rad/sqrt(m)"),
             "random walk of the map anchor's roll and pitch per metre travelled (the map's drift; beyond the paper)");
    v.number("drift_yaw", c.map.drift_yaw, non_negative("rad/sqrt(m)"),
             "random walk of the map anchor's yaw (about G's vertical) per metre travelled (chosen on simulated "
             "walls: raise it where the heading drifts faster)");
    v.number("drift_pos", c.map.drift_pos, non_negative("m/sqrt(m)"),
             "random walk of the map anchor's translation per metre travelled");
    v.number("drift_scan", c.map.drift_scan, non_negative("1/m"),
             "drift where the LiDAR is weak: per metre drift_scan sigma^4 / threshold_p^2 [m^2] along each axis of "
             "the scan's own position covariance (sigma^2 capped at threshold_p^2)");
  });
  v.section("iekf", "The iterated update, eq. (4).", [&] {
    v.integer("max_iterations", c.iekf.max_iterations, at_least(1),
              "Gauss-Newton iterations (>= 2 for lidar.kernel to apply: the first is always Cauchy)");
    v.number("convergence_eps", c.iekf.convergence_eps, positive(), "stop when max |delta x| (rad, m, m/s, ...) is below this");
  });
  v.section("uwb", "UWB measurements, eq. (5)-(9), and the range sphere of eq. (18).", [&] {
    v.flag("enabled", c.uwb.enabled, "false = the paper's \"w/o UWB\" ablation");
    v.choice("measurement", c.uwb.measurement, uwb_measurements(),
             "ranges (eq. 7-9), the tag position (eq. 5-6), or both");
    v.list("anchors", c.uwb.anchors, "every anchor: {id, position: [x, y, z]} in G, optional zone and bias",
           [](V& item, auto& a) { visit_anchor(item, a); });
    v.number("range_std", c.uwb.range_std, positive("m"), "range noise std");
    v.number("range_bias", c.uwb.range_bias, any("m"), "subtracted from every range");
    v.number("position_std", c.uwb.position_std, positive("m"), "tag position noise std per axis");
    v.number("gate_chi2_range", c.uwb.gate_chi2_range, positive(), "chi-square gate of a range (99% of chi2(1): 6.63)");
    v.number("gate_chi2_position", c.uwb.gate_chi2_position, positive(),
             "chi-square gate of a position (99% of chi2(3): 11.34)");
    v.list("zones", c.uwb.zones, "coverage zones {center: [x, y, z], radius}, each a sphere of eq. (18) (or the "
           "one-zone sphere_center / sphere_radius; neither: 21 m around the anchors' centroid)",
           [](V& item, auto& z) { visit_zone(item, z); });
    v.vec3("sphere_center", c.uwb.sphere_center, any("m"), "P0 of eq. (18), the one-zone shorthand (absent: see zones)");
    v.number("sphere_radius", c.uwb.sphere_radius, positive("m"), "r_max of eq. (18), the one-zone shorthand (absent: 21)");
    v.number("max_age", c.uwb.max_age, positive("s"), "measurements older than this at the update are dropped");
    v.number("reentry_window", c.uwb.reentry_window, positive("s"),
             "after entering a zone from outside, its ranges are held this long and checked jointly (one common "
             "offset of the predicted track, RANSAC) before they enter the filter without the chi-square gate");
    v.number("reentry_gate", c.uwb.reentry_gate, positive(), "a held range is consistent within this many range_std");
    v.number("heading_distance", c.uwb.heading_distance, positive("m"),
             "a start without init.p_G_I and init.yaw_deg: after the start is located, the ranges of this much "
             "horizontal motion are held and give the heading (uwb_heading.hpp); up to 3x as far if they do not agree");
    v.number("reentry_prior_std", c.uwb.reentry_prior_std, positive("m"),
             "added per axis (in quadrature) to the predicted position's std in the check: the ranges pin the offset "
             "along the roadway, the prior holds the weak lateral and vertical directions; the filter's covariance "
             "after a long drive outside may not cover the drift");
    v.number("reentry_min_share", c.uwb.reentry_min_share, in_range(0.0, 1.0, false, true),
             "the consistent set must also hold this share of the held ranges (a burst of NLOS ranges, all long, can "
             "agree on a wrong offset: away from the anchors)");
    v.integer("reentry_min_ranges", c.uwb.reentry_min_ranges, at_least(3),
              "consistent ranges (from >= 3 anchors) the check needs; fewer: the next window is tried (3 at most), "
              "then the ranges go through the gate");
  });
  v.section("wheel", "Wheel odometer with NHC and lever arm, eq. (10)-(13).", [&] {
    v.flag("enabled", c.wheel.enabled, "false = the paper's \"w/o wheel\" ablation");
    v.vec3("noise_std", c.wheel.noise_std, positive("m/s"), "sigma_x (forward), sigma_y and sigma_z (NHC)");
    v.choice("fuse_in", c.wheel.fuse_in, wheel_fusions(), "always: in every mode; liw: only in LIW mode (the paper)");
    v.flag("estimate_scale", c.wheel.estimate_scale, "learn the wheel scale in LIU/LIO, use it where the wheel is fused");
    v.number("scale_std", c.wheel.scale_std, non_negative(), "prior std of the scale factor");
    v.number("scale_rw", c.wheel.scale_rw, non_negative("1/sqrt(s)"), "random walk of the scale");
    v.number("min_speed_for_scale", c.wheel.min_speed_for_scale, non_negative("m/s"),
             "slower samples do not teach the scale");
    v.number("teach_ratio", c.wheel.teach_ratio, positive(),
             "the scale is taught only where the scan's degeneracy measure is below teach_ratio x "
             "degeneracy.threshold_p (the LiDAR pins the motion clearly)");
    v.number("max_age", c.wheel.max_age, positive("s"), "samples older than this at the update are dropped");
    v.flag("slip_detect", c.wheel.slip_detect,
           "watch the wheel in LIW for slips and a stuck wheel (its speed changes against the IMU's, without the "
           "wheel's own share of the corrections): its forward speed is then not fused until it agrees with the IMU "
           "again, the share of the samples fused before the slip was found is taken back, and its scale is "
           "re-learnt (docs/robustness.md section 5)");
    v.flag("slip_watch", c.wheel.slip_watch,
           "with slip_detect off: the same test watches the wheel's speed changes against the IMU's, a change it "
           "finds is still fused (the estimate changes only through the covariance), but the covariance along the "
           "wheel's axis grows by the position error the change predicts, until the scale is taught again (UWB "
           "that fixes the position restarts that error from 0; event wheel_change); a wheel that reads zero while "
           "the IMU says the vehicle moves is stuck: its forward speed is not fused until it turns again (event "
           "wheel_stuck, as with slip_detect)");
    v.number("slip_window", c.wheel.slip_window, positive("s"),
             "span over which the change of the wheel's speed is compared with the IMU's");
    v.number("slip_threshold", c.wheel.slip_threshold, positive(),
             "a slip is a change beyond this many sigmas of the learnt spread ...");
    v.number("slip_min_change", c.wheel.slip_min_change, non_negative(), "... and beyond this fraction of the speed");
    v.number("slip_settle", c.wheel.slip_settle, positive("s"),
             "the wheel must be steady this long after a slip before its scale is re-learnt");
    v.number("stuck_speed", c.wheel.stuck_speed, non_negative("m/s"),
             "a wheel slower than this while the IMU says the vehicle moves is stuck");
    v.number("slip_max_time", c.wheel.slip_max_time, positive("s"),
             "a slip that has not settled after this long ends: the IMU alone cannot carry the speed for long");
    v.number("forward_delay", c.wheel.forward_delay, non_negative("s"),
             "fuse the wheel's forward speed this late (with the IMU's motion over the delay), so that the slip "
             "detector has seen the seconds after a sample before it reaches the state (0: at once, the paper; > 0 "
             "with slip_detect needs fuse_in: liw)");
    v.number("slip_max_change", c.wheel.slip_max_change, positive(),
             "a re-learnt scale further than this fraction from the old one is refused (the old one is kept)");
  });
  v.section("degeneracy", "Degeneracy detection from the pose covariance, eq. (15)-(17).", [&] {
    v.choice("covariance", c.degeneracy.covariance, degeneracy_covariances(),
             "scan: the pose covariance relative to the map that the prior and this scan's LiDAR information give "
             "(before LIW's projection); posterior: the filter's posterior pose covariance (the paper literally); "
             "information: the pose covariance of this scan's LiDAR information alone, A^-1 (before LIW's projection)");
    v.choice("matrix", c.degeneracy.matrix, degeneracy_matrices(), "BtB: M = B^T B as the paper; B: M = B");
    v.choice("normalization", c.degeneracy.normalization, normalizations(),
             "trace: sqrt(eig(M_xx)) / their sum (anisotropy in [1/3, 1]); sqrt: sqrt(eig(M_xx)); none: raw");
    v.choice("combine", c.degeneracy.combine, combines(),
             "translation: D_p only (the paper's experiment); or; and (eq. 17 literally)");
    v.number("threshold_p", c.degeneracy.threshold_p, positive(),
             "D_p, in the unit normalization gives (B + sqrt: the largest position std, m; trace: anisotropy)");
    v.number("threshold_r", c.degeneracy.threshold_r, positive(), "D_r");
    v.flag("project_lidar", c.degeneracy.project_lidar,
           "in LIW, drop the LiDAR's translation information along the degenerate direction (beyond the paper)");
  });
  v.section("modes", "Adaptive mode switching, eq. (18)-(19), with hysteresis.", [&] {
    v.number("sphere_margin", c.modes.sphere_margin, non_negative("m"),
             "leave LIU at r_max, re-enter at r_max - margin (< every zone's radius)");
    v.number("exit_ratio", c.modes.exit_ratio, in_range(0.0, 1.0, true, false),
             "leave LIW when sigma_max < ratio * threshold");
    v.integer("min_scans", c.modes.min_scans, at_least(1), "consecutive scans a new condition must hold before switching");
    v.number("zone_silence", c.modes.zone_silence, positive("s"),
             "ranges from a zone silent this long put the robot in LIU even while its estimate is outside the "
             "zone's sphere (re-entry after drift); LIU by ranges ends when the zone is silent this long again");
  });
  v.section("pipeline", "Time ordering and buffering.", [&] {
    v.number("max_lidar_gap", c.pipeline.max_lidar_gap, positive("s"),
             "with no scan for this long, UWB/wheel updates run alone");
    v.number("buffer_window", c.pipeline.buffer_window, positive("s"),
             "late messages older than this behind the IMU are dropped");
    v.integer("threads", c.pipeline.threads, at_least(0), "worker threads for the per-point loops (0 = all cores)");
    v.number("clock_jump", c.pipeline.clock_jump, non_negative("s"),
             "a stamp this far before its stream's newest is a clock jump back: reported, later stamps re-based (0 = off)");
  });
  v.section("extrinsics", "Sensor extrinsics T_I_X (maps points from sensor frame X to the IMU frame I).", [&] {
    v.section("T_I_L", "LiDAR.", [&] { visit_extrinsic(v, c.T_I_L); });
    v.section("T_I_U", "UWB tag antenna (its rotation is unobservable and never estimated).",
              [&] { visit_extrinsic(v, c.T_I_U); });
    v.section("T_I_W", "Wheel-odometer (vehicle) frame, x forward, origin on the axle centre.",
              [&] { visit_extrinsic(v, c.T_I_W); });
  });
}

}  // namespace liuw::io::detail
