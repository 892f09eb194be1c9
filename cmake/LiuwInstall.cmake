# Install rules and the CMake package: an installed tree gives
#   find_package(liuw REQUIRED)   ->   liuw::core (the filter, ROS-free), liuw::io (config, bag readers and writers,
#                                      result files), liuw::eval (metrics)
# and the `liuw` command. tests/consumer/ is a project built against such a tree (scripts/test.sh).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(liuw::core ALIAS liuw_core)
add_library(liuw::io ALIAS liuw_io)
add_library(liuw::eval ALIAS liuw_eval)

# The include directories of the build tree are not those of an installed tree: wrap each in BUILD_INTERFACE and
# add <prefix>/include (done here, so that each target's own CMakeLists.txt stays a plain list of its files).
foreach(target liuw_core liuw_io liuw_eval)
  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  set(fixed "")
  foreach(dir IN LISTS dirs)
    if(dir MATCHES "^\\$<")
      list(APPEND fixed "${dir}")
    else()
      list(APPEND fixed "$<BUILD_INTERFACE:${dir}>")
    endif()
  endforeach()
  list(APPEND fixed "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  list(REMOVE_DUPLICATES fixed)
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${fixed}")
endforeach()

set_target_properties(liuw_core PROPERTIES EXPORT_NAME core)
set_target_properties(liuw_io PROPERTIES EXPORT_NAME io)
set_target_properties(liuw_eval PROPERTIES EXPORT_NAME eval)
set(LIUW_EXPORTED liuw_core liuw_io liuw_eval)
if(LIUW_WITH_ROS1)
  set_target_properties(liuw_ros_msgs PROPERTIES EXPORT_NAME ros_msgs)
  list(APPEND LIUW_EXPORTED liuw_ros_msgs)
endif()
install(TARGETS ${LIUW_EXPORTED} EXPORT liuwTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/ ${PROJECT_SOURCE_DIR}/eval/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(LIUW_IO_ROS1_HEADERS bag_reader.hpp bag_writer.hpp ros_convert.hpp)
if(LIUW_WITH_ROS1)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/io/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()
  set(exclude "")
  foreach(h IN LISTS LIUW_IO_ROS1_HEADERS)
    list(APPEND exclude PATTERN ${h} EXCLUDE)
  endforeach()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/io/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${exclude})
endif()

set(LIUW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/liuw)
install(EXPORT liuwTargets NAMESPACE liuw:: DESTINATION ${LIUW_CMAKE_DIR} FILE liuwTargets.cmake)
set(LIUW_CONFIG_WITH_TBB ${TBB_FOUND})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/liuwConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/liuwConfig.cmake INSTALL_DESTINATION ${LIUW_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/liuwConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/liuwConfig.cmake ${PROJECT_BINARY_DIR}/liuwConfigVersion.cmake
        DESTINATION ${LIUW_CMAKE_DIR})
