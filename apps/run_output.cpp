#include "run_output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>

#include "liuw/eval/json_text.hpp"
#include "run_common.hpp"

namespace liuw::apps {
namespace {

namespace fs = std::filesystem;

const std::string& make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::FileError("cannot create the output folder '" + dir + "': " + ec.message());
  return dir;
}

std::string fixed6(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

std::vector<std::string> scan_row(const EpochResult& r, double t0) {
  using C = io::CsvWriter;
  std::vector<std::string> row = {
      fixed6(r.t), std::isnan(t0) ? std::string("nan") : fixed6(r.t - t0), to_string(r.mode),
      C::cell(r.p_G_I.x()), C::cell(r.p_G_I.y()), C::cell(r.p_G_I.z()),
      C::cell(r.q_G_I.x()), C::cell(r.q_G_I.y()), C::cell(r.q_G_I.z()), C::cell(r.q_G_I.w()),
      C::cell(r.pose_cov(0, 0)), C::cell(r.pose_cov(1, 1)), C::cell(r.pose_cov(2, 2)),
      C::cell(r.pose_cov(3, 3)), C::cell(r.pose_cov(4, 4)), C::cell(r.pose_cov(5, 5)),
      C::cell(r.sigma_p_max), C::cell(r.sigma_r_max), C::cell(r.degenerate_dir_p.x()),
      C::cell(r.degenerate_dir_p.y()), C::cell(r.degenerate_dir_p.z()), r.degenerate ? "1" : "0",
      std::to_string(r.points_in), std::to_string(r.points_used), std::to_string(r.matched),
      std::to_string(r.iterations), r.converged ? "1" : "0", std::to_string(r.uwb_ranges_used),
      std::to_string(r.uwb_ranges_rejected), std::to_string(r.uwb_positions_used),
      std::to_string(r.uwb_positions_rejected), std::to_string(r.wheel_used), C::cell(r.wheel_scale),
      C::cell(r.ms_preprocess), C::cell(r.ms_update), C::cell(r.ms_map), C::cell(r.ms_total), r.event};
  // The upper triangle of the pose covariance off the diagonal (cov_<a>_<b>; the variances are the var_* columns).
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) row.push_back(C::cell(r.pose_cov(i, j)));
  // The upper triangle of the scan's LiDAR translation information in G (info_<a><b>).
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) row.push_back(C::cell(r.lidar_info_p_G(i, j)));
  row.push_back(C::cell(r.wheel_nhc_nis));  // the wheel's NHC innovation monitor ("nan" without wheel samples)
  row.push_back(std::to_string(r.uwb_zone));  // the UWB zone the mode was chosen in (0: none)
  row.push_back(r.heading_known ? "1" : "0");
  return row;
}

/// Writes `text` to `path` through `path`.tmp and a rename (atomic on POSIX file systems).
void replace_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw io::FileError(tmp + ": cannot create the file");
    out << text;
    out.flush();
    if (!out) throw io::FileError(tmp + ": write failed (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw io::FileError(path + ": cannot replace it with " + tmp + ": " + ec.message());
}

}  // namespace

const std::vector<std::string>& scan_columns() {
  static const std::vector<std::string> columns = {
      "t", "t_rel", "mode", "x", "y", "z", "qx", "qy", "qz", "qw", "var_rx", "var_ry", "var_rz", "var_px",
      "var_py", "var_pz", "sigma_p_max", "sigma_r_max", "degen_x", "degen_y", "degen_z", "degenerate",
      "points_in", "points_used", "matched", "iterations", "converged", "uwb_ranges_used", "uwb_ranges_rejected",
      "uwb_positions_used", "uwb_positions_rejected", "wheel_used", "wheel_scale", "ms_preprocess", "ms_update",
      "ms_map", "ms_total", "event", "cov_rx_ry", "cov_rx_rz", "cov_rx_px", "cov_rx_py", "cov_rx_pz",
      "cov_ry_rz", "cov_ry_px", "cov_ry_py", "cov_ry_pz", "cov_rz_px", "cov_rz_py", "cov_rz_pz", "cov_px_py",
      "cov_px_pz", "cov_py_pz", "info_xx", "info_xy", "info_xz", "info_yy", "info_yz", "info_zz", "wheel_nhc_nis", "uwb_zone", "heading_known"};
  return columns;
}

RunOutput::RunOutput(const std::string& dir, RunDescription description, double map_resolution, bool write_map)
    : dir_(make_dir(dir)),
      description_(std::move(description)),
      write_map_(write_map),
      tum_((fs::path(dir) / "trajectory.tum").string()),
      csv_((fs::path(dir) / "scans.csv").string(), scan_columns()),
      map_(map_resolution, write_map ? (fs::path(dir) / "map.pcd").string() : std::string()) {}

bool RunOutput::add(const EpochResult& result, const std::vector<Eigen::Vector3f>& scan_G) {
  tum_.write(result.t, result.p_G_I, result.q_G_I);
  csv_.write_row(scan_row(result, description_.t0));
  if (result.has_lidar) ms_.push_back(result.ms_total);
  if (write_map_ && result.has_lidar) map_.add(scan_G);
  if (epochs_ == 0) t_first_ = result.t;
  t_last_ = result.t;
  ++epochs_;
  if (!changes_.empty() && changes_.back().mode == result.mode) return false;
  changes_.push_back({result.t, result.mode, result.p_G_I});
  return true;
}

double RunOutput::median_ms() const { return percentile(ms_, 0.5); }
double RunOutput::p99_ms() const { return percentile(ms_, 0.99); }

void RunOutput::save(double wall_s, double data_s, bool completed) {
  if (write_map_) map_.save();
  using eval::json_number;
  using eval::json_string;
  const RunDescription& d = description_;
  std::ostringstream js;
  js << "{\n  \"label\": " << json_string(d.label) << ",\n  \"source\": " << json_string(d.source)
     << ",\n  \"bag\": " << json_string(d.bag) << ",\n  \"config\": " << json_string(d.config)
     << ",\n  \"groundtruth\": " << json_string(d.groundtruth)
     << ",\n  \"control_points\": " << json_string(d.control_points)
     << ",\n  \"threshold_p\": " << json_number(d.threshold_p) << ",\n  \"threshold_r\": " << json_number(d.threshold_r)
     << ",\n  \"t0\": " << json_number(d.t0) << ",\n  \"start\": " << json_number(d.start)
     << ",\n  \"duration\": " << json_number(d.duration) << ",\n  \"frame\": " << json_string(d.frame)
     << ",\n  \"t_first\": " << json_number(t_first_) << ",\n  \"t_last\": " << json_number(t_last_)
     << ",\n  \"scans\": " << scans() << ",\n  \"epochs\": " << epochs_
     << ",\n  \"map_points\": " << (write_map_ ? map_points() : 0) << ",\n  \"median_ms\": " << json_number(median_ms())
     << ",\n  \"p99_ms\": " << json_number(p99_ms())
     << ",\n  \"realtime_factor\": " << json_number(wall_s > 0.0 ? data_s / wall_s : 0.0)
     << ",\n  \"wall_s\": " << json_number(wall_s) << ",\n  \"threads\": " << d.threads
     << ",\n  \"completed\": " << (completed ? "true" : "false") << "\n}\n";
  replace_file((fs::path(dir_) / "run_info.json").string(), js.str());
}

std::string frame_of(const Config& config) {
  return config.init.p_G_I.has_value() || (config.uwb.enabled && !config.uwb.anchors.empty()) ? "G" : "local";
}

std::string rel_time(double t, double t0, int decimals) {
  char buf[64];
  if (std::isnan(t0)) {
    std::snprintf(buf, sizeof buf, "%.6f", t);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, t - t0);
  }
  return buf;
}

}  // namespace liuw::apps
