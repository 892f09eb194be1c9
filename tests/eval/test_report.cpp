// `liuw report` end-to-end on two hand-made run folders: report.md with the right numbers, plot data, PNGs.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "liuw/eval/report.hpp"
#include "temp_dir.hpp"

namespace liuw::eval {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

const char* kScansHeader =
    "t,mode,x,y,z,qx,qy,qz,qw,var_rx,var_ry,var_rz,var_px,var_py,var_pz,sigma_p_max,sigma_r_max,degen_x,degen_y,"
    "degen_z,degenerate,points_in,points_used,matched,iterations,converged,uwb_ranges_used,uwb_ranges_rejected,"
    "uwb_positions_used,uwb_positions_rejected,wheel_used,wheel_scale,ms_preprocess,ms_update,ms_map,ms_total,"
    "event\n";

/// kScansHeader with the 15 cov_* columns of today's scans.csv before `event`.
std::string covariance_header() {
  const char* axes[] = {"rx", "ry", "rz", "px", "py", "pz"};
  std::string header(kScansHeader);
  header.erase(header.size() - std::string("event\n").size());
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) header += std::string("cov_") + axes[i] + "_" + axes[j] + ",";
  return header + "event\n";
}

/// A run moving at 1 m/s along x, 10 Hz for 4 s, offset from the ground truth by (0, dy, 0).
void write_run(const TempDir& dir, const std::string& name, const std::string& label, double dy) {
  std::ostringstream tum, scans;
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.1 * i;
    const char* mode = t < 1.0 ? "INIT" : (t < 2.0 ? "LIU" : (t < 3.0 ? "LIO" : "LIW"));
    tum << t << ' ' << t << ' ' << dy << " 0 0 0 0 1\n";
    scans << t << ',' << mode << ',' << t << ',' << dy << ",0,0,0,0,1,1e-4,1e-4,1e-4," << 1e-3 * (i + 1)
          << ",1e-3," << 1e-4 * (i + 1) << ",0.01,0.001,1,0,0,0,1000,900,800,3,1,4,0,1,0,1,1,1,2,3,6,\n";
  }
  dir.write(name + "/trajectory.tum", tum.str());
  dir.write(name + "/scans.csv", std::string(kScansHeader) + scans.str());
  dir.write(name + "/run_info.json",
            "{\"label\": \"" + label + "\", \"bag\": \"data.bag\", \"config\": \"c.yaml\", \"groundtruth\": \"" +
                dir.path("sim/groundtruth.tum") + "\", \"control_points\": \"" + dir.path("sim/control_points.csv") +
                "\", \"threshold_p\": 0.05, \"threshold_r\": 0.05, \"scans\": 41, \"median_ms\": 12.5, "
                "\"p99_ms\": 30.25, \"realtime_factor\": 4.0}");
}

void write_ground_truth(const TempDir& dir) {
  std::ostringstream gt;
  for (int i = 0; i <= 800; ++i) gt << 0.005 * i << ' ' << 0.005 * i << " 0 0 0 0 0 1\n";  // 200 Hz
  dir.write("sim/groundtruth.tum", gt.str());
  dir.write("sim/control_points.csv", "t,x,y,z\n0.5,0.5,0,0\n1.25,1.25,0,0\n3.5,3.5,0,0\n");
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool have_matplotlib() { return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0; }

ReportOptions two_runs(const TempDir& dir) {
  write_ground_truth(dir);
  write_run(dir, "out/full", "full", 0.5);
  write_run(dir, "out/wo_wheel", "w/o wheel", 2.0);
  ReportOptions o;
  o.run_dirs = {dir.path("out/full"), dir.path("out/wo_wheel")};
  o.script = std::string(LIUW_SOURCE_DIR) + "/scripts/report.py";
  return o;
}

TEST(Report, TableWithClosedFormNumbersAndDataFiles) {
  TempDir dir;
  ReportOptions o = two_runs(dir);
  o.figures = false;
  std::ostringstream out, err;
  ASSERT_EQ(run_report(o, out, err), 0) << err.str();
  const std::string report_dir = dir.path("out/report");  // default: next to the first run folder
  const std::string md = read_all(report_dir + "/report.md");
  // 3 control points, each 0.5 m (full) or 2 m (w/o wheel) off: TotalErr 1.5 / 6, AvgErr 0.5 / 2.
  EXPECT_NE(md.find("| full | 1.500 | 0.500 | 0.500 | 0.500 | 12.50 | 30.25 | 41 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| w/o wheel | 6.000 | 2.000 | 2.000 | 2.000 | 12.50 | 30.25 | 41 |"), std::string::npos) << md;
  for (const char* f : {"index.json", "run_0.csv", "run_1.csv", "gt_0.csv", "points_0.csv"}) {
    EXPECT_TRUE(fs::exists(report_dir + "/data/" + f)) << f;
  }
  EXPECT_FALSE(fs::exists(report_dir + "/data/gt_1.csv"));  // the shared ground truth is written once
  const std::string index = read_all(report_dir + "/data/index.json");
  EXPECT_NE(index.find("\"label\": \"w/o wheel\""), std::string::npos) << index;
  // Distance along the tunnel comes from the ground truth's path: 1 m/s, so dist = t.
  const std::string series = read_all(report_dir + "/data/run_0.csv");
  EXPECT_NE(series.find("\n2,2,0.5,0,"), std::string::npos) << series.substr(0, 400);
}

// A run with the full pose covariance (scans.csv of today's liuw run) gets its consistency series: error and sigma
// per axis against the closed form (1 m/s along x of G, 0.5 m to the side, sigma from var_*), and the figure.
TEST(Report, ConsistencySeriesAndFigure) {
  TempDir dir;
  write_ground_truth(dir);
  const std::string header = covariance_header();
  std::ostringstream tum, scans;
  for (int i = 10; i <= 40; ++i) {
    const double t = 0.1 * i;
    tum << t << ' ' << t << " 0.5 0 0 0 0 1\n";
    // the 36 columns of kScansHeader before event (var_p = 0.04, 0.09, 0.16), 15 covariances of 0, empty event
    scans << t << ",LIO," << t << ",0.5,0,0,0,0,1,1e-4,1e-4,1e-4,0.04,0.09,0.16,0.01,0.001,1,0,0,0,1000,900,800,3,1,4,0,"
          << "1,0,1,1,1,2,3,6,";
    for (int c = 0; c < 15; ++c) scans << "0,";
    scans << "\n";
  }
  dir.write("out/full/trajectory.tum", tum.str());
  dir.write("out/full/scans.csv", header + scans.str());
  dir.write("out/full/run_info.json", "{\"label\": \"full\", \"groundtruth\": \"" + dir.path("sim/groundtruth.tum") + "\"}");
  write_run(dir, "out/old", "old", 0.5);  // no cov_* columns: no series, no error
  ReportOptions o;
  o.run_dirs = {dir.path("out/full"), dir.path("out/old")};
  o.script = std::string(LIUW_SOURCE_DIR) + "/scripts/report.py";
  o.figures = have_matplotlib();
  std::ostringstream out, err;
  ASSERT_EQ(run_report(o, out, err), 0) << err.str();
  const std::string data = dir.path("out/report/data/");
  ASSERT_TRUE(fs::exists(data + "consistency_0.csv"));
  EXPECT_FALSE(fs::exists(data + "consistency_1.csv"));
  EXPECT_NE(read_all(data + "index.json").find("\"consistency\": \"consistency_0.csv\""), std::string::npos);
  std::istringstream csv(read_all(data + "consistency_0.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,e_along,s_along,e_lateral,s_lateral,e_vertical,s_vertical,e_roll,s_roll,e_pitch,s_pitch,e_yaw,"
                  "s_yaw,e_x,s_x,e_y,s_y,e_z,s_z,mode");
  int rows_read = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) v.push_back(std::atof(c.c_str()));
    ASSERT_GE(v.size(), 19u) << line;
    EXPECT_NEAR(v[1], 0.0, 1e-9) << line;               // along: on time
    EXPECT_NEAR(std::abs(v[3]), 0.5, 1e-9) << line;     // lateral: the offset
    EXPECT_NEAR(v[2], 0.2, 1e-9) << line;               // sigma along x = sqrt(0.04)
    EXPECT_NEAR(v[4], 0.3, 1e-9) << line;               // sigma lateral = sqrt(0.09)
    EXPECT_NEAR(v[6], 0.4, 1e-9) << line;               // sigma vertical = sqrt(0.16)
    EXPECT_NEAR(v[8], 0.01, 1e-9) << line;              // roll sigma = sqrt(1e-4)
    EXPECT_NEAR(v[13], 0.0, 1e-9) << line;              // G's x: on time
    EXPECT_NEAR(v[14], 0.2, 1e-9) << line;              // sigma x = sqrt(0.04)
    EXPECT_NEAR(std::abs(v[15]), 0.5, 1e-9) << line;    // G's y: the offset
    EXPECT_NEAR(v[16], 0.3, 1e-9) << line;              // sigma y = sqrt(0.09)
    EXPECT_NEAR(v[18], 0.4, 1e-9) << line;              // sigma z = sqrt(0.16)
    ++rows_read;
  }
  EXPECT_EQ(rows_read, 31);
  if (o.figures) {
    const std::string fig = dir.path("out/report/fig_consistency.png");
    ASSERT_TRUE(fs::exists(fig));
    EXPECT_EQ(read_all(fig).substr(1, 3), "PNG");
    EXPECT_NE(read_all(dir.path("out/report/report.md")).find("](fig_consistency.png)"), std::string::npos);
  }
}

// A scans.csv with the covariance columns but a broken row is an error naming the file and line, not a
// consistency figure silently left out (only folders without the columns are skipped).
TEST(Report, ABrokenCovarianceRowIsAnErrorNotAMissingFigure) {
  TempDir dir;
  write_ground_truth(dir);
  const std::string header = covariance_header();
  std::ostringstream tum, scans;
  for (int i = 10; i <= 20; ++i) {
    const double t = 0.1 * i;
    tum << t << ' ' << t << " 0.5 0 0 0 0 1\n";
    scans << t << ",LIO," << t << ",0.5,0,0,0,0,1,1e-4,1e-4,1e-4,0.04,0.09,0.16,0.01,0.001,1,0,0,0,1000,900,800,3,1,4,0,"
          << "1,0,1,1,1,2,3,6,";
    for (int c = 0; c < 15; ++c) scans << (i == 15 && c == 7 ? "oops," : "0,");
    scans << "\n";
  }
  dir.write("out/full/trajectory.tum", tum.str());
  dir.write("out/full/scans.csv", header + scans.str());
  dir.write("out/full/run_info.json", "{\"label\": \"full\", \"groundtruth\": \"" + dir.path("sim/groundtruth.tum") + "\"}");
  ReportOptions o;
  o.run_dirs = {dir.path("out/full")};
  o.script = std::string(LIUW_SOURCE_DIR) + "/scripts/report.py";
  o.figures = false;
  std::ostringstream out, err;
  EXPECT_NE(run_report(o, out, err), 0);
  EXPECT_NE(err.str().find("scans.csv"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find(":7"), std::string::npos) << "the line of the broken row: " << err.str();
}

TEST(Report, FiguresArePngFiles) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  TempDir dir;
  ReportOptions o = two_runs(dir);
  o.out_dir = dir.path("custom_report");
  std::ostringstream out, err;
  ASSERT_EQ(run_report(o, out, err), 0) << err.str();
  for (const char* f : {"fig_xz_time.png", "fig_covariance.png", "fig_top_view.png", "fig_modes.png"}) {
    const std::string path = o.out_dir + "/" + f;
    ASSERT_TRUE(fs::exists(path)) << f;
    EXPECT_EQ(read_all(path).substr(1, 3), "PNG") << f;
    EXPECT_NE(read_all(o.out_dir + "/report.md").find(std::string("](") + f + ")"), std::string::npos) << f;
  }
}

TEST(Report, OverridesAndProblemsAreVisible) {
  TempDir dir;
  ReportOptions o = two_runs(dir);
  o.figures = false;
  // The runs cover 0 .. 4 s: the point at 9 s is cut (and listed), the one at 1 s is 0.5 m off.
  o.points_path = dir.write("late.csv", "t,x,y,z\n1.0,1,0,0\n9.0,9,0,0\n");
  std::ostringstream out, err;
  ASSERT_EQ(run_report(o, out, err), 0) << err.str();
  std::string md = read_all(dir.path("out/report/report.md"));
  EXPECT_NE(md.find("| full | 0.500 | 0.500 | 0.500 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Control points outside a run's time span (cut, not in its TotalErr / AvgErr):\n- full: 1 of 2\n"),
            std::string::npos)
      << md;
  // No point within a run: the cells stay empty and the reason is listed.
  o.points_path = dir.write("later.csv", "t,x,y,z\n8.0,1,0,0\n9.0,9,0,0\n");
  ASSERT_EQ(run_report(o, out, err), 0) << err.str();
  md = read_all(dir.path("out/report/report.md"));
  EXPECT_NE(md.find("| full | – | – | 0.500 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Not computed:\n- full: TotalErr/AvgErr: "), std::string::npos) << md;
}

/// A binary PCD of x y z float32 (the layout liuw writes), written here byte by byte.
void write_pcd(const std::string& path, const std::vector<std::array<float, 3>>& points) {
  std::ofstream out(path, std::ios::binary);
  out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << points.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size() << "\nDATA binary\n";
  for (const auto& p : points) out.write(reinterpret_cast<const char*>(p.data()), 12);
}

// Plot data for the map figure and relative times: index.json carries each run's t0 and span, its map.pcd, and
// the UWB layout the caller read from its config; the map figure is drawn and listed in report.md.
TEST(Report, MapFigureWithAnchorsZonesAndRelativeTimes) {
  TempDir dir;
  ReportOptions o = two_runs(dir);
  // A tunnel of points around the runs' path (x 0 .. 4 m, walls at y = +-2, floor and roof).
  std::vector<std::array<float, 3>> map;
  for (int i = 0; i <= 40; ++i) {
    const float x = 0.1f * static_cast<float>(i);
    for (const float y : {-2.0f, 2.0f}) map.push_back({x, y, 0.5f});
    for (const float z : {-1.0f, 2.5f}) map.push_back({x, 0.0f, z});
  }
  write_pcd(dir.path("out/full/map.pcd"), map);
  std::string info = read_all(dir.path("out/full/run_info.json"));
  info.insert(info.rfind('}'), ", \"t0\": -1.5, \"start\": 2, \"duration\": 3");
  dir.write("out/full/run_info.json", info);
  o.uwb_layout = [&](const std::string& config) {
    EXPECT_TRUE(config == dir.path("out/full/c.yaml") || config == dir.path("out/wo_wheel/c.yaml"))
        << config;  // resolved in the run folder
    UwbLayout layout;
    layout.anchors = {{7, Eigen::Vector3d(1.0, 1.5, 2.0)}, {8, Eigen::Vector3d(3.0, -1.5, 2.0)}};
    layout.zones = {{Eigen::Vector3d(2.0, 0.0, 2.0), 3.0}};
    return layout;
  };
  dir.write("out/full/c.yaml", "# the layout comes from the callback\n");
  dir.write("out/wo_wheel/c.yaml", "# the layout comes from the callback\n");
  o.figures = have_matplotlib();
  std::ostringstream out, err;
  ASSERT_EQ(run_report(o, out, err), 0) << err.str();
  const std::string index = read_all(dir.path("out/report/data/index.json"));
  EXPECT_NE(index.find("\"t0\": -1.5, \"t_first\": 0, \"t_last\": 4"), std::string::npos) << index;
  EXPECT_NE(index.find("\"t0\": 0,"), std::string::npos) << index;  // no t0 in run_info.json: the first scan
  EXPECT_NE(index.find("\"map\": \"" + fs::absolute(dir.path("out/full/map.pcd")).string() + "\""), std::string::npos)
      << index;
  EXPECT_NE(index.find("\"map\": \"\""), std::string::npos) << index;  // w/o wheel has no map.pcd
  EXPECT_NE(index.find("\"anchors\": [{\"id\": 7, \"p_G\": [1, 1.5, 2]}, {\"id\": 8, \"p_G\": [3, -1.5, 2]}], "
                       "\"zones\": [{\"center\": [2, 0, 2], \"radius\": 3}]"),
            std::string::npos)
      << index;
  const std::string md = read_all(dir.path("out/report/report.md"));
  EXPECT_NE(md.find("times in seconds after t0 = -1.500000000 (its first message), window from 2 s for 3 s"),
            std::string::npos)
      << md;
  if (!o.figures) GTEST_SKIP() << "no matplotlib: figures not drawn";
  EXPECT_EQ(read_all(dir.path("out/report/fig_map_0.png")).substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(dir.path("out/report/fig_map_1.png")));
  EXPECT_NE(md.find("](fig_map_0.png)"), std::string::npos) << md;
  EXPECT_NE(md.find("Map of full (map.pcd)"), std::string::npos) << md;
}

TEST(Report, ErrorsGiveExitCode1) {
  TempDir dir;
  ReportOptions o = two_runs(dir);
  std::ostringstream out, err;
  o.run_dirs.push_back(dir.path("out/missing"));
  EXPECT_EQ(run_report(o, out, err), 1);
  EXPECT_NE(err.str().find("missing"), std::string::npos) << err.str();

  o.run_dirs.pop_back();
  o.python = dir.path("no-such-python");
  err.str("");
  EXPECT_EQ(run_report(o, out, err), 1);
  EXPECT_NE(err.str().find("figure script"), std::string::npos) << err.str();
  EXPECT_TRUE(fs::exists(dir.path("out/report/report.md")));  // the table is still written

  fs::remove(dir.path("out/full/scans.csv"));
  err.str("");
  EXPECT_EQ(run_report(o, out, err), 1);
  EXPECT_NE(err.str().find("scans.csv"), std::string::npos) << err.str();
}

TEST(Report, FindsTheScriptInTheSourceTree) {
  EXPECT_EQ(find_report_script(LIUW_SOURCE_DIR), fs::path(std::string(LIUW_SOURCE_DIR) + "/scripts/report.py")
                                                     .lexically_normal()
                                                     .string());
  EXPECT_EQ(default_report_dir({"/a/b/run1/"}), "/a/b/report");
  EXPECT_EQ(default_report_dir({"/a/b/run1"}), "/a/b/report");
}

}  // namespace
}  // namespace liuw::eval
