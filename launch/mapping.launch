<!-- Live odometry: roslaunch liuw mapping.launch config:=/path/to/config.yaml [rviz:=true] [use_sim_time:=true]
     Reads the sensor topics named in the config's `topics:` section, publishes under /liuw/ (docs/ros.md). -->
<launch>
  <arg name="config" doc="YAML config, the same file as `liuw run --config`"/>
  <arg name="rviz" default="false" doc="also start rviz with rviz/liuw.rviz"/>
  <arg name="use_sim_time" default="false" doc="true when the data comes from `rosbag play --clock`"/>
  <arg name="map_frame" default="map"/>
  <arg name="body_frame" default="body"/>
  <arg name="wheel_msg_type" default="nav_msgs/Odometry" doc="or geometry_msgs/TwistStamped"/>
  <arg name="max_queued_clouds" default="5" doc="clouds waiting before the oldest is dropped"/>
  <arg name="output_dir" default="" doc="where map.pcd, trajectory.tum, scans.csv, run_info.json go (empty: $ROS_HOME/liuw/START_TIME)"/>
  <arg name="checkpoint_period" default="10.0" doc="map.pcd and run_info.json saved this often [s of data]; 0: on ~save and at exit only"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <node pkg="liuw" type="liuw_node" name="liuw_node" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="body_frame" value="$(arg body_frame)"/>
    <param name="wheel_msg_type" value="$(arg wheel_msg_type)"/>
    <param name="max_queued_clouds" value="$(arg max_queued_clouds)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="checkpoint_period" value="$(arg checkpoint_period)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="liuw_rviz" args="-d $(find liuw)/rviz/liuw.rviz"/>
</launch>
