# tests of eval/: metrics against closed forms, readers' errors, and the report end-to-end.
liuw_add_test(test_eval_metrics SOURCES test_metrics.cpp test_readers.cpp test_run_eval.cpp test_consistency.cpp
              LIBS liuw_eval)
liuw_add_test(test_eval_report SOURCES test_report.cpp LIBS liuw_eval)

# scripts/uwb_bound.py (the UWB layout's Cramer-Rao bound, docs/evaluation.md): its Jacobians against finite
# differences, three closed forms (one through the file readers), its Monte Carlo against the linear model, the end
# point, and bad files' messages.
add_test(NAME UwbBound.SelfTest COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/uwb_bound.py --self-test)
set_tests_properties(UwbBound.SelfTest PROPERTIES LABELS unit TIMEOUT 120)
