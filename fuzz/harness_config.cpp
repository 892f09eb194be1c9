// Fuzz harness: YAML text -> parse_config; an accepted config must validate and round-trip exactly.
#include <cstdlib>
#include <string>

#include "harness.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::fuzz {

void run_config(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Config config;
  try {
    config = io::parse_config(text, "fuzz.yaml");
  } catch (const io::ConfigError&) {
    return;  // a clean rejection
  }
  try {
    io::validate_config(config);
    const std::string yaml = io::to_yaml(config);
    if (io::to_yaml(io::parse_config(yaml, "roundtrip.yaml")) != yaml) std::abort();
  } catch (const io::ConfigError&) {
    std::abort();  // an accepted config must stay accepted
  }
}

}  // namespace liuw::fuzz
