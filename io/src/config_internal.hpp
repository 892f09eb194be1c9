// Shared by the config parser, emitter and validator (not installed).
#pragma once

#include <string>

#include "liuw/core/config.hpp"
#include "liuw/io/yaml_fields.hpp"

namespace liuw::io::detail {

/// validate_config with the lines of the parsed text, so that range errors name the line too.
void validate_config(const Config& config, const std::string& source, const KeyLines* lines);

}  // namespace liuw::io::detail
