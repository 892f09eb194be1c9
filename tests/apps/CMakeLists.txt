# End-to-end: `liuw sim` -> `liuw run` -> `liuw eval` on the short scenario, against the simulator's ground truth.
if(LIUW_WITH_ROS1)
  liuw_add_test(test_apps_run SOURCES test_run.cpp LIBS liuw_io LABEL e2e)
  add_dependencies(test_apps_run liuw)
endif()
# Every container `liuw sim` writes, through `liuw run` and `liuw inspect` (also in builds without ROS1).
liuw_add_test(test_apps_formats SOURCES test_formats.cpp LIBS liuw_io LABEL e2e)
target_include_directories(test_apps_formats PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
add_dependencies(test_apps_formats liuw)

# What `liuw run` and liuw_node share (apps/liuw_app_support): progress lines, rest test, output folder.
liuw_add_test(test_apps_support SOURCES test_app_support.cpp LIBS liuw_app_support liuw_eval LABEL unit)
# The streaming global map (apps/global_map.cpp) against the plain one-point-per-cell definition.
liuw_add_test(test_global_map SOURCES test_global_map.cpp LIBS liuw_app_support liuw_io)
