# tests of sim/
liuw_add_test(test_sim_motion SOURCES test_motion.cpp LIBS liuw_sim)
liuw_add_test(test_sim_world SOURCES test_world.cpp LIBS liuw_sim)
liuw_add_test(test_sim_scenario SOURCES test_scenario.cpp LIBS liuw_sim)
liuw_add_test(test_sim_uwb SOURCES test_uwb.cpp LIBS liuw_sim)
liuw_add_test(test_sim_roughness SOURCES test_roughness.cpp LIBS liuw_sim)
if(LIUW_WITH_ROS1)
  liuw_add_test(test_sim_bag SOURCES test_bag.cpp LIBS liuw_sim liuw_ros_msgs)
endif()
