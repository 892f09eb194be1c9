# End-to-end: `liuw sim` -> `liuw run` -> `liuw eval` on the short scenario, against the simulator's ground truth.
liuw_add_test(test_apps_run SOURCES test_run.cpp LIBS liuw_io LABEL e2e)
add_dependencies(test_apps_run liuw)
# liuw run's global map (apps/global_map.cpp) against the plain one-point-per-cell definition.
liuw_add_test(test_global_map SOURCES test_global_map.cpp ${PROJECT_SOURCE_DIR}/apps/global_map.cpp LIBS liuw_io)
target_include_directories(test_global_map PRIVATE ${PROJECT_SOURCE_DIR}/apps)
