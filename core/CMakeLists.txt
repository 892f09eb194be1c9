add_library(liuw_core
  src/so3.cpp
  src/state.cpp
  src/imu_propagator.cpp
  src/ieskf.cpp
  src/voxel_map.cpp
  src/lidar_model.cpp
  src/uwb_model.cpp
  src/wheel_delayed_model.cpp
  src/wheel_model.cpp
  src/degeneracy.cpp
  src/mode_switch.cpp
  src/preprocess.cpp
  src/deskew.cpp
  src/parallel.cpp
  src/wheel_scale.cpp
  src/wheel_slip.cpp
  src/static_initializer.cpp
  src/clock_guard.cpp
  src/imu_integrator.cpp
  src/lidar_updater.cpp
  src/uwb_updater.cpp
  src/uwb_heading.cpp
  src/uwb_reentry.cpp
  src/uwb_zones.cpp
  src/wheel_updater.cpp
  src/divergence_guard.cpp
  src/epoch_result.cpp
  src/epoch_scheduler.cpp
  src/pipeline.cpp)
target_include_directories(liuw_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(liuw_core PUBLIC Eigen3::Eigen Threads::Threads)
if(TBB_FOUND)
  target_link_libraries(liuw_core PRIVATE TBB::tbb)
  target_compile_definitions(liuw_core PRIVATE LIUW_HAVE_TBB=1)
endif()
liuw_set_warnings(liuw_core)
