// Readers: TUM / KITTI / control points / run folder files, and their errors naming file and line.
#include <gtest/gtest.h>

#include <cmath>

#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/eval/metrics.hpp"
#include "liuw/eval/run_folder.hpp"
#include "liuw/eval/trajectory.hpp"
#include "temp_dir.hpp"

namespace liuw::eval {
namespace {

using test::TempDir;

/// Expects `fn` to throw EvalError whose message contains every string in `parts`.
template <typename Fn>
void expect_error(Fn fn, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no error";
  } catch (const EvalError& e) {
    for (const auto& part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(ReadTum, ParsesPosesAndNormalisesQuaternions) {
  TempDir dir;
  const auto path = dir.write("a.tum", "# t x y z qx qy qz qw\n\n0.0 1 2 3 0 0 0 2\n0.5 4 5 6 0 0 1 1\n");
  const Trajectory t = read_tum(path);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.stamps[1], 0.5);
  EXPECT_EQ(t.poses[1].p_G_I, Eigen::Vector3d(4, 5, 6));
  EXPECT_NEAR((t.poses[0].R_G_I - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  // qz = qw: 90 degrees about z, maps x to y.
  EXPECT_NEAR((t.poses[1].R_G_I * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
}

TEST(ReadTum, ErrorsNameFileAndLine) {
  TempDir dir;
  expect_error([&] { read_tum(dir.path("missing.tum")); }, {"missing.tum", "cannot open"});
  const auto short_line = dir.write("s.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n");
  expect_error([&] { read_tum(short_line); }, {"s.tum:2:", "expected 8", "got 7"});
  const auto bad_number = dir.write("b.tum", "0 0 0 0 0 0 0 1\n\n1 0 zero 0 0 0 0 1\n");
  expect_error([&] { read_tum(bad_number); }, {"b.tum:3:", "zero"});
  const auto one = dir.write("one.tum", "0 0 0 0 0 0 0 1\n");
  expect_error([&] { read_tum(one); }, {"one.tum", "at least 2"});
  const auto backwards = dir.write("r.tum", "1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  expect_error([&] { read_tum(backwards); }, {"r.tum:2:", "not after"});
  const auto zero_q = dir.write("q.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n");
  expect_error([&] { read_tum(zero_q); }, {"q.tum:2:", "quaternion"});
  const auto nan = dir.write("n.tum", "0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n");
  expect_error([&] { read_tum(nan); }, {"n.tum:2:"});
}

TEST(ReadKitti, ParsesRowMajor3x4) {
  TempDir dir;
  const auto path = dir.write("k.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n0 -1 0 4 1 0 0 5 0 0 1 6\n");
  const Trajectory t = read_kitti(path);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_FALSE(t.has_stamps());
  EXPECT_EQ(t.poses[1].p_G_I, Eigen::Vector3d(4, 5, 6));
  EXPECT_DOUBLE_EQ(t.poses[1].R_G_I(0, 1), -1.0);
  EXPECT_DOUBLE_EQ(t.poses[1].R_G_I(1, 0), 1.0);
  const auto bad = dir.write("bad.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 1 0 1 0 2 0 0 1\n");
  expect_error([&] { read_kitti(bad); }, {"bad.txt:2:", "expected 12"});
}

TEST(ReadControlPoints, HeaderAndRows) {
  TempDir dir;
  const auto path = dir.write("cp.csv", "t,x,y,z\n1.5,1,2,3\n2.5,4,5,6\n");
  const auto points = read_control_points(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].line, 3);
  EXPECT_EQ(points[1].p_G, Eigen::Vector3d(4, 5, 6));
  expect_error([&] { read_control_points(dir.write("h.csv", "time,x,y,z\n1,2,3,4\n")); }, {"h.csv:1:", "header"});
  expect_error([&] { read_control_points(dir.write("f.csv", "t,x,y,z\n1,2,3\n")); }, {"f.csv:2:", "4"});
  expect_error([&] { read_control_points(dir.write("e.csv", "t,x,y,z\n")); }, {"e.csv", "no control points"});
}

TEST(FlatJson, ReadsRunInfoAndRejectsNesting) {
  const auto obj = parse_flat_json("{\"label\": \"w/o \\\"UWB\\\"\", \"threshold_p\": 0.05, \"ok\": true, "
                                   "\"gt\": null, \"n\": -1e3}",
                                   "x.json");
  EXPECT_EQ(obj.at("label").text, "w/o \"UWB\"");
  EXPECT_DOUBLE_EQ(obj.at("threshold_p").number, 0.05);
  EXPECT_TRUE(obj.at("ok").boolean);
  EXPECT_EQ(obj.at("gt").kind, JsonValue::Kind::kNull);
  EXPECT_DOUBLE_EQ(obj.at("n").number, -1000.0);
  expect_error([] { parse_flat_json("{\"a\": {\"b\": 1}}", "x.json"); }, {"x.json:1:", "nested"});
  expect_error([] { parse_flat_json("{\"a\": 1,\n \"b\" 2}", "y.json"); }, {"y.json:2:", "expected ':'"});
  expect_error([] { parse_flat_json("{\"a\": 1} tail", "z.json"); }, {"z.json", "after"});
  EXPECT_EQ(json_string("a\"b\\c\n"), "\"a\\\"b\\\\c\\n\"");
  EXPECT_EQ(json_number(0.1), "0.10000000000000001");
  EXPECT_EQ(json_number(std::nan("")), "null");
}

TEST(RunFolder, ScansCsvByHeaderNames) {
  TempDir dir;
  const std::string header =
      "t,mode,x,y,z,qx,qy,qz,qw,var_rx,var_ry,var_rz,var_px,var_py,var_pz,sigma_p_max,sigma_r_max,degen_x,degen_y,"
      "degen_z,degenerate,points_in,points_used,matched,iterations,converged,uwb_ranges_used,uwb_ranges_rejected,"
      "uwb_positions_used,uwb_positions_rejected,wheel_used,wheel_scale,ms_preprocess,ms_update,ms_map,ms_total,"
      "event\n";
  const std::string row = "0.1,LIU,1,2,3,0,0,0,1,0,0,0,0.01,0.02,0.03,0.04,0,1,0,0,0,100,90,80,3,1,4,0,1,0,1,1,"
                          "1,2,3,6,\n";
  const auto path = dir.write("scans.csv", header + row);
  const auto rows = read_scans_csv(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].mode, "LIU");
  EXPECT_DOUBLE_EQ(rows[0].var_pz, 0.03);
  EXPECT_DOUBLE_EQ(rows[0].sigma_p_max, 0.04);
  expect_error([&] { read_scans_csv(dir.write("m.csv", "t,x\n1,2\n")); }, {"m.csv:1:", "missing column"});
  expect_error([&] { read_scans_csv(dir.write("r.csv", header + "0.1,LIU,1,2\n")); }, {"r.csv:2:", "fields"});
  const auto info = read_run_info(dir.write("run_info.json", "{\"label\": \"full\", \"threshold_p\": 0.05}"));
  EXPECT_EQ(info.label, "full");
  EXPECT_DOUBLE_EQ(info.threshold_p, 0.05);
  EXPECT_TRUE(std::isnan(info.p99_ms));
  expect_error([&] { read_run_info(dir.write("nolabel.json", "{\"scans\": 3}")); }, {"nolabel.json", "label"});
  expect_error([&] { read_run_folder(dir.path("nope")); }, {"nope", "not a run folder"});
}

}  // namespace
}  // namespace liuw::eval
