file(GLOB LIUW_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(liuw_sim ${LIUW_SIM_SOURCES})
target_include_directories(liuw_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(liuw_sim PUBLIC liuw_core liuw_io PRIVATE yaml-cpp Threads::Threads)
target_compile_definitions(liuw_sim PRIVATE LIUW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
liuw_set_warnings(liuw_sim)
# Shipped scenarios, found by `liuw sim NAME` at <prefix>/share/liuw/scenarios after installation.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION share/liuw/scenarios FILES_MATCHING PATTERN "*.yaml")
