# tests of eval/: metrics against closed forms, readers' errors, and the report end-to-end.
liuw_add_test(test_eval_metrics SOURCES test_metrics.cpp test_readers.cpp test_run_eval.cpp test_consistency.cpp
              LIBS liuw_eval)
liuw_add_test(test_eval_report SOURCES test_report.cpp LIBS liuw_eval)
