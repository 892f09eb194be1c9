#include "node.hpp"

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/Range.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "liuw/io/ros_convert.hpp"

namespace liuw::ros_node {
namespace {

void log_from_core(LogLevel level, const std::string& message) {
  switch (level) {
    case LogLevel::kDebug: ROS_DEBUG_NAMED("core", "%s", message.c_str()); break;
    case LogLevel::kInfo: ROS_INFO_NAMED("core", "%s", message.c_str()); break;
    case LogLevel::kWarn: ROS_WARN_NAMED("core", "%s", message.c_str()); break;
    case LogLevel::kError: ROS_ERROR_NAMED("core", "%s", message.c_str()); break;
  }
}

// Subscription on `topic` whose callback converts with `convert` and hands the result to `sink`.
// A message that fails to convert is skipped with a throttled warning naming the topic.
template <typename Msg, typename Convert, typename Sink>
ros::Subscriber subscribe_converted(ros::NodeHandle& nh, const std::string& topic, uint32_t queue_size,
                                    Convert convert, Sink sink) {
  boost::function<void(const typename Msg::ConstPtr&)> callback = [topic, convert, sink](
                                                                      const typename Msg::ConstPtr& msg) {
    try {
      sink(convert(*msg));
    } catch (const std::exception& e) {
      ROS_WARN_THROTTLE(5.0, "liuw: skipped a message on %s: %s", topic.c_str(), e.what());
    }
  };
  return nh.subscribe<Msg>(topic, queue_size, callback, ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
}

double now_s() { return ros::Time::now().toSec(); }

/// The header stamp of a queued measurement.
double stamp_of(const Measurement& m) {
  return std::visit(
      [](const auto& x) {
        if constexpr (std::is_same_v<std::decay_t<decltype(x)>, PendingScan>) {
          return x.stamp;
        } else {
          return x.t;
        }
      },
      m);
}

}  // namespace

std::string default_output_dir() {
  std::string home;
  if (const char* ros_home = std::getenv("ROS_HOME"); ros_home != nullptr && *ros_home != '\0') {
    home = ros_home;
  } else if (const char* user_home = std::getenv("HOME"); user_home != nullptr && *user_home != '\0') {
    home = std::string(user_home) + "/.ros";
  } else {
    home = ".ros";
  }
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char name[32];
  std::strftime(name, sizeof name, "%Y-%m-%d-%H-%M-%S", &local);
  return home + "/liuw/" + name;
}

NodeOptions read_options(const ros::NodeHandle& private_nh) {
  NodeOptions options;
  if (!private_nh.getParam("config", options.config_path) || options.config_path.empty()) {
    throw std::invalid_argument("parameter ~config (path to the YAML config) is required");
  }
  private_nh.param("map_frame", options.frames.map, options.frames.map);
  private_nh.param("body_frame", options.frames.body, options.frames.body);
  private_nh.param("wheel_msg_type", options.wheel_msg_type, options.wheel_msg_type);
  private_nh.param("max_queued_clouds", options.max_queued_clouds, options.max_queued_clouds);
  private_nh.param("max_lag", options.max_lag, options.max_lag);
  private_nh.param("map_period", options.map_period, options.map_period);
  private_nh.param("path_period", options.path_period, options.path_period);
  private_nh.param("path_max_poses", options.path_max_poses, options.path_max_poses);
  private_nh.param("publish_tf", options.publish_tf, options.publish_tf);
  private_nh.param("finish_on_shutdown", options.finish_on_shutdown, options.finish_on_shutdown);
  private_nh.param("output_dir", options.output_dir, options.output_dir);
  private_nh.param("checkpoint_period", options.checkpoint_period, options.checkpoint_period);
  if (options.wheel_msg_type != "nav_msgs/Odometry" && options.wheel_msg_type != "geometry_msgs/TwistStamped") {
    throw std::invalid_argument("~wheel_msg_type must be nav_msgs/Odometry or geometry_msgs/TwistStamped, not '" +
                                options.wheel_msg_type + "'");
  }
  if (options.max_queued_clouds < 1) throw std::invalid_argument("~max_queued_clouds must be >= 1");
  if (options.max_lag <= 0.0) throw std::invalid_argument("~max_lag must be > 0");
  if (options.map_period < 0.0) throw std::invalid_argument("~map_period must be >= 0");
  if (options.path_period < 0.0) throw std::invalid_argument("~path_period must be >= 0");
  if (options.path_max_poses < 0) throw std::invalid_argument("~path_max_poses must be >= 0");
  if (!(options.checkpoint_period >= 0.0)) throw std::invalid_argument("~checkpoint_period must be >= 0");
  if (options.frames.map.empty() || options.frames.body.empty()) {
    throw std::invalid_argument("~map_frame and ~body_frame must not be empty");
  }
  return options;
}

Node::Node(ros::NodeHandle& nh, const Config& config, const NodeOptions& options)
    : config_(config),
      options_(options),
      pipeline_(config),
      queue_(static_cast<size_t>(options.max_queued_clouds)) {
  pipeline_.set_logger(log_from_core);
  pipeline_.on_epoch = [this](const EpochResult& result) { publish(result); };

  ros::NodeHandle out(nh, "liuw");
  pub_odometry_ = out.advertise<nav_msgs::Odometry>("odometry", 100);
  pub_path_ = out.advertise<nav_msgs::Path>("path", 1);
  pub_cloud_ = out.advertise<sensor_msgs::PointCloud2>("cloud_registered", 10);
  pub_map_ = out.advertise<sensor_msgs::PointCloud2>("map", 1, /*latch=*/true);
  pub_status_ = out.advertise<diagnostic_msgs::DiagnosticArray>("status", 100);
  pub_mode_ = out.advertise<visualization_msgs::Marker>("mode_marker", 10);
  if (options_.publish_tf) tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  path_.header.frame_id = options_.frames.map;

  apps::RunDescription description;
  description.label = "live";
  description.source = "ros";
  description.config = options_.config_path;
  description.threshold_p = config_.degeneracy.threshold_p;
  description.threshold_r = config_.degeneracy.threshold_r;
  description.threads = config_.pipeline.threads;
  description.frame = apps::frame_of(config_);
  const std::string dir = options_.output_dir.empty() ? default_output_dir() : options_.output_dir;
  output_ = std::make_unique<apps::RunOutput>(dir, description, config_.map.output_resolution, true);
  if (options_.checkpoint_period > 0.0) {
    ROS_INFO("liuw: output in %s (trajectory and scans as they come; map.pcd and run_info.json every %.1f s of "
             "data, on the ~save service and at shutdown)", dir.c_str(), options_.checkpoint_period);
  } else {
    ROS_INFO("liuw: output in %s (trajectory and scans as they come; map.pcd and run_info.json on the ~save "
             "service and at shutdown)", dir.c_str());
  }
  ros::NodeHandle private_nh("~");
  save_service_ = private_nh.advertiseService("save", &Node::on_save, this);

  worker_ = std::thread([this] { run_worker(); });
  subscribe(nh);
}

Node::~Node() { stop(); }

void Node::subscribe(ros::NodeHandle& nh) {
  const TopicsConfig& topics = config_.topics;
  auto sink = [this](auto measurement) { enqueue(Measurement(std::move(measurement))); };
  // Large queues, and callbacks that only convert small messages: nothing should wait at the transport, where
  // ROS would drop the oldest messages (IMU included).
  if (!topics.imu.empty()) {
    subscribers_.push_back(subscribe_converted<sensor_msgs::Imu>(
        nh, topics.imu, 2000, [](const sensor_msgs::Imu& m) { return io::to_imu(m); }, sink));
  }
  if (!topics.lidar.empty()) {  // decoded later, by the worker (input_queue.hpp)
    const LidarConfig* lidar = &config_.lidar;
    boost::function<void(const sensor_msgs::PointCloud2::ConstPtr&)> on_cloud =
        [this, lidar](const sensor_msgs::PointCloud2::ConstPtr& msg) {
          enqueue(PendingScan{msg->header.stamp.toSec(), [msg, lidar] { return io::to_scan(*msg, *lidar); }});
        };
    subscribers_.push_back(nh.subscribe<sensor_msgs::PointCloud2>(topics.lidar, 100, on_cloud, ros::VoidConstPtr(),
                                                                  ros::TransportHints().tcpNoDelay()));
  }
  if (!topics.wheel.empty()) {
    if (options_.wheel_msg_type == "geometry_msgs/TwistStamped") {
      subscribers_.push_back(subscribe_converted<geometry_msgs::TwistStamped>(
          nh, topics.wheel, 1000, [](const geometry_msgs::TwistStamped& m) { return io::to_wheel(m); }, sink));
    } else {
      subscribers_.push_back(subscribe_converted<nav_msgs::Odometry>(
          nh, topics.wheel, 1000, [](const nav_msgs::Odometry& m) { return io::to_wheel(m); }, sink));
    }
  }
  if (!topics.uwb_range.empty()) {
    subscribers_.push_back(subscribe_converted<sensor_msgs::Range>(
        nh, topics.uwb_range, 1000, [](const sensor_msgs::Range& m) { return io::to_uwb_range(m); }, sink));
  }
  if (!topics.uwb_position.empty()) {
    subscribers_.push_back(subscribe_converted<geometry_msgs::PointStamped>(
        nh, topics.uwb_position, 1000, [](const geometry_msgs::PointStamped& m) { return io::to_uwb_position(m); },
        sink));
  }
  for (const ros::Subscriber& sub : subscribers_) ROS_INFO("liuw: subscribed to %s", sub.getTopic().c_str());
}

void Node::enqueue(Measurement measurement) {
  const PushResult pushed = queue_.push(QueueItem{std::move(measurement), now_s()});
  if (pushed.dropped_cloud) {
    ROS_WARN_THROTTLE(2.0, "liuw: processing fell behind, dropped the oldest waiting cloud (%zu dropped so far)",
                      queue_.clouds_dropped());
  }
}

void Node::stop() {
  if (stopped_.exchange(true)) return;
  for (ros::Subscriber& sub : subscribers_) sub.shutdown();
  queue_.close();
  if (worker_.joinable()) worker_.join();
  save_service_.shutdown();
  ROS_INFO("liuw: stopped after %zu epochs (%zu clouds dropped by the node)", epochs_, queue_.clouds_dropped());
  std::lock_guard<std::mutex> lock(output_mutex_);
  std::string what;
  if (save_locked(true, what)) ROS_INFO("liuw: %s", what.c_str());
}

bool Node::save_locked(bool completed, std::string& what) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  const double data = output_->epochs() > 0 ? output_->t_last() - output_->t0() : 0.0;
  try {
    output_->save(wall, data, completed);
  } catch (const std::exception& e) {
    what = std::string("saving failed: ") + e.what();
    ROS_ERROR("liuw: %s", what.c_str());
    return false;
  }
  char buf[512];
  if (output_->epochs() > 0) {
    std::snprintf(buf, sizeof buf, "saved %zu epochs (to t = %s s) and %zu map points in %s", output_->epochs(),
                  apps::rel_time(output_->t_last(), output_->t0()).c_str(), output_->map_points(),
                  output_->dir().c_str());
  } else {
    std::snprintf(buf, sizeof buf, "saved in %s (no epoch yet)", output_->dir().c_str());
  }
  what = buf;
  return true;
}

bool Node::on_save(std_srvs::Trigger::Request& /*request*/, std_srvs::Trigger::Response& response) {
  std::lock_guard<std::mutex> lock(output_mutex_);
  response.success = save_locked(false, response.message);
  if (response.success) ROS_INFO("liuw: ~save: %s", response.message.c_str());
  return true;
}

void Node::run_worker() {
  auto feed = [this](auto&& m) {
    using T = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<T, ImuSample>) pipeline_.feed_imu(m);
    if constexpr (std::is_same_v<T, PendingScan>) {
      LidarScan scan;
      try {
        scan = m.decode();
      } catch (const std::exception& e) {
        ROS_WARN_THROTTLE(5.0, "liuw: skipped a cloud on %s: %s", config_.topics.lidar.c_str(), e.what());
        return;
      }
      pipeline_.feed_scan(std::move(scan));
    }
    if constexpr (std::is_same_v<T, WheelSample>) pipeline_.feed_wheel(m);
    if constexpr (std::is_same_v<T, UwbRange>) pipeline_.feed_uwb_range(m);
    if constexpr (std::is_same_v<T, UwbPosition>) pipeline_.feed_uwb_position(m);
  };
  while (std::optional<QueueItem> item = queue_.pop()) {
    if (std::isnan(output_->t0())) {  // the first message: the origin of every relative time
      const double t0 = stamp_of(item->measurement);
      {
        std::lock_guard<std::mutex> lock(output_mutex_);
        output_->set_t0(t0);
      }
      ROS_INFO("liuw: first message at t0 = %.9f s; times in this log are seconds after t0", t0);
    }
    // Lag = how long the input waited in the queue, in ROS time (sim time under use_sim_time). A zero
    // reception time means no /clock had arrived yet.
    if (item->t_received > 0.0) {
      lag_ = now_s() - item->t_received;
      if (lag_ > options_.max_lag) {
        ROS_WARN_THROTTLE(5.0, "liuw: processing lags %.2f s behind %s time (%zu inputs, %zu clouds waiting)", lag_,
                          ros::Time::isSimTime() ? "sim" : "real", queue_.size(), queue_.clouds_waiting());
      }
    }
    try {
      std::visit(feed, std::move(item->measurement));
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5.0, "liuw: pipeline error: %s", e.what());
    }
  }
  if (options_.finish_on_shutdown) {
    try {
      pipeline_.finish();
    } catch (const std::exception& e) {
      ROS_ERROR("liuw: pipeline error in finish(): %s", e.what());
    }
  }
}

void Node::publish(const EpochResult& result) {
  ++epochs_;
  {
    std::lock_guard<std::mutex> lock(output_mutex_);
    try {
      if (output_->add(result, pipeline_.last_scan_G())) {
        ROS_INFO("liuw: mode %s from t = %s s at (%.2f, %.2f, %.2f)", to_string(result.mode),
                 apps::rel_time(result.t, output_->t0()).c_str(), result.p_G_I.x(), result.p_G_I.y(),
                 result.p_G_I.z());
      }
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(10.0, "liuw: cannot write the output: %s", e.what());
    }
    // A first checkpoint at the first epoch (the folder is complete from then on), then one per period.
    const bool first = last_checkpoint_t_ < -1e299;
    if (first || (options_.checkpoint_period > 0.0 && result.t - last_checkpoint_t_ >= options_.checkpoint_period)) {
      std::string what;
      if (save_locked(false, what)) ROS_DEBUG("liuw: checkpoint: %s", what.c_str());
      last_checkpoint_t_ = result.t;
    }
  }
  pub_odometry_.publish(to_odometry(result, options_.frames));
  if (tf_) tf_->sendTransform(to_transform(result, options_.frames));

  path_.poses.push_back(to_pose_stamped(result, options_.frames));
  if (options_.path_max_poses > 0 && path_.poses.size() > static_cast<size_t>(options_.path_max_poses)) {
    path_.poses.erase(path_.poses.begin());
  }
  if (result.t - last_path_t_ >= options_.path_period && pub_path_.getNumSubscribers() > 0) {
    path_.header.stamp = ros::Time(result.t);
    pub_path_.publish(path_);
    last_path_t_ = result.t;
  }
  if (result.has_lidar && pub_cloud_.getNumSubscribers() > 0) {
    pub_cloud_.publish(to_cloud(pipeline_.last_scan_G(), result.t, options_.frames.map));
  }
  if (result.t - last_map_t_ >= options_.map_period && pub_map_.getNumSubscribers() > 0) {
    pub_map_.publish(to_cloud(pipeline_.local_map_points(), result.t, options_.frames.map));
    last_map_t_ = result.t;
  }
  NodeStats stats;
  stats.queue_size = queue_.size();
  stats.clouds_dropped = queue_.clouds_dropped();
  stats.lag = lag_;
  stats.clock_jumps = pipeline_.counters().clock_jumps;
  pub_status_.publish(to_status(result, stats));
  pub_mode_.publish(to_mode_marker(result, options_.frames));
}

}  // namespace liuw::ros_node
