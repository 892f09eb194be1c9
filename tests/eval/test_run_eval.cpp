// run_eval end-to-end on small files: table and JSON output, exit codes, and bad-input messages.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "liuw/eval/json_text.hpp"
#include "liuw/eval/run_eval.hpp"
#include "temp_dir.hpp"

namespace liuw::eval {
namespace {

using test::TempDir;

/// gt along x at 1 m/s, 100 Hz for 2 s; est = gt + (0, 0.3, 0.4) at 10 Hz with 3 ms time offset.
struct Files {
  TempDir dir;
  std::string gt, est, points;
  Files() {
    std::ostringstream g, e;
    for (int i = 0; i <= 200; ++i) g << i * 0.01 << ' ' << i * 0.01 << " 0 0 0 0 0 1\n";
    for (int i = 0; i <= 20; ++i) e << i * 0.1 + 0.003 << ' ' << i * 0.1 + 0.003 << " 0.3 0.4 0 0 0 1\n";
    gt = dir.write("gt.tum", g.str());
    est = dir.write("est.tum", e.str());
    // At t = 1.0 the estimate is at x = 1.0 (interpolated): errors 0.5 and |(0.6, 0.3, 0.4) - 0| ...
    points = dir.write("cp.csv", "t,x,y,z\n1.0,1.0,0,0\n1.5,1.5,0.3,1.6\n");
  }
};

TEST(RunEval, JsonObjectWithClosedFormValues) {
  Files f;
  EvalOptions o;
  o.est_path = f.est;
  o.gt_path = f.gt;
  o.points_path = f.points;
  o.json = true;
  std::ostringstream out, err;
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  const std::string json = out.str();
  // The estimate's x equals its own stamp, the gt's nearest stamp differs by 3 ms in x: e = |(0.003,0.3,0.4)|.
  const double ape = std::sqrt(0.003 * 0.003 + 0.25);
  EXPECT_EQ(json.rfind("{\"ape\": {\"rmse\": ", 0), 0u) << json;
  EXPECT_NE(json.find("\"rpe\": {\"rmse\": "), std::string::npos) << json;
  for (const char* key : {"\"mean\"", "\"median\"", "\"std\"", "\"min\"", "\"max\"", "\"avg_err\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_NE(json.find("\"total_err\": "), std::string::npos);
  EXPECT_NE(json.find("\"n_points\": 2}"), std::string::npos) << json;
  const EvalResult r = evaluate(o);
  EXPECT_EQ(r.n_associated, 21u);
  EXPECT_NEAR(r.ape.rmse, ape, 1e-12);
  EXPECT_NEAR(r.ape.std, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe.max, 0.0, 1e-12);  // a constant offset
  ASSERT_TRUE(r.points.has_value());
  EXPECT_NEAR(r.points->errors[0], 0.5, 1e-12);  // (0, 0.3, 0.4)
  EXPECT_NEAR(r.points->errors[1], 1.2, 1e-12);  // (0, 0, -1.2)
  EXPECT_NEAR(r.points->total_err, 1.7, 1e-12);
  EXPECT_NEAR(r.points->avg_err, 0.85, 1e-12);
}

TEST(RunEval, TableAndAlignment) {
  Files f;
  EvalOptions o;
  o.est_path = f.est;
  o.gt_path = f.gt;
  std::ostringstream out, err;
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("APE"), std::string::npos);
  EXPECT_NE(out.str().find("RPE"), std::string::npos);
  EXPECT_NE(out.str().find("21 pairs"), std::string::npos) << out.str();
  // The trajectory is a straight line: the rotation about it is free, so alignment is refused (as in evo).
  o.align = AlignMode::kSe3;
  out.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("degenerate"), std::string::npos) << err.str();
}

TEST(RunEval, BadInputGivesAMessageAndExitCode1) {
  Files f;
  EvalOptions o;
  o.est_path = f.dir.path("nothing.tum");
  o.gt_path = f.gt;
  std::ostringstream out, err;
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("nothing.tum"), std::string::npos) << err.str();
  EXPECT_TRUE(out.str().empty());

  o.est_path = f.est;
  o.t_max_diff = 0.001;  // 3 ms offsets: no association
  err.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("no pose of the estimate associates"), std::string::npos) << err.str();

  o.t_max_diff = 0.01;
  o.points_path = f.dir.write("late.csv", "t,x,y,z\n8.0,0,0,0\n9.0,0,0,0\n");  // after the run (0 .. 2 s)
  err.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("late.csv: none of its 2 control points lies within the estimate's span (t = 0.003 .. "
                           "2.003 s after t0)"),
            std::string::npos)
      << err.str();

  o.points_path.clear();
  o.format = TrajectoryFormat::kKitti;
  err.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("expected 12"), std::string::npos) << err.str();
}

// A run over part of the data (`liuw run --start/--duration`): ground truth and control points are cut to the
// estimate's span, the table says how many were left out, and times are relative to run_info.json's t0.
TEST(RunEval, GroundTruthAndControlPointsAreCutToTheRunsSpan) {
  TempDir dir;
  std::ostringstream g, e;
  for (int i = 0; i <= 1000; ++i) g << 100.0 + i * 0.01 << ' ' << i * 0.01 << " 0 0 0 0 0 1\n";  // 100 .. 110 s
  for (int i = 0; i <= 30; ++i) e << 103.0 + i * 0.1 << ' ' << 3.0 + i * 0.1 << " 0.5 0 0 0 0 1\n";  // 103 .. 106 s
  EvalOptions o;
  o.gt_path = dir.write("gt.tum", g.str());
  o.est_path = dir.write("run/trajectory.tum", e.str());
  o.points_path = dir.write("cp.csv", "t,x,y,z\n101,1,0,0\n104,4,0,0\n105.5,5.5,0,0\n109,9,0,0\n");
  EvalResult r = evaluate(o);
  EXPECT_EQ(r.n_gt, 1001u);
  EXPECT_EQ(r.n_gt_in_span, 303u);  // 102.99 .. 106.01 with t_max_diff 0.01 (rounding may add a stamp)
  EXPECT_EQ(r.n_associated, 31u);
  ASSERT_TRUE(r.points.has_value());
  EXPECT_EQ(r.points->errors.size(), 2u);
  EXPECT_EQ(r.points_outside_span, 2u);
  EXPECT_NEAR(r.points->avg_err, 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(r.t0, 100.0);  // no run_info.json: the ground truth's first pose
  std::ostringstream out, err;
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("(31 poses, t = 3.000 .. 6.000 s)"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("seconds after t0 = 100.000000000 (the ground truth's first pose)"), std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("2 more outside the estimate's span, not used"), std::string::npos) << out.str();

  // A liuw run folder: t0 and the frame from its run_info.json.
  dir.write("run/run_info.json", "{\"label\": \"w\", \"t0\": 99.5, \"frame\": \"local\"}\n");
  r = evaluate(o);
  EXPECT_DOUBLE_EQ(r.t0, 99.5);
  EXPECT_EQ(r.frame, "local");
  out.str("");
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("t = 3.500 .. 6.500 s"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("the run's first message"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("need --align se3"), std::string::npos) << out.str();
  o.json = true;
  out.str("");
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("\"t0\": 99.5, \"t_first\": 3.5, \"t_last\": 6.5"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\"points_outside_span\": 2,"), std::string::npos) << out.str();
}

// --max-distance keeps the first D metres of ground-truth path: an error that grows with distance (y = 0.1 x)
// gives closed-form APE and control-point errors on the kept segment only.
TEST(RunEval, MaxDistanceKeepsTheFirstMetresOfPath) {
  TempDir dir;
  std::ostringstream g, e;
  for (int i = 0; i <= 30; ++i) {
    const double t = 0.1 * i;
    g << t << ' ' << t << " 0 0 0 0 0 1\n";
    e << t << ' ' << t << ' ' << 0.1 * t << " 0 0 0 0 1\n";
  }
  EvalOptions o;
  o.gt_path = dir.write("gt.tum", g.str());
  o.est_path = dir.write("est.tum", e.str());
  o.points_path = dir.write("cp.csv", "t,x,y,z\n0.5,0.5,0,0\n2.5,2.5,0,0\n");
  const EvalResult all = evaluate(o);
  EXPECT_EQ(all.n_associated, 31u);
  EXPECT_NEAR(all.ape.max, 0.3, 1e-12);
  EXPECT_NEAR(all.points->avg_err, 0.15, 1e-12);  // 0.05 and 0.25

  o.max_distance = 1.05;  // poses at x = 0, 0.1, ..., 1.0
  const EvalResult seg = evaluate(o);
  EXPECT_EQ(seg.n_associated, 11u);
  EXPECT_NEAR(seg.t_end, 1.0, 1e-12);
  EXPECT_NEAR(seg.ape.max, 0.1, 1e-12);
  double sq = 0.0;
  for (int i = 0; i <= 10; ++i) sq += (0.01 * i) * (0.01 * i);
  EXPECT_NEAR(seg.ape.rmse, std::sqrt(sq / 11.0), 1e-12);
  ASSERT_TRUE(seg.points.has_value());
  ASSERT_EQ(seg.points->errors.size(), 1u);  // the point at t = 2.5 lies beyond the segment
  EXPECT_NEAR(seg.points->avg_err, 0.05, 1e-12);
  std::ostringstream out, err;
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("11 pairs"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("within the first 1.05 m"), std::string::npos) << out.str();

  o.json = true;
  out.str("");
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("\"n_associated\": 11, \"max_distance\": 1.05"), std::string::npos) << out.str();
  o.json = false;

  o.max_distance = 0.3;  // 0.1 + 0.1 + 0.1 > 0.3 in floating point: the pose at x = 0.3 still counts
  o.points_path.clear();
  EXPECT_EQ(evaluate(o).n_associated, 4u);
  o.points_path = dir.path("cp.csv");

  o.max_distance = 100.0;  // longer than the path: everything
  EXPECT_EQ(evaluate(o).n_associated, 31u);

  o.max_distance = 0.05;  // only the first pose
  err.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("fewer than 2 associated poses"), std::string::npos) << err.str();
  o.max_distance = -1.0;
  err.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("--max-distance must be >= 0"), std::string::npos) << err.str();
  o.max_distance = 0.3;
  o.points_path = dir.write("late.csv", "t,x,y,z\n2.5,2.5,0,0\n");
  err.str("");
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("late.csv: no control point within the first 0.3 m"), std::string::npos) << err.str();
}

TEST(RunEval, KittiPairsByIndexAndNeedsEqualSizes) {
  TempDir dir;
  std::ostringstream g, e, e_short;
  for (int i = 0; i < 5; ++i) {
    g << "1 0 0 " << i << " 0 1 0 0 0 0 1 0\n";
    e << "1 0 0 " << 1.5 * i << " 0 1 0 0 0 0 1 0\n";
    if (i < 4) e_short << "1 0 0 " << i << " 0 1 0 0 0 0 1 0\n";
  }
  EvalOptions o;
  o.format = TrajectoryFormat::kKitti;
  o.gt_path = dir.write("gt.txt", g.str());
  o.est_path = dir.write("est.txt", e.str());
  const EvalResult r = evaluate(o);
  EXPECT_NEAR(r.ape.max, 2.0, 1e-12);   // |1.5*4 - 4|
  EXPECT_NEAR(r.rpe.min, 0.5, 1e-12);   // 1.5 m steps against 1 m
  EXPECT_NEAR(r.ape.median, 1.0, 1e-12);  // errors 0, 0.5, 1, 1.5, 2
  o.est_path = dir.write("short.txt", e_short.str());
  std::ostringstream out, err;
  EXPECT_EQ(run_eval(o, out, err), 1);
  EXPECT_NE(err.str().find("paired by index"), std::string::npos) << err.str();
  // --max-distance cuts KITTI files by index too (1 m steps: D = 2.5 keeps 3 poses) and prints no time.
  o.est_path = dir.path("est.txt");
  o.max_distance = 2.5;
  EXPECT_EQ(evaluate(o).n_associated, 3u);
  out.str("");
  ASSERT_EQ(run_eval(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("within the first 2.5 m of ground-truth path\n"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace liuw::eval
