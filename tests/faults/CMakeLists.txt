# end-to-end fault and bad-input tests (owner: robustness); see docs/robustness.md
liuw_add_test(test_faults_bad_input SOURCES test_bad_input.cpp LIBS liuw_core liuw_io liuw_sim)
add_dependencies(test_faults_bad_input liuw)
liuw_add_test(test_faults_pipeline SOURCES test_pipeline_faults.cpp LIBS liuw_core liuw_io liuw_sim)
add_dependencies(test_faults_pipeline liuw)
liuw_add_test(test_faults_run SOURCES test_run_faults.cpp LIBS liuw_core liuw_io liuw_sim liuw_eval)
add_dependencies(test_faults_run liuw)
liuw_add_test(test_faults_units_clock SOURCES test_units_clock.cpp LIBS liuw_core liuw_io liuw_sim)
add_dependencies(test_faults_units_clock liuw)
