<?xml version="1.0"?>
<package format="2">
  <name>liuw</name>
  <version>0.1.0</version>
  <description>
    LiDAR-Inertial-UWB-Wheel odometry for underground coal mines: an iterated error-state Kalman filter that
    switches between LIU, LIO and LIW modes on LiDAR degeneracy and UWB coverage. Ships the `liuw` command
    (run, sim, eval, report, bench) and the ROS1 node `liuw_node` (docs/ros.md).
  </description>
  <maintainer email="liuw@example.org">liuw developers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- A plain CMake project (no catkin_package()): catkin_make_isolated and catkin build use build_type cmake. -->
  <buildtool_depend>cmake</buildtool_depend>

  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>rosbag_storage</depend>
  <depend>roscpp_serialization</depend>
  <depend>yaml-cpp</depend>
  <build_depend>eigen</build_depend>
  <build_depend>cli11</build_depend>
  <build_depend>tbb</build_depend>

  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rosmaster</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>python3-rosbag</test_depend>
  <test_depend>rviz</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>python3-pil</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
