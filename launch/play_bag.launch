<!-- Odometry on a recorded bag: roslaunch liuw play_bag.launch bag:=/path/data.bag config:=/path/config.yaml
     Plays the bag publishing /clock (so the node runs on sim time) after a 2 s delay for the subscribers to connect.
     Lower `rate` if /liuw/status reports a growing lag or dropped clouds. -->
<launch>
  <arg name="bag" doc="the bag to play"/>
  <arg name="config" doc="YAML config, the same file as `liuw run --config`"/>
  <arg name="rate" default="1.0" doc="rosbag play rate"/>
  <arg name="rviz" default="true"/>
  <arg name="wheel_msg_type" default="nav_msgs/Odometry"/>
  <arg name="output_dir" default="" doc="the node's output folder (empty: $ROS_HOME/liuw/START_TIME)"/>

  <include file="$(dirname)/mapping.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="use_sim_time" value="true"/>
    <arg name="wheel_msg_type" value="$(arg wheel_msg_type)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
  </include>

  <node pkg="rosbag" type="play" name="liuw_player" output="screen"
        args="--clock --delay=2 --rate=$(arg rate) $(arg bag)"/>
</launch>
