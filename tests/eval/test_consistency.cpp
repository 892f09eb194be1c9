// Filter consistency (eval/consistency.hpp) against known truth: errors drawn from the reported covariance give
// ~99.7% within 3 sigma, RMS(e / sigma) ~ 1 and NEES means ~ 6 and 3 (chi-square); a covariance 10x too small is
// flagged; the along/lateral axes follow the ground truth's heading; bad input names file and line.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "liuw/eval/consistency.hpp"
#include "liuw/eval/eval_error.hpp"
#include "temp_dir.hpp"

namespace liuw::eval {
namespace {

using test::TempDir;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a < 1e-12 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

const char* kAxes[6] = {"rx", "ry", "rz", "px", "py", "pz"};

std::string header() {
  std::ostringstream o;
  o << "t,x,y,z,qx,qy,qz,qw,mode";
  for (int i = 0; i < 6; ++i) o << ",var_" << kAxes[i];
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) o << ",cov_" << kAxes[i] << "_" << kAxes[j];
  return o.str() + "\n";
}

std::string row(double t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R, const Mat6& P, const char* mode) {
  const Eigen::Quaterniond q(R);
  std::ostringstream o;
  o.precision(17);
  o << t << "," << p.x() << "," << p.y() << "," << p.z() << "," << q.x() << "," << q.y() << "," << q.z() << ","
    << q.w() << "," << mode;
  for (int i = 0; i < 6; ++i) o << "," << P(i, i);
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) o << "," << P(i, j);
  return o.str() + "\n";
}

/// A ground truth turning at 0.1 rad/s along a circle, one pose per 0.1 s over [0, 100] s.
Trajectory circle_gt() {
  Trajectory gt;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.1 * k, yaw = 0.1 * t;
    Pose p;
    p.R_G_I = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.p_G_I = Eigen::Vector3d(10.0 * std::sin(yaw), 10.0 * (1.0 - std::cos(yaw)), 0.5);
    gt.stamps.push_back(t);
    gt.poses.push_back(p);
  }
  return gt;
}

/// Scans whose errors are drawn from N(0, P_true) while the file reports P_reported; poses at the ground truth's
/// own stamps (no interpolation error).
std::string scans_with_errors(const Trajectory& gt, const Mat6& P_true, const Mat6& P_reported, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  const Mat6 L = P_true.llt().matrixL();
  std::string s = header();
  s += row(0.0, gt.poses[0].p_G_I, gt.poses[0].R_G_I, P_reported, "INIT");  // skipped
  for (std::size_t k = 1; k < gt.size(); ++k) {
    Vec6 z;
    for (int i = 0; i < 6; ++i) z(i) = n01(rng);
    const Vec6 e = L * z;
    s += row(gt.stamps[k], gt.poses[k].p_G_I + e.tail<3>(), gt.poses[k].R_G_I * exp_so3(e.head<3>()), P_reported,
             "LIO");
  }
  return s;
}

Mat6 correlated_covariance() {
  Mat6 A = Mat6::Identity();
  A(3, 4) = 0.5;
  A(0, 5) = 0.3;
  Eigen::Matrix<double, 6, 1> d;
  d << 1e-3, 2e-3, 4e-3, 0.05, 0.02, 0.1;
  return d.asDiagonal() * (A * A.transpose()) * d.asDiagonal();
}

TEST(Consistency, ErrorsDrawnFromTheReportedCovarianceAreConsistent) {
  TempDir dir;
  const Trajectory gt = circle_gt();
  const Mat6 P = correlated_covariance();
  const auto res = evaluate_consistency(dir.write("scans.csv", scans_with_errors(gt, P, P, 7)), gt);
  ASSERT_EQ(res.scans.size(), 1000u);  // the INIT row is not evaluated
  for (std::size_t k = 0; k < kConsistencyAxes.size(); ++k) {
    SCOPED_TRACE(kConsistencyAxes[k]);
    EXPECT_GT(res.axes[k].share_within_3sigma(), 0.985);
    EXPECT_NEAR(res.axes[k].rms_normalized(), 1.0, 0.08);
  }
  // chi-square(6) and chi-square(3) means, 1000 samples: std of the mean ~0.11 and ~0.08.
  EXPECT_NEAR(res.nees_pose_mean, 6.0, 0.5);
  EXPECT_NEAR(res.nees_position_mean, 3.0, 0.35);
}

TEST(Consistency, ACovarianceTenTimesTooSmallIsFlagged) {
  TempDir dir;
  const Trajectory gt = circle_gt();
  const Mat6 P = correlated_covariance();
  const auto res = evaluate_consistency(dir.write("scans.csv", scans_with_errors(gt, P, P / 100.0, 3)), gt);
  for (std::size_t k = 0; k < kConsistencyAxes.size(); ++k) {
    SCOPED_TRACE(kConsistencyAxes[k]);
    EXPECT_LT(res.axes[k].share_within_3sigma(), 0.3);
    EXPECT_NEAR(res.axes[k].rms_normalized(), 10.0, 1.0);
  }
  EXPECT_NEAR(res.nees_pose_mean, 600.0, 60.0);
}

TEST(Consistency, AlongAndLateralFollowTheGroundTruthHeading) {
  TempDir dir;
  const Trajectory gt = circle_gt();
  Mat6 P = Mat6::Identity() * 1e-4;
  P(3, 3) = 0.04;  // sigma_x = 0.2 m in G, 0.01 m on y and z
  // At t = 5*pi s the heading is pi/2: G's x is the lateral axis (negative), G's y is along.
  const std::size_t k = static_cast<std::size_t>(std::lround(5.0 * M_PI / 0.1));
  const double yaw = 0.1 * gt.stamps[k];
  const Eigen::Vector3d e_G(0.3, 0.02, -0.01);
  std::string s = header() + row(gt.stamps[k], gt.poses[k].p_G_I + e_G, gt.poses[k].R_G_I, P, "LIW");
  const auto res = evaluate_consistency(dir.write("one.csv", s), gt);
  ASSERT_EQ(res.scans.size(), 1u);
  const auto& c = res.scans[0];
  EXPECT_NEAR(c.error[0], std::cos(yaw) * 0.3 + std::sin(yaw) * 0.02, 1e-9);   // along
  EXPECT_NEAR(c.error[1], -std::sin(yaw) * 0.3 + std::cos(yaw) * 0.02, 1e-9);  // lateral
  EXPECT_NEAR(c.error[2], -0.01, 1e-9);
  EXPECT_NEAR(c.sigma[1], std::sqrt(std::pow(std::sin(yaw), 2) * 0.04 + std::pow(std::cos(yaw), 2) * 1e-4), 1e-9);
  EXPECT_NEAR(c.sigma[0], std::sqrt(std::pow(std::cos(yaw), 2) * 0.04 + std::pow(std::sin(yaw), 2) * 1e-4), 1e-9);
  EXPECT_EQ(c.mode, "LIW");
  for (int a = 3; a < 6; ++a) EXPECT_NEAR(c.error[static_cast<std::size_t>(a)], 0.0, 1e-7);
  // G's own axes: the error and sigma as the file has them, whatever the heading.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(c.error[static_cast<std::size_t>(6 + a)], e_G(a), 1e-9);
  EXPECT_NEAR(c.sigma[6], 0.2, 1e-12);
  EXPECT_NEAR(c.sigma[7], 0.01, 1e-12);
  EXPECT_NEAR(c.sigma[8], 0.01, 1e-12);
  // The nine axes in the table (positions in m, rotations in rad), the JSON and the CSV.
  const std::string table = format_consistency(res);
  EXPECT_NE(table.find("yaw "), std::string::npos) << table;
  std::istringstream lines(table);
  int g_rows = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("x (G)", 0) == 0 || line.rfind("y (G)", 0) == 0 || line.rfind("z (G)", 0) == 0) {
      ++g_rows;
      EXPECT_EQ(line.substr(line.size() - 2), " m") << line;
    }
    if (line.rfind("pitch", 0) == 0) {
      EXPECT_EQ(line.substr(line.size() - 4), " rad") << line;
    }
  }
  EXPECT_EQ(g_rows, 3) << table;
  // x: |e| = 0.3 m against sigma 0.2 m, within 3 sigma; max |e| 0.3000.
  EXPECT_NE(table.find("0.3000 m"), std::string::npos) << table;
  const std::string json = consistency_json(res);
  EXPECT_NE(json.find("\"z\": {\"n\": 1, \"within_3sigma\": 1"), std::string::npos) << json;
  const std::string csv_path = dir.path("cons.csv");
  write_consistency_csv(res, csv_path);
  std::ifstream csv(csv_path);
  std::string head;
  std::getline(csv, head);
  EXPECT_NE(head.find(",e_yaw,sigma_yaw,e_x,sigma_x,e_y,sigma_y,e_z,sigma_z,nees_pose"), std::string::npos) << head;
}

TEST(Consistency, PoolingAddsTheScansOfEveryRun) {
  TempDir dir;
  const Trajectory gt = circle_gt();
  const Mat6 P = correlated_covariance();
  const auto a = evaluate_consistency(dir.write("a.csv", scans_with_errors(gt, P, P, 1)), gt);
  const auto b = evaluate_consistency(dir.write("b.csv", scans_with_errors(gt, P, P / 100.0, 2)), gt);
  const auto p = pool({a, b});
  EXPECT_EQ(p.scans.size(), a.scans.size() + b.scans.size());
  EXPECT_EQ(p.axes[0].n, a.axes[0].n + b.axes[0].n);
  EXPECT_EQ(p.axes[0].within_3sigma, a.axes[0].within_3sigma + b.axes[0].within_3sigma);
  EXPECT_NEAR(p.nees_pose_mean, 0.5 * (a.nees_pose_mean + b.nees_pose_mean), 1e-9);
}

TEST(Consistency, BadInputNamesTheFileAndLine) {
  TempDir dir;
  const Trajectory gt = circle_gt();
  auto expect_error = [&](const std::string& path, const std::string& needle) {
    try {
      evaluate_consistency(path, gt);
      ADD_FAILURE() << "no error for " << path;
    } catch (const EvalError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(dir.write("old.csv", "t,x,y,z,qx,qy,qz,qw,mode,var_px\n1,0,0,0,0,0,0,1,LIO,1\n"), "var_rx");
  const Mat6 P = Mat6::Identity() * 1e-4;
  std::string bad = header() + row(1.0, gt.poses[10].p_G_I, gt.poses[10].R_G_I, P, "LIO");
  bad += "2.0,1,2\n";
  expect_error(dir.write("short.csv", bad), "short.csv:3");
  expect_error(dir.write("late.csv", header() + row(500.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), P,
                                                     "LIO")),
               "no scan inside");
  expect_error(dir.path("missing.csv"), "cannot open");
}

TEST(Consistency, InformationDropsAndLiwIntervalsAreFoundWhereTheyAre) {
  // 100 scans at 1 m/s: structured (info 100) except scans 30..59 (info 2, below 100/10) and a 2-scan dip at 80;
  // LIW over scans 33..61.
  std::vector<ScanConsistency> scans(100);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    scans[i].t = static_cast<double>(i);
    scans[i].distance = static_cast<double>(i);
    scans[i].info_along = (i >= 30 && i < 60) || i == 80 || i == 81 ? 2.0 : 100.0;
    scans[i].mode = i >= 33 && i <= 61 ? "LIW" : "LIO";
  }
  const InformationDrops d = information_drops(scans, 10.0, 3);
  EXPECT_DOUBLE_EQ(d.reference, 100.0);
  ASSERT_EQ(d.low_info.size(), 1u);  // the 2-scan dip is shorter than min_scans
  EXPECT_DOUBLE_EQ(d.low_info[0].t_begin, 30.0);
  EXPECT_DOUBLE_EQ(d.low_info[0].t_end, 59.0);
  ASSERT_EQ(d.liw.size(), 1u);
  EXPECT_DOUBLE_EQ(d.liw[0].s_begin, 33.0);
  EXPECT_DOUBLE_EQ(d.liw[0].s_end, 61.0);
  // Without info_* columns there is no level and no low-information run, but LIW is still listed.
  for (auto& s : scans) s.info_along = std::numeric_limits<double>::quiet_NaN();
  const InformationDrops none = information_drops(scans);
  EXPECT_EQ(none.reference, 0.0);
  EXPECT_TRUE(none.low_info.empty());
  EXPECT_EQ(none.liw.size(), 1u);
}

TEST(Consistency, InfoColumnsAreProjectedOnTheRoadway) {
  TempDir dir;
  const Trajectory gt = circle_gt();
  const Mat6 P = Mat6::Identity() * 1e-4;
  const std::size_t k = static_cast<std::size_t>(std::lround(5.0 * M_PI / 0.1));  // heading pi/2: along = G's y
  std::string s = header();
  s.pop_back();
  s += ",info_xx,info_xy,info_xz,info_yy,info_yz,info_zz\n";
  std::string r = row(gt.stamps[k], gt.poses[k].p_G_I, gt.poses[k].R_G_I, P, "LIO");
  r.pop_back();
  r += ",900,3,0,4,0,900\n";
  const auto res = evaluate_consistency(dir.write("info.csv", s + r), gt);
  ASSERT_EQ(res.scans.size(), 1u);
  const double yaw = 0.1 * gt.stamps[k];
  const double c = std::cos(yaw), sn = std::sin(yaw);
  EXPECT_NEAR(res.scans[0].info_along, 900.0 * c * c + 2.0 * 3.0 * c * sn + 4.0 * sn * sn, 1e-6);
  EXPECT_NEAR(res.scans[0].distance, 10.0 * yaw, 0.01);  // arc length of the circle of radius 10
}

}  // namespace
}  // namespace liuw::eval
