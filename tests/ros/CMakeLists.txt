# ROS node tests (owner: node). Every CTest name starts with "ros" so that `ctest -R ros` runs them all.

# Unit tests of the node's ROS-free queue and its message builders (no master needed).
add_executable(test_ros_node_support test_node_support.cpp)
target_link_libraries(test_ros_node_support PRIVATE liuw_node_support GTest::gtest GTest::gtest_main Threads::Threads)
liuw_set_warnings(test_ros_node_support)
gtest_discover_tests(test_ros_node_support TEST_PREFIX "ros." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Integration test: a real master on a free loopback port, the node, rosbag play / record, compared with
# `liuw run` on the same simulated bag, and the files the node leaves after the end of the data, ~save, SIGINT
# halfway and SIGKILL (tests/ros/node_bag_replay.py; Debian's python for rosbag).
add_test(NAME ros_node_bag_replay
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/node_bag_replay.py
                 --liuw $<TARGET_FILE:liuw> --node $<TARGET_FILE:liuw_node>
                 --scenario ${PROJECT_SOURCE_DIR}/scenarios/test_short.yaml --rate 1.0 --timeout 500)
set_tests_properties(ros_node_bag_replay PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS "ros;integration")

# The launch files parse with roslaunch's loader and start the node with ~config, rviz and rosbag play --clock.
add_test(NAME ros_launch_files
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_launch.py ${PROJECT_SOURCE_DIR})
set_tests_properties(ros_launch_files PROPERTIES TIMEOUT 60 LABELS "ros"
                     ENVIRONMENT "PATH=/usr/bin:/bin:$ENV{PATH}")

# rviz for real: rviz/liuw.rviz in rviz under Xvfb (software OpenGL), the node fed by rosbag play; the map's and
# the path's configured colours must appear in a screenshot (and not before the data).
add_test(NAME ros_rviz_screenshot
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/rviz_screenshot.py
                 --liuw $<TARGET_FILE:liuw> --node $<TARGET_FILE:liuw_node>
                 --rviz-config ${PROJECT_SOURCE_DIR}/rviz/liuw.rviz
                 --scenario ${PROJECT_SOURCE_DIR}/scenarios/test_short.yaml --timeout 280)
set_tests_properties(ros_rviz_screenshot PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS "ros;integration")
