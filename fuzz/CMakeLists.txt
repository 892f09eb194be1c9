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
# The config's validation needs the UWB zones' resolution (core/src/uwb_zones.cpp, plain functions of the config).
liuw_add_fuzzer(fuzz_config SOURCES fuzz_config.cpp harness_config.cpp ${LIUW_IO_SRC}/config_yaml.cpp
                ${LIUW_IO_SRC}/config_emit.cpp ${LIUW_IO_SRC}/config_validate.cpp ${LIUW_IO_SRC}/yaml_fields.cpp
                ${PROJECT_SOURCE_DIR}/core/src/uwb_zones.cpp LIBS yaml-cpp)
liuw_add_fuzzer(fuzz_bag_salvage SOURCES fuzz_bag_salvage.cpp harness_bag_salvage.cpp ${LIUW_IO_SRC}/bag_salvage.cpp)
set(LIUW_FUZZ_COMPRESSION PkgConfig::LIUW_ZSTD PkgConfig::LIUW_LZ4 ZLIB::ZLIB)
liuw_add_fuzzer(fuzz_mcap SOURCES fuzz_mcap.cpp harness_mcap.cpp ${LIUW_IO_SRC}/mcap_reader.cpp
                ${LIUW_IO_SRC}/msg_decode.cpp LIBS ${LIUW_FUZZ_COMPRESSION})
liuw_add_fuzzer(fuzz_cdr SOURCES fuzz_cdr.cpp harness_cdr.cpp ${LIUW_IO_SRC}/msg_decode.cpp ${LIUW_IO_SRC}/msg_schema.cpp
                ${LIUW_IO_SRC}/livox.cpp ${LIUW_IO_SRC}/pointcloud2.cpp)
liuw_add_fuzzer(fuzz_rosbag2 SOURCES fuzz_rosbag2.cpp harness_rosbag2.cpp ${LIUW_IO_SRC}/rosbag2_reader.cpp
                ${LIUW_IO_SRC}/mcap_reader.cpp ${LIUW_IO_SRC}/decoding_source.cpp ${LIUW_IO_SRC}/topic_roles.cpp
                ${LIUW_IO_SRC}/msg_decode.cpp ${LIUW_IO_SRC}/msg_schema.cpp ${LIUW_IO_SRC}/livox.cpp
                ${LIUW_IO_SRC}/pointcloud2.cpp ${LIUW_IO_SRC}/db3_writer.cpp ${LIUW_IO_SRC}/msg_encode.cpp
                LIBS SQLite::SQLite3 yaml-cpp ${LIUW_FUZZ_COMPRESSION})

# A short bounded run of each target on the kept corpus is part of the test suite.
if(LIUW_BUILD_TESTS)
  foreach(target pointcloud2 config bag_salvage mcap cdr rosbag2)
    set(corpus ${PROJECT_SOURCE_DIR}/tests/io/corpus/${target})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target})
    add_test(NAME fuzz_${target}_short
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
                     $<TARGET_FILE:fuzz_${target}> -max_total_time=10 -timeout=10 -rss_limit_mb=1024 ${work} ${corpus})
    set_tests_properties(fuzz_${target}_short PROPERTIES TIMEOUT 120)
    file(MAKE_DIRECTORY ${work})
  endforeach()
endif()
