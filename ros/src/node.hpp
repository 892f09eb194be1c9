// liuw_node: subscribes to the config's sensor topics, converts each message into the core's plain struct
// (io/ros_convert; clouds are decoded by the worker) and queues it; one worker thread feeds the Pipeline in
// arrival order and publishes each epoch under /liuw/. No estimation logic lives here (STYLE.md, practice 1).
// Every epoch also goes to the run's output folder (apps/run_output.hpp: the same files as `liuw run`), saved
// whole at every ~checkpoint_period, on the ~save service and at shutdown.
#pragma once

#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "input_queue.hpp"
#include "liuw/core/config.hpp"
#include "liuw/core/pipeline.hpp"
#include "messages.hpp"
#include "run_output.hpp"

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
  std::string output_dir;                     ///< [~output_dir] "" = $ROS_HOME/liuw/<start time> (default_output_dir)
  double checkpoint_period = 10.0;            ///< [~checkpoint_period] map.pcd + run_info.json saved this often
                                              ///< (message time) [s]; 0: only on ~save and at shutdown
};

/// $ROS_HOME/liuw/<local wall time of the call, YYYY-MM-DD-HH-MM-SS> ($ROS_HOME defaults to ~/.ros).
std::string default_output_dir();

/// Reads and checks NodeOptions from the private node handle; throws std::invalid_argument naming the parameter.
NodeOptions read_options(const ros::NodeHandle& private_nh);

class Node {
 public:
  Node(ros::NodeHandle& nh, const Config& config, const NodeOptions& options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Unsubscribes, lets the worker drain the queue (and finish() the pipeline if asked), joins it, and saves
  /// the output folder a last time.
  void stop();

 private:
  void subscribe(ros::NodeHandle& nh);
  void enqueue(Measurement measurement);
  void run_worker();
  void publish(const EpochResult& result);
  /// Saves map.pcd and run_info.json (output_mutex_ held by the caller); false, with an error logged, on failure.
  bool save_locked(bool completed, std::string& what);
  bool on_save(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);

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
  std::mutex output_mutex_;  // output_ is fed by the worker and saved by the ~save service
  std::unique_ptr<apps::RunOutput> output_;
  double last_checkpoint_t_ = -1e300;  // message time of the last checkpoint (worker-only)
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  ros::ServiceServer save_service_;
  std::thread worker_;
  std::atomic<bool> stopped_{false};
};

}  // namespace liuw::ros_node
