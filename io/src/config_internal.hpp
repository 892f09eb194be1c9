// Shared by the config parser, emitter and validator (not installed).
#pragma once

#include <map>
#include <string>

#include "liuw/core/config.hpp"

namespace liuw::io::detail {

/// Full key path ("uwb.anchors[2].position") -> 1-based line in the source, filled by the parser.
using KeyLines = std::map<std::string, int>;

/// Throws ConfigError "<source>:<line>: <key>: <why>" (the line is omitted when unknown, i.e. <= 0).
[[noreturn]] void config_fail(const std::string& source, int line, const std::string& key, const std::string& why);

/// validate_config with the lines of the parsed text, so that range errors name the line too.
void validate_config(const Config& config, const std::string& source, const KeyLines* lines);

}  // namespace liuw::io::detail
