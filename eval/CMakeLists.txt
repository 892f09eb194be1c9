file(GLOB LIUW_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(liuw_eval ${LIUW_EVAL_SOURCES})
target_include_directories(liuw_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(liuw_eval PUBLIC Eigen3::Eigen)
liuw_set_warnings(liuw_eval)
# `liuw report` looks for the figure script next to the installed binary: <prefix>/share/liuw/scripts/report.py;
# uwb_bound.py (the UWB layout's Cramer-Rao bound, docs/evaluation.md) goes with it.
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/report.py ${PROJECT_SOURCE_DIR}/scripts/uwb_bound.py
        DESTINATION share/liuw/scripts)
