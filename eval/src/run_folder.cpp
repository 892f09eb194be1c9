#include "liuw/eval/run_folder.hpp"

#include <filesystem>
#include <limits>
#include <map>

#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/eval/text_lines.hpp"

namespace liuw::eval {
namespace fs = std::filesystem;
namespace {

using JsonObject = std::map<std::string, JsonValue>;

std::string get_string(const JsonObject& obj, const std::string& key, const std::string& path, bool required) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->second.kind == JsonValue::Kind::kNull) {
    if (required) throw EvalError(where(path, 0, "missing key \"" + key + "\""));
    return "";
  }
  if (it->second.kind != JsonValue::Kind::kString) {
    throw EvalError(where(path, 0, "key \"" + key + "\" must be a string"));
  }
  return it->second.text;
}

double get_number(const JsonObject& obj, const std::string& key, const std::string& path) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->second.kind == JsonValue::Kind::kNull) return std::numeric_limits<double>::quiet_NaN();
  if (it->second.kind != JsonValue::Kind::kNumber) {
    throw EvalError(where(path, 0, "key \"" + key + "\" must be a number"));
  }
  return it->second.number;
}

}  // namespace

RunInfo read_run_info(const std::string& path) {
  const JsonObject obj = read_flat_json(path);
  RunInfo info;
  info.label = get_string(obj, "label", path, true);
  info.bag = get_string(obj, "bag", path, false);
  info.config = get_string(obj, "config", path, false);
  info.groundtruth = get_string(obj, "groundtruth", path, false);
  info.control_points = get_string(obj, "control_points", path, false);
  info.threshold_p = get_number(obj, "threshold_p", path);
  info.threshold_r = get_number(obj, "threshold_r", path);
  info.scans = get_number(obj, "scans", path);
  info.median_ms = get_number(obj, "median_ms", path);
  info.p99_ms = get_number(obj, "p99_ms", path);
  info.realtime_factor = get_number(obj, "realtime_factor", path);
  info.t0 = get_number(obj, "t0", path);
  info.start = get_number(obj, "start", path);
  info.duration = get_number(obj, "duration", path);
  info.frame = get_string(obj, "frame", path, false);
  return info;
}

std::vector<ScanRow> read_scans_csv(const std::string& path) {
  CsvReader csv(path, "scans CSV");
  const char* numeric[] = {"t", "x", "y", "z", "var_px", "var_py", "var_pz", "sigma_p_max"};
  std::vector<std::size_t> idx;
  for (const char* name : numeric) idx.push_back(csv.column(name));
  const std::size_t mode_idx = csv.column("mode");
  std::vector<ScanRow> rows;
  std::vector<std::string> fields;
  while (csv.next(fields)) {
    double v[8];
    for (std::size_t k = 0; k < idx.size(); ++k) v[k] = csv.number(fields, idx[k]);
    rows.push_back(ScanRow{v[0], trim(fields[mode_idx]), v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
  }
  if (rows.empty()) throw EvalError(where(path, 0, "no scan rows"));
  return rows;
}

RunFolder read_run_folder(const std::string& dir) {
  if (!fs::is_directory(dir)) throw EvalError(where(dir, 0, "not a run folder (no such directory)"));
  RunFolder run;
  run.dir = dir;
  run.info = read_run_info((fs::path(dir) / "run_info.json").string());
  run.trajectory = read_tum((fs::path(dir) / "trajectory.tum").string());
  run.scans = read_scans_csv((fs::path(dir) / "scans.csv").string());
  return run;
}

std::string resolve_run_path(const std::string& path, const std::string& run_dir) {
  if (path.empty()) return path;
  const fs::path p(path);
  if (p.is_absolute() || fs::exists(p)) return path;
  return (fs::path(run_dir) / p).string();
}

}  // namespace liuw::eval
