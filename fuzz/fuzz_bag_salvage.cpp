// libFuzzer target for the reader of bags without an index (input layout: fuzz/harness.hpp).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  liuw::fuzz::run_bag_salvage(data, size);
  return 0;
}
