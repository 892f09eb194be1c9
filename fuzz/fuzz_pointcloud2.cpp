// libFuzzer target for decode_pointcloud2 (input layout: fuzz/harness.hpp).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  liuw::fuzz::run_pointcloud2(data, size);
  return 0;
}
