// libFuzzer target (input layout: fuzz/harness.hpp).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  liuw::fuzz::run_rosbag2(data, size);
  return 0;
}
