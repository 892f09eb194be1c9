# Debian's packages only (scripts/install-deps.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB CONFIG QUIET)
if(TBB_FOUND)
  message(STATUS "TBB found: parallel per-point loops enabled")
endif()

# ROS 2 bags and MCAP without ROS 2 (io/): libsqlite3 for rosbag2 .db3, libzstd and liblz4 for MCAP chunks, zlib
# for their CRC32.
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIUW_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LIUW_LZ4 REQUIRED IMPORTED_TARGET liblz4)

# ROS1 (bag reading and writing through librosbag-storage, the node). With -DLIUW_BUILD_ROS=OFF no ROS package is
# looked for and none is used: liuw then reads ROS 2 bags and MCAP only.
set(LIUW_WITH_ROS1 OFF)
set(LIUW_HAVE_ROSCPP OFF)
if(LIUW_BUILD_ROS)
  # Debian's ROS packages run Python helpers at configure time (pluginlib pulls ament_cmake_core); they need
  # Debian's python3, not a pyenv or venv one that may be first on PATH.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  if(NOT PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)

  # ROS1 message and bag libraries (plain CMake config files shipped by Debian's ROS packages).
  find_package(rosbag_storage REQUIRED)
  find_package(roscpp_serialization REQUIRED)
  find_package(sensor_msgs REQUIRED)
  find_package(nav_msgs REQUIRED)
  find_package(geometry_msgs REQUIRED)
  find_package(std_msgs REQUIRED)

  # Interface target bundling what bag I/O needs.
  add_library(liuw_ros_msgs INTERFACE)
  target_include_directories(liuw_ros_msgs SYSTEM INTERFACE
    ${rosbag_storage_INCLUDE_DIRS} ${roscpp_serialization_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
    ${nav_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS})
  target_link_libraries(liuw_ros_msgs INTERFACE ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES})
  set(LIUW_WITH_ROS1 ON)

  find_package(roscpp QUIET)
  find_package(tf2_ros QUIET)
  find_package(diagnostic_msgs QUIET)
  if(roscpp_FOUND AND tf2_ros_FOUND AND diagnostic_msgs_FOUND)
    set(LIUW_HAVE_ROSCPP ON)
  endif()
endif()
message(STATUS "liuw: ROS1 bag I/O ${LIUW_WITH_ROS1}, ROS1 node ${LIUW_HAVE_ROSCPP}")
