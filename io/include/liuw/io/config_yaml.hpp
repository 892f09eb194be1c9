// YAML <-> liuw::Config. Every key of core/config.hpp is accepted under its section (the key table is
// io/src/config_table.hpp); an unknown key, a value of the wrong type or out of range, or an anchor without a
// position is a ConfigError naming file, key and line.
#pragma once

#include <string>

#include "liuw/core/config.hpp"
#include "liuw/io/yaml_fields.hpp"

namespace liuw::io {

/// Parses YAML text; `source` (a file name) is used in error messages. Missing keys keep their defaults.
Config parse_config(const std::string& yaml_text, const std::string& source = "<config>");
/// Reads and parses a file; a missing or unreadable file is a ConfigError naming it.
Config load_config(const std::string& path);
/// Writes every field (absent optional keys are omitted), so that parse_config(to_yaml(c)) == c.
std::string to_yaml(const Config& config);
void save_config(const Config& config, const std::string& path);
/// Checks ranges and consistency (e.g. uwb.enabled with no anchors); throws ConfigError.
void validate_config(const Config& config, const std::string& source = "<config>");
/// The key reference of docs/config.md (markdown tables generated from the key table, with the defaults).
std::string config_reference_markdown();

}  // namespace liuw::io
