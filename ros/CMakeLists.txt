# ROS1 node (owner: node). Built when the top level found roscpp, tf2_ros and diagnostic_msgs (LiuwDeps.cmake).
find_package(visualization_msgs REQUIRED)
find_package(std_srvs REQUIRED)

# ROS-free queue and the EpochResult -> message builders: shared by the node and tests/ros.
add_library(liuw_node_support STATIC src/input_queue.cpp src/messages.cpp)
target_include_directories(liuw_node_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(liuw_node_support SYSTEM PUBLIC
  ${roscpp_INCLUDE_DIRS} ${diagnostic_msgs_INCLUDE_DIRS} ${visualization_msgs_INCLUDE_DIRS})
target_link_libraries(liuw_node_support PUBLIC liuw_core liuw_ros_msgs ${roscpp_LIBRARIES})
liuw_set_warnings(liuw_node_support)

# The node writes the same output folder as `liuw run` (apps/run_output.hpp, in liuw_app_support).
add_executable(liuw_node src/main.cpp src/node.cpp)
target_include_directories(liuw_node SYSTEM PRIVATE ${tf2_ros_INCLUDE_DIRS} ${std_srvs_INCLUDE_DIRS})
target_link_libraries(liuw_node PRIVATE liuw_node_support liuw_app_support liuw_io liuw_core ${tf2_ros_LIBRARIES}
                                        ${roscpp_LIBRARIES} Threads::Threads)
liuw_set_warnings(liuw_node)

# catkin-style layout: roslaunch finds lib/liuw/liuw_node; launch files, rviz config and package.xml in share/liuw.
install(TARGETS liuw_node RUNTIME DESTINATION lib/liuw)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/launch ${PROJECT_SOURCE_DIR}/rviz DESTINATION share/liuw)
install(FILES ${PROJECT_SOURCE_DIR}/package.xml DESTINATION share/liuw)
