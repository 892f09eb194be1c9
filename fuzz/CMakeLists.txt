# libFuzzer targets (-DLIUW_BUILD_FUZZ=ON with clang; scripts/fuzz.sh does it all). Each target compiles only
# the io sources it needs, so that it stays independent of the core.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LIUW_BUILD_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh)")
endif()

set(LIUW_IO_SRC ${PROJECT_SOURCE_DIR}/io/src)

# liuw_add_fuzzer(name SOURCES... LIBS...)
function(liuw_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/io/include
                                             ${PROJECT_SOURCE_DIR}/core/include ${LIUW_IO_SRC})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen ${ARG_LIBS})
  target_compile_options(${name} PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
                                         -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  liuw_set_warnings(${name})
endfunction()

liuw_add_fuzzer(fuzz_pointcloud2 SOURCES fuzz_pointcloud2.cpp harness_pointcloud2.cpp ${LIUW_IO_SRC}/pointcloud2.cpp)
liuw_add_fuzzer(fuzz_config SOURCES fuzz_config.cpp harness_config.cpp ${LIUW_IO_SRC}/config_yaml.cpp
                ${LIUW_IO_SRC}/config_emit.cpp ${LIUW_IO_SRC}/config_validate.cpp ${LIUW_IO_SRC}/yaml_fields.cpp
                LIBS yaml-cpp)
liuw_add_fuzzer(fuzz_bag_salvage SOURCES fuzz_bag_salvage.cpp harness_bag_salvage.cpp ${LIUW_IO_SRC}/bag_salvage.cpp)

# A short bounded run of each target on the kept corpus is part of the test suite.
if(LIUW_BUILD_TESTS)
  foreach(target pointcloud2 config bag_salvage)
    set(corpus ${PROJECT_SOURCE_DIR}/tests/io/corpus/${target})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target})
    add_test(NAME fuzz_${target}_short
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
                     $<TARGET_FILE:fuzz_${target}> -max_total_time=10 -timeout=10 -rss_limit_mb=1024 ${work} ${corpus})
    set_tests_properties(fuzz_${target}_short PROPERTIES TIMEOUT 120)
    file(MAKE_DIRECTORY ${work})
  endforeach()
endif()
