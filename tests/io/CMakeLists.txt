# tests of io/
liuw_add_test(test_io_config SOURCES test_config_yaml.cpp LIBS liuw_io yaml-cpp)
target_include_directories(test_io_config PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
liuw_add_test(test_io_pointcloud2 SOURCES test_pointcloud2.cpp LIBS liuw_io)
if(LIUW_WITH_ROS1)
  liuw_add_test(test_io_bag_reader SOURCES test_bag_reader.cpp LIBS liuw_io)
  # liuw's ROS1-wire decoders and encoders against roscpp's serialisation.
  liuw_add_test(test_io_ros1_wire SOURCES test_ros1_wire.cpp LIBS liuw_io)
  target_include_directories(test_io_ros1_wire PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
  # The streamed ROS1 reader against rosbag::View (order, ties, windows, topics), and the bags it leaves to rosbag.
  liuw_add_test(test_io_bag_index_stream SOURCES test_bag_index_stream.cpp LIBS liuw_io)
  target_include_directories(test_io_bag_index_stream PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
endif()
# Read-ahead on synthetic sources, an MCAP file with a time window, and (with ROS1) ROS1 bags written by rosbag.
liuw_add_test(test_io_read_ahead SOURCES test_read_ahead.cpp LIBS liuw_io)
if(LIUW_WITH_ROS1)
  target_compile_definitions(test_io_read_ahead PRIVATE LIUW_TEST_WITH_ROS1)
endif()
liuw_add_test(test_io_writers SOURCES test_writers.cpp LIBS liuw_io)
# CDR / ROS1 wire, .msg definitions, Livox; the MCAP and rosbag2 containers; the real bags of tests/data/.
liuw_add_test(test_io_wire SOURCES test_wire.cpp LIBS liuw_io)
liuw_add_test(test_io_mcap SOURCES test_mcap.cpp LIBS liuw_io PkgConfig::LIUW_ZSTD PkgConfig::LIUW_LZ4 ZLIB::ZLIB)
liuw_add_test(test_io_rosbag2 SOURCES test_rosbag2.cpp LIBS liuw_io SQLite::SQLite3 PkgConfig::LIUW_ZSTD)
liuw_add_test(test_io_real_data SOURCES test_real_data.cpp LIBS liuw_io)
liuw_add_test(test_io_inspect SOURCES test_inspect.cpp LIBS liuw_io PkgConfig::LIUW_ZSTD PkgConfig::LIUW_LZ4 ZLIB::ZLIB)
foreach(t test_io_wire test_io_mcap test_io_rosbag2 test_io_inspect)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
endforeach()
# The kept fuzz inputs (tests/io/corpus/) replayed through the fuzz harnesses with the normal compiler.
liuw_add_test(test_io_corpus SOURCES test_corpus.cpp ${PROJECT_SOURCE_DIR}/fuzz/harness_pointcloud2.cpp
              ${PROJECT_SOURCE_DIR}/fuzz/harness_config.cpp
              ${PROJECT_SOURCE_DIR}/fuzz/harness_bag_salvage.cpp ${PROJECT_SOURCE_DIR}/fuzz/harness_mcap.cpp
              ${PROJECT_SOURCE_DIR}/fuzz/harness_cdr.cpp ${PROJECT_SOURCE_DIR}/fuzz/harness_rosbag2.cpp LIBS liuw_io)
target_include_directories(test_io_corpus PRIVATE ${PROJECT_SOURCE_DIR}/fuzz ${PROJECT_SOURCE_DIR}/io/src)
