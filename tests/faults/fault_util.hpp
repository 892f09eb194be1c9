// Helpers of the end-to-end fault tests: a temporary folder, running the `liuw` binary, simulating a short bag,
// reading trajectory.tum / scans.csv back and comparing with groundtruth.tum.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "liuw/io/writers.hpp"

namespace liuw::faults {

namespace fs = std::filesystem;

/// A temporary folder, removed with everything in it when it goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "liuw_faults_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string liuw_binary() { return std::string(LIUW_BINARY_DIR) + "/apps/liuw"; }

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// Exit status and captured stderr of one command.
struct CmdResult {
  int exit_code = -1;    ///< the process's exit code; -1 when it did not exit normally
  bool signaled = false; ///< killed by a signal (a crash: SIGSEGV, SIGABRT, ...)
  int signal = 0;
  std::string err;       ///< everything written to stderr (and stdout when merged)
  std::string out;
};

/// Runs `args` through /bin/sh with stdout and stderr captured in files of `dir`; `timeout -s KILL` guards
/// against hangs (a hang shows as exit code 137 / signal).
inline CmdResult run_cmd(const std::string& args, const std::string& dir, int timeout_s = 300) {
  static int counter = 0;
  const std::string tag = std::to_string(counter++);
  const std::string out_f = dir + "/cmd_out_" + tag + ".txt", err_f = dir + "/cmd_err_" + tag + ".txt";
  const std::string cmd = "timeout -s KILL " + std::to_string(timeout_s) + " " + args + " >" + out_f + " 2>" + err_f;
  const int st = std::system(cmd.c_str());
  CmdResult r;
  if (WIFEXITED(st)) {
    r.exit_code = WEXITSTATUS(st);
    if (r.exit_code > 128) {  // the shell reports a signalled child as 128 + signal
      r.signaled = true;
      r.signal = r.exit_code - 128;
    }
  } else if (WIFSIGNALED(st)) {
    r.signaled = true;
    r.signal = WTERMSIG(st);
  }
  r.out = slurp(out_f);
  r.err = slurp(err_f);
  return r;
}

/// `liuw run BAG --out OUT [extra] -q`.
inline CmdResult liuw_run(const std::string& bag, const std::string& out, const std::string& extra,
                          const std::string& dir) {
  return run_cmd(liuw_binary() + " run '" + bag + "' --out '" + out + "' -q " + extra, dir);
}

/// Simulates `scenario` (a shipped name or a YAML file) into `out`; fails the test when the simulator fails.
inline void simulate(const std::string& scenario, const std::string& out, const std::string& extra,
                     const std::string& dir) {
  const CmdResult r = run_cmd(liuw_binary() + " sim '" + scenario + "' --out '" + out + "' --quiet " + extra, dir);
  ASSERT_EQ(r.exit_code, 0) << "liuw sim failed:\n" << r.err;
  ASSERT_TRUE(fs::exists(out + "/data.bag"));
}

/// scans.csv as columns by name (text cells).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
  double num(size_t row, const std::string& name) const {
    const int c = col(name);
    if (c < 0) throw std::runtime_error("no column " + name);
    return std::strtod(rows[row][static_cast<size_t>(c)].c_str(), nullptr);
  }
  const std::string& text(size_t row, const std::string& name) const {
    const int c = col(name);
    if (c < 0) throw std::runtime_error("no column " + name);
    return rows[row][static_cast<size_t>(c)];
  }
};

inline std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  cells.push_back(cur);
  return cells;
}

inline Table read_table(const std::string& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
  t.header = split_csv(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    t.rows.push_back(split_csv(line));
  }
  return t;
}

/// True when a cell is a finite number or a non-numeric text cell (mode, event).
inline bool cell_is_nan(const std::string& cell) {
  std::string l;
  for (char c : cell) l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return l.find("nan") != std::string::npos || l.find("inf") != std::string::npos;
}

/// Every cell of every row of scans.csv is free of NaN / Inf and every row has the header's column count.
inline void expect_table_finite(const Table& t) {
  for (size_t i = 0; i < t.rows.size(); ++i) {
    ASSERT_EQ(t.rows[i].size(), t.header.size()) << "scans.csv row " << i + 1 << " has a wrong column count";
    for (size_t c = 0; c < t.rows[i].size(); ++c) {
      if (t.header[c] == "event" || t.header[c] == "mode") continue;
      if (t.header[c] == "wheel_nhc_nis") continue;  // "nan" in an epoch without wheel samples
      ASSERT_FALSE(cell_is_nan(t.rows[i][c])) << "scans.csv row " << i + 1 << " column " << t.header[c] << " = "
                                              << t.rows[i][c];
    }
  }
}

/// Every pose finite, unit quaternion, time stamps strictly increasing.
inline void expect_trajectory_valid(const std::vector<io::TumPose>& traj) {
  for (size_t i = 0; i < traj.size(); ++i) {
    const auto& p = traj[i];
    ASSERT_TRUE(std::isfinite(p.t) && p.p_G_I.allFinite() && p.q_G_I.coeffs().allFinite())
        << "trajectory row " << i + 1 << " is not finite";
    ASSERT_NEAR(p.q_G_I.norm(), 1.0, 1e-3) << "trajectory row " << i + 1;
    if (i > 0) {
      ASSERT_GT(p.t, traj[i - 1].t) << "trajectory row " << i + 1 << " goes back in time";
    }
  }
}

/// Ground truth (200 Hz) position at time t, linearly interpolated; NaN outside its span.
class GroundTruth {
 public:
  explicit GroundTruth(const std::string& tum_path) : poses_(io::read_tum(tum_path)) {}
  Eigen::Vector3d position(double t) const {
    if (poses_.empty() || t < poses_.front().t - 1e-6 || t > poses_.back().t + 1e-6)
      return Eigen::Vector3d::Constant(std::nan(""));
    auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                               [](const io::TumPose& p, double tt) { return p.t < tt; });
    if (it == poses_.begin()) return it->p_G_I;
    if (it == poses_.end()) return poses_.back().p_G_I;
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double f = (b.t - a.t) > 0 ? (t - a.t) / (b.t - a.t) : 0.0;
    return a.p_G_I + f * (b.p_G_I - a.p_G_I);
  }
  double t0() const { return poses_.front().t; }
  double t1() const { return poses_.back().t; }

 private:
  std::vector<io::TumPose> poses_;
};

/// Position error of each estimated pose against the ground truth.
struct ErrorSeries {
  std::vector<double> t, err;
  double mean() const {
    double s = 0;
    for (double e : err) s += e;
    return err.empty() ? std::nan("") : s / static_cast<double>(err.size());
  }
  double max() const { return err.empty() ? std::nan("") : *std::max_element(err.begin(), err.end()); }
  /// Largest error at epochs in [t_begin, t_end] (relative to the data start t0).
  double max_in(double t_begin, double t_end) const {
    double m = 0;
    for (size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t_begin && t[i] <= t_end) m = std::max(m, err[i]);
    return m;
  }
  /// Error of the epoch closest to t (relative to the data start).
  double at(double tt) const {
    size_t best = 0;
    for (size_t i = 0; i < t.size(); ++i)
      if (std::abs(t[i] - tt) < std::abs(t[best] - tt)) best = i;
    return err.empty() ? std::nan("") : err[best];
  }
};

/// Errors with times relative to the ground truth's first stamp (= the scenario's t = 0).
inline ErrorSeries position_errors(const std::vector<io::TumPose>& traj, const GroundTruth& gt) {
  ErrorSeries s;
  for (const auto& p : traj) {
    const Eigen::Vector3d g = gt.position(p.t);
    if (!g.allFinite()) continue;
    s.t.push_back(p.t - gt.t0());
    s.err.push_back((p.p_G_I - g).norm());
  }
  return s;
}

}  // namespace liuw::faults
