# tests of eval/: metrics against closed forms, readers' errors, and the report end-to-end.
liuw_add_test(test_eval_metrics SOURCES test_metrics.cpp test_readers.cpp test_run_eval.cpp test_consistency.cpp
              LIBS liuw_eval)
liuw_add_test(test_eval_report SOURCES test_report.cpp LIBS liuw_eval)

# scripts/uwb_bound.py (the UWB layout's Cramer-Rao bound, docs/evaluation.md): its Jacobian against finite
# differences, two closed forms, one of them through the file readers, and a bad file's message.
add_test(NAME UwbBound.SelfTest COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/uwb_bound.py --self-test)
set_tests_properties(UwbBound.SelfTest PROPERTIES LABELS unit TIMEOUT 120)
