// libFuzzer target for parse_config (input: YAML text).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  liuw::fuzz::run_config(data, size);
  return 0;
}
