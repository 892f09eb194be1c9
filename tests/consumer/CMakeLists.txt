# A project that uses an installed liuw through find_package (scripts/test.sh builds it against the install of the
# ROS-free build): the core filter and io's config, MCAP writer and reader, nothing else.
cmake_minimum_required(VERSION 3.16)
project(liuw_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(liuw 0.1 REQUIRED)
message(STATUS "liuw ${liuw_VERSION} from ${liuw_DIR} (ROS1 in liuw::io: ${liuw_WITH_ROS1})")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE liuw::core liuw::io)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
