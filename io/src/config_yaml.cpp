// YAML -> liuw::Config: the YamlReader visits the key table, then the validator checks the rules that join keys.
#include "liuw/io/config_yaml.hpp"

#include <fstream>
#include <sstream>

#include "config_internal.hpp"
#include "config_table.hpp"

namespace liuw::io {

Config parse_config(const std::string& yaml_text, const std::string& source) {
  YamlReader reader(yaml_text, source);
  Config c;
  try {
    detail::visit_config(reader, c);
    reader.finish();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {  // defensive: any yaml-cpp error becomes a ConfigError
    config_fail(source, 0, "", std::string("YAML error: ") + e.what());
  }
  detail::validate_config(c, source, &reader.lines());
  return c;
}

Config load_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read the config file");
  return parse_config(text.str(), path);
}

void save_config(const Config& config, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ConfigError(path + ": cannot open for writing");
  out << to_yaml(config);
  out.flush();
  if (!out) throw ConfigError(path + ": write failed");
}

void validate_config(const Config& config, const std::string& source) {
  detail::validate_config(config, source, nullptr);
}

}  // namespace liuw::io
