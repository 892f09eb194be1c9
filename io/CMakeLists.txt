# io/: config, PointCloud2 / CDR / Livox decoding, result writers, and the bag containers. The ROS1 files
# (librosbag-storage) are compiled only with LIUW_WITH_ROS1; without it ros1_stub.cpp refuses ROS1 bags clearly.
file(GLOB LIUW_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(LIUW_IO_ROS1_SOURCES bag_reader.cpp bag_writer.cpp ros_convert.cpp ros1_bag.cpp ros1_container.cpp)
list(TRANSFORM LIUW_IO_ROS1_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/)
list(REMOVE_ITEM LIUW_IO_SOURCES ${LIUW_IO_ROS1_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/src/ros1_stub.cpp)
if(LIUW_WITH_ROS1)
  list(APPEND LIUW_IO_SOURCES ${LIUW_IO_ROS1_SOURCES})
else()
  list(APPEND LIUW_IO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/ros1_stub.cpp)
endif()
add_library(liuw_io ${LIUW_IO_SOURCES})
target_include_directories(liuw_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:include>)
target_link_libraries(liuw_io PUBLIC liuw_core
                              PRIVATE yaml-cpp SQLite::SQLite3 PkgConfig::LIUW_ZSTD PkgConfig::LIUW_LZ4 ZLIB::ZLIB)
if(LIUW_WITH_ROS1)
  target_link_libraries(liuw_io PUBLIC liuw_ros_msgs)
endif()
liuw_set_warnings(liuw_io)
