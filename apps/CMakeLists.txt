# What the `liuw` command and liuw_node share: the run's output folder, progress, the --start window checks.
add_library(liuw_app_support STATIC run_common.cpp global_map.cpp run_output.cpp progress.cpp rest_check.cpp
                                    run_window.cpp)
target_include_directories(liuw_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(liuw_app_support PUBLIC liuw_core liuw_io liuw_eval)
liuw_set_warnings(liuw_app_support)

add_executable(liuw main.cpp cmd_run.cpp cmd_sim.cpp cmd_eval.cpp cmd_report.cpp cmd_bench.cpp cmd_config.cpp
                    cmd_inspect.cpp)
target_include_directories(liuw PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(liuw PRIVATE liuw_app_support liuw_core liuw_io liuw_sim liuw_eval CLI11::CLI11 Threads::Threads)
target_compile_definitions(liuw PRIVATE LIUW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
liuw_set_warnings(liuw)
install(TARGETS liuw RUNTIME DESTINATION bin)
