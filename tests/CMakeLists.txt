find_package(GTest REQUIRED)
include(GoogleTest)

# liuw_add_test(name SOURCES... LIBS...): one GoogleTest executable registered with CTest.
# LABEL defaults to LIUW_TEST_LABEL ("unit" for the fast unit tests, "e2e" for end-to-end ones); scripts/test.sh
# runs the "unit" label again under ASan+UBSan.
function(liuw_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL ${LIUW_TEST_LABEL})
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(${name} PRIVATE LIUW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             LIUW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  liuw_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${ARG_LABEL})
endfunction()

set(LIUW_TEST_LABEL unit)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(eval)
add_subdirectory(apps)
set(LIUW_TEST_LABEL e2e)
if(LIUW_WITH_ROS1)  # the fault scenarios run liuw on simulated ROS1 bags
  add_subdirectory(faults)
endif()
if(TARGET liuw_node)
  add_subdirectory(ros)
endif()
