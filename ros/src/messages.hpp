// The core's EpochResult -> the node's output messages. Pure functions (no node handle, no master), so that
// the tests check the frames, the covariance order and the cloud layout directly.
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/Marker.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "liuw/core/pipeline.hpp"

namespace liuw::ros_node {

/// Frame ids of the outputs: G is `map`, the IMU body I is `body`.
struct Frames {
  std::string map = "map";
  std::string body = "body";
};

/// Node-side health reported next to the filter's numbers on /liuw/status.
struct NodeStats {
  size_t queue_size = 0;       ///< measurements waiting for the worker
  size_t clouds_dropped = 0;   ///< clouds discarded because the worker fell behind (since start)
  double lag = 0.0;            ///< ROS time (sim or wall) between reception and processing of the last input [s]
  size_t clock_jumps = 0;      ///< clock jumps back the pipeline found and re-based (pipeline.clock_jump)
};

/// Pose of I in G, the velocity of I expressed in I (ROS's twist convention: child frame), and the pose
/// covariance: EpochResult::pose_cov is [rot(3), pos(3)], ROS orders [x y z roll pitch yaw].
nav_msgs::Odometry to_odometry(const EpochResult& result, const Frames& frames);
geometry_msgs::PoseStamped to_pose_stamped(const EpochResult& result, const Frames& frames);
/// T_G_I as the tf map -> body.
geometry_msgs::TransformStamped to_transform(const EpochResult& result, const Frames& frames);
/// Points as an unorganised PointCloud2 (height 1) with x, y, z float32, little-endian, dense.
sensor_msgs::PointCloud2 to_cloud(const std::vector<Eigen::Vector3f>& points, double t, const std::string& frame);
/// One DiagnosticStatus "liuw: odometry": mode, degeneracy, matches, timing, UWB gating, node health.
/// Level WARN while initialising or degenerate, OK otherwise.
diagnostic_msgs::DiagnosticArray to_status(const EpochResult& result, const NodeStats& stats);
/// A text above the robot showing the mode and the degeneracy eigenvalues (for rviz).
visualization_msgs::Marker to_mode_marker(const EpochResult& result, const Frames& frames);

}  // namespace liuw::ros_node
