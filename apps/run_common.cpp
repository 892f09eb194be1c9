#include "run_common.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>

#include "liuw/io/config_yaml.hpp"

namespace liuw::apps {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())) - 1));
  return v[i];
}

std::string bag_sibling(const std::string& bag, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(bag).parent_path() / name;
  return fs::exists(p) ? fs::absolute(p).string() : std::string();
}

bool load_run_config(const std::string& path, const char* command, const std::function<void(Config&)>& adjust,
                     Config& cfg) {
  try {
    cfg = io::load_config(path);
    if (adjust) adjust(cfg);
    io::validate_config(cfg, path);
  } catch (const std::exception& e) {
    std::cerr << "liuw " << command << ": error: " << e.what() << "\n";
    return false;
  }
  if (!cfg.uwb.enabled) {
    cfg.topics.uwb_range.clear();
    cfg.topics.uwb_position.clear();
  }
  if (!cfg.wheel.enabled) cfg.topics.wheel.clear();
  return true;
}

}  // namespace liuw::apps
