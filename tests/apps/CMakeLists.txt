# End-to-end: `liuw sim` -> `liuw run` -> `liuw eval` on the short scenario, against the simulator's ground truth.
liuw_add_test(test_apps_run SOURCES test_run.cpp LIBS liuw_io LABEL e2e)
add_dependencies(test_apps_run liuw)

# What `liuw run` and liuw_node share (apps/liuw_app_support): progress lines, rest test, output folder.
liuw_add_test(test_apps_support SOURCES test_app_support.cpp LIBS liuw_app_support liuw_eval LABEL unit)
