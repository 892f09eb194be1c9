// liuw_node: subscribes to the config's sensor topics, converts each message into the core's plain struct
// (io/ros_convert; clouds are decoded by the worker) and queues it; one worker thread feeds the Pipeline in
// arrival order and publishes each epoch under /liuw/. No estimation logic lives here (STYLE.md, practice 1).
#pragma once

#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "input_queue.hpp"
#include "liuw/core/config.hpp"
#include "liuw/core/pipeline.hpp"
#include "messages.hpp"

namespace liuw::ros_node {

/// The node's own parameters (private namespace, e.g. `_max_queued_clouds:=10`); the filter's come from ~config.
struct NodeOptions {
  std::string config_path;                    ///< [~config] YAML file, the same as `liuw run --config`
  Frames frames;                              ///< [~map_frame] "map", [~body_frame] "body"
  std::string wheel_msg_type = "nav_msgs/Odometry";  ///< [~wheel_msg_type] or "geometry_msgs/TwistStamped"
  int max_queued_clouds = 5;                  ///< [~max_queued_clouds] clouds waiting before the oldest is dropped
  double max_lag = 0.5;                       ///< [~max_lag] warn when an input waits longer than this [s]
  double map_period = 1.0;                    ///< [~map_period] /liuw/map at most this often (message time) [s]
  double path_period = 0.5;                   ///< [~path_period] /liuw/path at most this often (message time) [s]
  int path_max_poses = 20000;                 ///< [~path_max_poses] oldest poses are dropped beyond this (0: keep all)
  bool publish_tf = true;                     ///< [~publish_tf] broadcast map -> body
  bool finish_on_shutdown = true;             ///< [~finish_on_shutdown] process the last buffered scans on exit
};

/// Reads and checks NodeOptions from the private node handle; throws std::invalid_argument naming the parameter.
NodeOptions read_options(const ros::NodeHandle& private_nh);

class Node {
 public:
  Node(ros::NodeHandle& nh, const Config& config, const NodeOptions& options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Unsubscribes, lets the worker drain the queue (and finish() the pipeline if asked), joins it.
  void stop();

 private:
  void subscribe(ros::NodeHandle& nh);
  void enqueue(Measurement measurement);
  void run_worker();
  void publish(const EpochResult& result);

  Config config_;
  NodeOptions options_;
  Pipeline pipeline_;
  InputQueue queue_;
  std::vector<ros::Subscriber> subscribers_;
  ros::Publisher pub_odometry_, pub_path_, pub_cloud_, pub_map_, pub_status_, pub_mode_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  nav_msgs::Path path_;
  double last_map_t_ = -1e300, last_path_t_ = -1e300;
  double lag_ = 0.0;        // worker-only
  size_t epochs_ = 0;       // worker-only
  std::thread worker_;
  std::atomic<bool> stopped_{false};
};

}  // namespace liuw::ros_node
