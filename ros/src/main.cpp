// liuw_node: live LiDAR-Inertial-UWB-Wheel odometry as a ROS1 node. See docs/ros.md.
#include <ros/ros.h>

#include <atomic>
#include <csignal>
#include <exception>

#include "liuw/io/config_yaml.hpp"
#include "node.hpp"

namespace {

std::atomic<bool> g_stop_requested{false};

void request_stop(int /*signal*/) { g_stop_requested = true; }

}  // namespace

int main(int argc, char** argv) {
  // Our own SIGINT/SIGTERM handling: on Ctrl-C the worker drains its queue and publishes the last epochs
  // before the node leaves the ROS graph.
  ros::init(argc, argv, "liuw_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");

  try {
    const liuw::ros_node::NodeOptions options = liuw::ros_node::read_options(private_nh);
    const liuw::Config config = liuw::io::load_config(options.config_path);
    ROS_INFO("liuw: config %s, %s time", options.config_path.c_str(), ros::Time::isSimTime() ? "sim" : "wall");
    liuw::ros_node::Node node(nh, config, options);
    ros::AsyncSpinner spinner(1);  // one callback thread: callbacks run, and are queued, in arrival order
    spinner.start();
    while (!g_stop_requested && ros::ok()) ros::WallDuration(0.05).sleep();
    spinner.stop();
    node.stop();
    ros::WallDuration(1.0).sleep();  // let the last messages reach the subscribers
  } catch (const std::exception& e) {
    ROS_FATAL("liuw: %s", e.what());
    ros::shutdown();
    return 1;
  }
  ros::shutdown();
  return 0;
}
