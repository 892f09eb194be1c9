// Builds without ROS1 (-DLIUW_BUILD_ROS=OFF): ROS1 bags are recognised and refused with what to do instead.
#include "container.hpp"
#include "message_sink.hpp"

namespace liuw::io::detail {
namespace {

[[noreturn]] void refuse(const std::string& path) {
  throw BagError(path +
                 ": a ROS1 bag, and this liuw was built without ROS1 (-DLIUW_BUILD_ROS=OFF): rebuild it "
                 "with the ROS1 packages of scripts/install-deps.sh, or convert the bag to MCAP (`mcap "
                 "convert in.bag out.mcap`) or to a ROS 2 bag");
}

}  // namespace

bool ros1_built_in() {
  return false;
}
std::unique_ptr<SensorWriter> open_ros1_writer(const std::string& path, const WriterOptions&) {
  throw BagWriteError(path +
                      ": writing a ROS1 bag needs a liuw built with ROS1 (this one has -DLIUW_BUILD_ROS=OFF); "
                      "write MCAP or db3 instead");
}
std::unique_ptr<Container> open_ros1(const std::string& path) {
  refuse(path);
}
std::unique_ptr<Source> open_ros1_source(const std::string& path, const TopicsConfig&, const LidarConfig&) {
  refuse(path);
}

}  // namespace liuw::io::detail
