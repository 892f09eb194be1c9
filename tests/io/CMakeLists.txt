# tests of io/
liuw_add_test(test_io_config SOURCES test_config_yaml.cpp LIBS liuw_io yaml-cpp)
target_include_directories(test_io_config PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
liuw_add_test(test_io_pointcloud2 SOURCES test_pointcloud2.cpp LIBS liuw_io)
liuw_add_test(test_io_bag_reader SOURCES test_bag_reader.cpp LIBS liuw_io)
liuw_add_test(test_io_writers SOURCES test_writers.cpp LIBS liuw_io)
# The kept fuzz inputs (tests/io/corpus/) replayed through the fuzz harnesses with the normal compiler.
liuw_add_test(test_io_corpus SOURCES test_corpus.cpp ${PROJECT_SOURCE_DIR}/fuzz/harness_pointcloud2.cpp
              ${PROJECT_SOURCE_DIR}/fuzz/harness_config.cpp
              ${PROJECT_SOURCE_DIR}/fuzz/harness_bag_salvage.cpp LIBS liuw_io)
target_include_directories(test_io_corpus PRIVATE ${PROJECT_SOURCE_DIR}/fuzz ${PROJECT_SOURCE_DIR}/io/src)
liuw_add_test(test_io_read_ahead SOURCES test_read_ahead.cpp LIBS liuw_io)
liuw_add_test(test_io_bag_index_stream SOURCES test_bag_index_stream.cpp LIBS liuw_io)
target_include_directories(test_io_bag_index_stream PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
