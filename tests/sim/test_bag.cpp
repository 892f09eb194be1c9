// End to end through the bag: the written messages (read back with rosbag), deskewing with the true per-point
// poses against the world's surfaces, determinism of the bytes, the real `rosbag info`, and the UWB range truth file.
#include <gtest/gtest.h>
#include <geometry_msgs/PointStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/Range.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "liuw/io/config_yaml.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/simulator.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/uwb_model.hpp"
#include "two_clusters.hpp"

namespace liuw::sim {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/liuw_sim_test_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

Scenario short_scenario(double duration) {
  Scenario sc = load_scenario(resolve_scenario("test_short"));
  sc.duration = duration;
  return sc;
}

SimResult run(const Scenario& sc, const fs::path& dir, int threads = 2) {
  SimOptions opt;
  opt.out_dir = dir.string();
  opt.threads = threads;
  return simulate(sc, opt);
}

// A plain straight roadway along +x from x = 0 (back wall) to 100 m: every point lies on one of six planes.
Scenario plain_fast_scenario() {
  Scenario sc = default_scenario();
  sc.tunnel.start = Eigen::Vector3d(0.0, 0.0, 0.0);
  sc.tunnel.segments = {{"straight", 100.0, 0, 0, 0.0, false}};
  sc.tunnel.structure.clear();
  sc.motion.p_G_I = Eigen::Vector3d(5.0, 0.3, 0.971);
  sc.motion.speed = 1.5, sc.motion.still_start = 0.2, sc.motion.accel_time = 0.5, sc.motion.travel = 20.0;
  sc.motion.roll_amp_deg = 2.0, sc.motion.pitch_amp_deg = 2.0, sc.motion.bump_wavelength = 2.0;
  sc.uwb.enabled = false;
  sc.duration = 2.0;
  return sc;
}

double surface_distance(const Eigen::Vector3d& p) {
  return std::min({std::abs(std::abs(p.y()) - 2.25), std::abs(p.z()), std::abs(p.z() - 3.2), std::abs(p.x()),
                   std::abs(p.x() - 100.0)});
}

struct DeskewStats {
  double max_true = 0.0, max_start = 0.0, frac_within = 0.0;
  size_t points = 0;
};

DeskewStats deskew(const Scenario& sc, const fs::path& bag_path, double tol) {
  const Trajectory traj(sc);
  const Eigen::Matrix3d R_I_L = sc.lidar.extrinsic.q_I_X.toRotationMatrix();
  const Eigen::Vector3d p_I_L = sc.lidar.extrinsic.p_I_X;
  rosbag::Bag bag(bag_path.string());
  rosbag::View view(bag, rosbag::TopicQuery("/rslidar_points"));
  DeskewStats st;
  size_t within = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
    const double t_start = cloud->header.stamp.toSec();
    const TrueState s0 = traj.state(t_start - sc.t0);
    for (size_t i = 0; i < cloud->width; ++i) {
      const uint8_t* d = &cloud->data[i * cloud->point_step];
      float x, y, z;
      double t;
      std::memcpy(&x, d, 4), std::memcpy(&y, d + 4, 4), std::memcpy(&z, d + 8, 4), std::memcpy(&t, d + 18, 8);
      const Eigen::Vector3d p_I = p_I_L + R_I_L * Eigen::Vector3d(x, y, z);
      const TrueState s = traj.state(t - sc.t0);
      const double e_true = surface_distance(s.p_G_I + s.R_G_I * p_I);
      const double e_start = surface_distance(s0.p_G_I + s0.R_G_I * p_I);
      st.max_true = std::max(st.max_true, e_true);
      st.max_start = std::max(st.max_start, e_start);
      within += e_true <= tol;
      ++st.points;
    }
  }
  st.frac_within = static_cast<double>(within) / static_cast<double>(std::max<size_t>(1, st.points));
  return st;
}

TEST(SimBag, DeskewedScanLiesOnTheWorldSurfaces) {
  TempDir tmp;
  Scenario sc = plain_fast_scenario();
  sc.noise_free = true;
  run(sc, tmp.path);
  const DeskewStats st = deskew(sc, tmp.path / "data.bag", 1e-3);
  EXPECT_GT(st.points, 100000u);
  EXPECT_LT(st.max_true, 1e-3);
  EXPECT_GT(st.max_start, 0.05);  // without the per-point poses the sweep is smeared by the motion
}

TEST(SimBag, NoisyDeskewedScanLiesOnTheSurfacesWithinTheNoise) {
  TempDir tmp;
  Scenario sc = plain_fast_scenario();
  run(sc, tmp.path);
  const DeskewStats st = deskew(sc, tmp.path / "data.bag", 4.0 * sc.lidar.range_noise);
  EXPECT_GT(st.frac_within, 0.999);
  EXPECT_LT(st.max_true, 7.0 * sc.lidar.range_noise);
}

std::string read_file(const fs::path& p) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  std::string data(ec ? 0 : size, '\0');
  std::ifstream f(p, std::ios::binary);
  f.read(data.data(), static_cast<std::streamsize>(data.size()));
  return data;
}

TEST(SimBag, SameSeedGivesAnIdenticalBagWhateverTheThreadCount) {
  TempDir a, b, c;
  Scenario sc = short_scenario(1.5);
  run(sc, a.path, 2);
  run(sc, b.path, 1);
  sc.seed += 1;
  run(sc, c.path, 2);
  const std::string ba = read_file(a.path / "data.bag"), bb = read_file(b.path / "data.bag");
  EXPECT_GT(ba.size(), 1000000u);
  EXPECT_TRUE(ba == bb);
  EXPECT_FALSE(ba == read_file(c.path / "data.bag"));
  EXPECT_EQ(read_file(a.path / "groundtruth.tum"), read_file(b.path / "groundtruth.tum"));
}

size_t line_count(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  size_t n = 0;
  while (std::getline(f, line)) ++n;
  return n;
}

TEST(SimBag, MessagesHaveTheDriversLayoutsAndTimeOrder) {
  TempDir tmp;
  const Scenario sc = short_scenario(3.0);
  const SimResult r = run(sc, tmp.path);
  rosbag::Bag bag((tmp.path / "data.bag").string());
  rosbag::View view(bag);
  double last = 0.0;
  size_t n_cloud = 0, n_imu = 0, n_odom = 0, n_range = 0, n_pos = 0;
  for (const rosbag::MessageInstance& m : view) {
    ASSERT_GE(m.getTime().toSec(), last);
    last = m.getTime().toSec();
    if (auto c = m.instantiate<sensor_msgs::PointCloud2>()) {
      ++n_cloud;
      EXPECT_EQ(m.getTopic(), "/rslidar_points");
      EXPECT_EQ(c->header.stamp, m.getTime());
      EXPECT_EQ(c->header.frame_id, "rslidar");
      EXPECT_EQ(c->point_step, 26u);
      EXPECT_EQ(c->row_step, 26u * c->width);
      EXPECT_EQ(c->height, 1u);
      EXPECT_TRUE(c->is_dense);
      ASSERT_EQ(c->fields.size(), 6u);
      EXPECT_EQ(c->fields[5].name, "timestamp");
      EXPECT_EQ(c->fields[5].offset, 18u);
      EXPECT_EQ(c->fields[5].datatype, sensor_msgs::PointField::FLOAT64);
      EXPECT_EQ(c->fields[4].name, "ring");
      EXPECT_EQ(c->fields[4].datatype, sensor_msgs::PointField::UINT16);
      double t0;
      std::memcpy(&t0, &c->data[18], 8);
      EXPECT_NEAR(t0, c->header.stamp.toSec(), 1e-6);  // the first point fires at the sweep start
    } else if (auto i = m.instantiate<sensor_msgs::Imu>()) {
      ++n_imu;
      EXPECT_EQ(i->header.frame_id, "imu_link");
      EXPECT_EQ(i->orientation_covariance[0], -1.0);
      EXPECT_NEAR(i->linear_acceleration.z, 9.81, 0.1);
      EXPECT_EQ(i->header.stamp, m.getTime());
    } else if (auto o = m.instantiate<nav_msgs::Odometry>()) {
      ++n_odom;
      EXPECT_EQ(o->child_frame_id, "base_link");
    } else if (auto g = m.instantiate<sensor_msgs::Range>()) {
      ++n_range;
      EXPECT_EQ(g->header.frame_id.rfind("anchor_1", 0), 0u);
      EXPECT_EQ(g->radiation_type, 0);
      EXPECT_NEAR(g->field_of_view, 2.0 * M_PI, 1e-6);
      EXPECT_GT(g->range, 0.5f);
      EXPECT_LT(g->range, g->max_range);
    } else if (auto p = m.instantiate<geometry_msgs::PointStamped>()) {
      ++n_pos;
      EXPECT_EQ(p->header.frame_id, "map");
      EXPECT_NEAR(p->point.x, 11.49, 0.5);
    }
  }
  EXPECT_EQ(n_cloud, 30u);  // sweeps that end within 3 s
  EXPECT_EQ(n_imu, 600u);
  EXPECT_EQ(n_odom, 150u);
  EXPECT_EQ(n_range, 30u);
  EXPECT_GE(n_pos, 13u);
  EXPECT_EQ(r.scans, n_cloud);
  // config.yaml loads with liuw's own parser and holds the truth.
  const Config cfg = io::load_config((tmp.path / "config.yaml").string());
  EXPECT_TRUE(cfg.init.p_G_I.has_value());
  // The surveyed start is the truth plus the drawn survey error (the prior), and the prior std is written with it.
  const StartTruth start = draw_start(sc);
  EXPECT_GT(start.position_error.norm(), 0.0);
  EXPECT_LT((cfg.init.p_G_I.value_or(Eigen::Vector3d::Zero()) - (sc.motion.p_G_I + start.position_error)).norm(),
            1e-6);
  EXPECT_NEAR(cfg.init.pos_std, sc.prior.pos_std, 1e-12);
  EXPECT_LT((cfg.T_I_L.p_I_X - sc.lidar.extrinsic.p_I_X).norm(), 1e-9);
  EXPECT_LT(cfg.T_I_L.q_I_X.angularDistance(sc.lidar.extrinsic.q_I_X), 1e-9);
  EXPECT_FALSE(cfg.T_I_L.estimate);
  ASSERT_EQ(cfg.uwb.anchors.size(), 4u);
  EXPECT_EQ(cfg.uwb.anchors[0].id, 100);
  EXPECT_EQ(cfg.lidar.time_policy, TimePolicy::kRequire);
  EXPECT_NEAR(cfg.uwb.sphere_radius.value_or(0.0), 21.0, 1e-12);
  EXPECT_EQ(line_count(tmp.path / "control_points.csv"), 1u + 15u);  // header and the points
  EXPECT_TRUE(fs::exists(tmp.path / "uwb_ranges_truth.csv"));
}

TEST(SimBag, RangeTruthFileHoldsEveryRangeOfTheBagAndTheConfigTheZones) {
  TempDir tmp;
  Scenario sc = two_cluster_scenario();
  sc.control_points = 7;
  const SimResult res = run(sc, tmp.path);
  EXPECT_EQ(line_count(tmp.path / "control_points.csv"), 1u + 7u);
  struct Row {
    double t, range, true_range;
    int anchor, zone, nlos;
  };
  std::ifstream f(tmp.path / "uwb_ranges_truth.csv");
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  EXPECT_EQ(line, "t,anchor,zone,range,true_range,nlos");
  std::vector<Row> rows;
  while (std::getline(f, line)) {
    Row r{};
    ASSERT_EQ(
        std::sscanf(line.c_str(), "%lf,%d,%d,%lf,%lf,%d", &r.t, &r.anchor, &r.zone, &r.range, &r.true_range, &r.nlos),
        6)
        << line;
    rows.push_back(r);
  }
  rosbag::Bag bag((tmp.path / "data.bag").string());
  rosbag::View view(bag, rosbag::TopicQuery("/uwb/range"));
  size_t i = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto g = m.instantiate<sensor_msgs::Range>();
    ASSERT_LT(i, rows.size());
    EXPECT_NEAR(rows[i].t, g->header.stamp.toSec(), 1e-6);
    EXPECT_EQ(g->header.frame_id, "anchor_" + std::to_string(rows[i].anchor));
    EXPECT_NEAR(rows[i].range, g->range, 1e-5);
    ++i;
  }
  EXPECT_EQ(i, rows.size());
  EXPECT_EQ(rows.size(), res.uwb_ranges);
  // Zones, true ranges and NLOS flags are the model's (whose flags mark the injected outliers: test_sim_uwb).
  const Trajectory traj(sc);
  const UwbData d = simulate_uwb(sc, traj, res.data_duration);
  ASSERT_EQ(d.range_truth.size(), rows.size());
  size_t nlos[2] = {0, 0};
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].zone, d.range_truth[k].zone);
    EXPECT_NEAR(rows[k].true_range, d.range_truth[k].true_range, 1e-6);
    EXPECT_EQ(rows[k].nlos, d.range_truth[k].nlos ? 1 : 0);
    if (rows[k].nlos) ++nlos[rows[k].zone - 1];
  }
  EXPECT_GE(nlos[1], 10u);  // 30 % in the second cluster
  // config.yaml: a zone per cluster, every anchor with its zone and (where the scenario gives one) bias.
  const Config cfg = io::load_config((tmp.path / "config.yaml").string());
  ASSERT_EQ(cfg.uwb.zones.size(), 2u);
  EXPECT_FALSE(cfg.uwb.sphere_center);
  ASSERT_EQ(cfg.uwb.anchors.size(), 7u);
  EXPECT_EQ(cfg.uwb.anchors[3].id, 200);
  EXPECT_EQ(cfg.uwb.anchors[3].zone, 2);
  EXPECT_EQ(cfg.uwb.anchors[3].bias, std::optional<double>(0.05));
  EXPECT_EQ(cfg.uwb.anchors[0].zone, 1);
  EXPECT_FALSE(cfg.uwb.anchors[0].bias);
}

TEST(SimBag, VelodyneLayoutHasRelativeFloatTimes) {
  TempDir tmp;
  Scenario sc = short_scenario(0.5);
  sc.lidar.layout = "velodyne";
  run(sc, tmp.path);
  rosbag::Bag bag((tmp.path / "data.bag").string());
  rosbag::View view(bag, rosbag::TopicQuery("/velodyne_points"));
  size_t n = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto c = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->header.frame_id, "velodyne");
    EXPECT_EQ(c->point_step, 22u);
    EXPECT_EQ(c->fields[5].name, "time");
    EXPECT_EQ(c->fields[5].datatype, sensor_msgs::PointField::FLOAT32);
    float t_last;
    std::memcpy(&t_last, &c->data[(c->width - 1) * 22 + 18], 4);
    EXPECT_GT(t_last, 0.09f);
    EXPECT_LT(t_last, 0.1f);
    ++n;
  }
  EXPECT_EQ(n, 5u);
}

TEST(SimBag, RosbagInfoListsTheFiveTopicsWithTheirTypes) {
  if (!fs::exists("/usr/bin/rosbag")) GTEST_SKIP() << "/usr/bin/rosbag not installed";
  TempDir tmp;
  run(short_scenario(2.0), tmp.path);
  const std::string cmd = "/usr/bin/rosbag info " + (tmp.path / "data.bag").string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  ASSERT_EQ(pclose(pipe), 0) << out;
  const std::pair<const char*, const char*> expected[] = {{"/imu/data", "sensor_msgs/Imu"},
                                                          {"/odom", "nav_msgs/Odometry"},
                                                          {"/rslidar_points", "sensor_msgs/PointCloud2"},
                                                          {"/uwb/position", "geometry_msgs/PointStamped"},
                                                          {"/uwb/range", "sensor_msgs/Range"}};
  for (const auto& [topic, type] : expected) {
    const size_t at = out.find(std::string(topic) + " ");
    ASSERT_NE(at, std::string::npos) << topic << "\n" << out;
    const std::string line = out.substr(at, out.find('\n', at) - at);
    EXPECT_NE(line.find(type), std::string::npos) << line;
  }
  EXPECT_NE(out.find("compression: none"), std::string::npos);
}

}  // namespace
}  // namespace liuw::sim
