file(GLOB LIUW_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(liuw_eval ${LIUW_EVAL_SOURCES})
target_include_directories(liuw_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(liuw_eval PUBLIC Eigen3::Eigen)
liuw_set_warnings(liuw_eval)
# `liuw report` looks for the figure script next to the installed binary: <prefix>/share/liuw/scripts/report.py.
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/report.py DESTINATION share/liuw/scripts)
