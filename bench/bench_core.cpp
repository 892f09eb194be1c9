// Micro-benchmarks of the per-scan hot path (style rule 12): the iterated update of eq. (4) with point-to-plane
// rows (synthetic planes, then the real LidarModel with its k-NN association on a VoxelMap), IMU covariance
// propagation of eq. (1), scan preprocessing and deskew. The map benchmarks are in bench_voxel_map.cpp.
// Run: build/bench/liuw_bench_core (see docs/benchmarks.md); --benchmark_filter=Update to select.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "bench_scene.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/imu_propagator.hpp"
#include "liuw/core/lidar_model.hpp"
#include "liuw/core/preprocess.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/voxel_map.hpp"

namespace liuw::bench {
namespace {

/// The true IMU pose in the tunnel and the LiDAR extrinsic used by every scene below.
struct Scene {
  Tunnel tunnel;
  State x_true;
  Eigen::Isometry3d T_G_L = Eigen::Isometry3d::Identity();
  LidarScan scan;          // RS-32 pattern, in L
  std::vector<Hit> hits;   // per scan point: the surface it lies on (in G)
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    sc.x_true.R_G_I = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.15));
    sc.x_true.p_G_I = Eigen::Vector3d(50.3, 0.4, 1.2);
    sc.x_true.R_I_L = so3::Exp(Eigen::Vector3d(0.0, 0.0, 0.02));
    sc.x_true.p_I_L = Eigen::Vector3d(0.05, 0.0, 0.25);
    sc.T_G_L.linear() = sc.x_true.R_G_I * sc.x_true.R_I_L;
    sc.T_G_L.translation() = sc.x_true.R_G_I * sc.x_true.p_I_L + sc.x_true.p_G_I;
    std::mt19937 rng(7);
    sc.scan = rs32_scan(sc.tunnel, sc.T_G_L, 0.01, rng, &sc.hits);
    return sc;
  }();
  return s;
}

/// The prior: the true state moved by a typical IMU-prediction error (3 cm, 0.3 deg).
State perturbed_prior(const State& x_true) {
  StateVec dx = StateVec::Zero();
  dx.segment<3>(idx::kRot) = Eigen::Vector3d(0.002, -0.001, 0.005);
  dx.segment<3>(idx::kPos) = Eigen::Vector3d(0.03, -0.02, 0.01);
  return x_true.boxplus(dx);
}

StateMat prior_covariance() {
  StateVec d = StateVec::Constant(1e-4);
  d.segment<3>(idx::kRot).setConstant(std::pow(0.01, 2));
  d.segment<3>(idx::kPos).setConstant(std::pow(0.05, 2));
  d.segment<3>(idx::kVel).setConstant(std::pow(0.1, 2));
  // The map anchor T_G_M known (the scene's map is the truth): with the default 1e-4 the LiDAR, which sees the pose
  // relative to the map only, would share the prior's 3 cm offset between the pose and the anchor.
  d.segment<6>(idx::kRotGM).setConstant(1e-12);
  return d.asDiagonal();
}

IekfOptions options(bool with_extrinsic) {
  IekfOptions o;
  const int fixed[] = {idx::kRotIU, idx::kPosIU, idx::kRotIW, idx::kPosIW};
  for (int b : fixed)
    for (int k = 0; k < 3; ++k) o.active[static_cast<size_t>(b + k)] = false;
  for (int k = 0; k < 6; ++k) o.active[static_cast<size_t>(idx::kRotIL + k)] = with_extrinsic;
  return o;
}

/// Point-to-plane rows with known planes (no association): the cost of eq. (4) itself. Accumulates the rows'
/// normal equations per row, as LidarModel::linearize does, and hands them over with add_reduced.
class KnownPlanesModel : public MeasurementModel {
 public:
  KnownPlanesModel(std::vector<Eigen::Vector3d> points_L, std::vector<Plane> planes, bool extrinsic)
      : points_L_(std::move(points_L)), planes_(std::move(planes)), extrinsic_(extrinsic) {}
  RowCounts linearize(const State& x, const LinearizeContext& /*ctx*/, NormalEquations& ne) override {
    constexpr double w = 1.0 / (0.03 * 0.03);
    Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Zero();
    Eigen::Matrix<double, 12, 1> b = Eigen::Matrix<double, 12, 1>::Zero();
    Eigen::Matrix<double, 1, 12> H;
    double cost = 0.0;
    for (size_t i = 0; i < points_L_.size(); ++i) {
      const double r = -point_to_plane(x, points_L_[i], planes_[i], &H);
      if (extrinsic_)
        A.selfadjointView<Eigen::Upper>().rankUpdate(H.transpose(), w);
      else
        A.topLeftCorner<6, 6>().selfadjointView<Eigen::Upper>().rankUpdate(H.leftCols<6>().transpose(), w);
      b += H.transpose() * (w * r);
      cost += w * r * r;
    }
    A.triangularView<Eigen::StrictlyLower>() = A.transpose();
    const int m = static_cast<int>(points_L_.size());
    if (extrinsic_)
      ne.add_reduced(A, b, cost, m, {idx::kRot, idx::kPos, idx::kRotIL, idx::kPosIL});
    else
      ne.add_reduced(A.topLeftCorner<6, 6>(), b.head<6>(), cost, m, {idx::kRot, idx::kPos});
    return {m, 0};
  }

 private:
  std::vector<Eigen::Vector3d> points_L_;
  std::vector<Plane> planes_;
  bool extrinsic_;
};

void set_update_counters(benchmark::State& st, double rows, double iterations, double matched) {
  st.counters["rows"] = rows;
  st.counters["iters"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  if (matched >= 0) st.counters["matched"] = matched;
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(rows));
}

/// One iterated update (eq. 4) with range(0) point-to-plane rows touching pose (range(1) = 0) or pose and
/// LiDAR extrinsic (range(1) = 1); range(2) = 1 caps it at one Gauss-Newton iteration.
void BM_IteratedUpdate_KnownPlanes(benchmark::State& st) {
  const Scene& sc = scene();
  const size_t rows = static_cast<size_t>(st.range(0));
  const bool extrinsic = st.range(1) != 0;
  std::mt19937 rng(11);
  std::vector<Eigen::Vector3d> pts;
  std::vector<Plane> planes;
  for (size_t i : random_subset(sc.scan.points.size(), rows, rng)) {
    pts.push_back(sc.scan.points[i].p_L.cast<double>());
    planes.push_back(sc.hits[i].plane);
  }
  KnownPlanesModel model(pts, planes, extrinsic);
  IekfOptions opt = options(extrinsic);
  if (st.range(2) == 1) opt.max_iterations = 1;
  const State x0 = perturbed_prior(sc.x_true);
  const StateMat P0 = prior_covariance();
  double iters = 0, err_mm = 0;
  for (auto _ : st) {
    State x = x0;
    StateMat P = P0;
    const UpdateResult r = iterated_update(x, P, {&model}, opt);
    benchmark::DoNotOptimize(P.data());
    iters += r.iterations;
    err_mm = 1e3 * (x.p_G_I - sc.x_true.p_G_I).norm();
  }
  st.counters["err_mm"] = err_mm;
  set_update_counters(st, static_cast<double>(pts.size()), iters, -1);
}
BENCHMARK(BM_IteratedUpdate_KnownPlanes)
    ->ArgNames({"rows", "extrinsic", "one_iter"})
    ->Args({5000, 0, 0})
    ->Args({5000, 1, 0})
    ->Args({5000, 0, 1})
    ->Args({5000, 1, 1})
    ->Unit(benchmark::kMillisecond);

/// The real LidarModel on a VoxelMap of the tunnel: k-NN association, plane fits and the iterated update, with
/// range(0) scan points and range(1) threads. This is the LiDAR part of ms_update per scan.
void BM_IteratedUpdate_LidarModel(benchmark::State& st) {
  const Scene& sc = scene();
  const size_t n = static_cast<size_t>(st.range(0));
  const int threads = static_cast<int>(st.range(1));
  static const VoxelMap map = [] {
    VoxelMap m{MapConfig{}};
    std::mt19937 rng(3);
    m.insert(surface_points(scene().tunnel, 0.22, rng));
    return m;
  }();
  std::mt19937 rng(13);
  std::vector<Eigen::Vector3f> pts;
  for (size_t i : random_subset(sc.scan.points.size(), n, rng)) pts.push_back(sc.scan.points[i].p_L);
  const LidarConfig cfg;
  LidarModel model(cfg, map, false, threads);
  model.points_L() = pts;
  const IekfOptions opt = options(false);
  const State x0 = perturbed_prior(sc.x_true);
  const StateMat P0 = prior_covariance();
  double iters = 0, converged = 0, err_mm = 0, matched = 0;
  for (auto _ : st) {
    State x = x0;
    StateMat P = P0;
    const UpdateResult r = iterated_update(x, P, {&model}, opt);
    matched = r.counts.empty() ? 0 : r.counts[0].used;
    benchmark::DoNotOptimize(P.data());
    iters += r.iterations;
    converged += r.converged ? 1 : 0;
    err_mm = 1e3 * (x.p_G_I - sc.x_true.p_G_I).norm();
  }
  st.counters["converged"] = benchmark::Counter(converged, benchmark::Counter::kAvgIterations);
  st.counters["err_mm"] = err_mm;
  st.counters["map_points"] = static_cast<double>(map.num_points());
  set_update_counters(st, static_cast<double>(pts.size()), iters, matched);
}
BENCHMARK(BM_IteratedUpdate_LidarModel)
    ->ArgNames({"points", "threads"})
    ->Args({2500, 1})
    ->Args({5000, 1})
    ->Args({10000, 1})
    ->Args({5000, 2})
    ->Args({10000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The two stages of one LidarModel linearisation, apart, on the same map and a 1,400-point scan (the default
/// bag's downsampled scan size): range(0) = 0: iteration 0, i.e. the k-NN association and plane fits of every
/// point and then the accumulation; range(0) = 1: a later iteration that keeps the associations, i.e. one
/// iteration's accumulation of the point-to-plane rows alone (eq. 14 and its normal equations).
void BM_LidarModel_Linearize(benchmark::State& st) {
  const Scene& sc = scene();
  static const VoxelMap map = [] {
    VoxelMap m{MapConfig{}};
    std::mt19937 rng(3);
    m.insert(surface_points(scene().tunnel, 0.22, rng));
    return m;
  }();
  std::mt19937 rng(17);
  std::vector<Eigen::Vector3f> pts;
  for (size_t i : random_subset(sc.scan.points.size(), 1400, rng)) pts.push_back(sc.scan.points[i].p_L);
  static const LidarConfig cfg;  // LidarModel keeps a reference to its config
  LidarModel model(cfg, map, false, 1);
  model.points_L() = pts;
  const State x = perturbed_prior(sc.x_true);
  LinearizeContext first, later;
  later.iteration = 1;
  NormalEquations ne;
  RowCounts counts = model.linearize(x, first, ne);  // associates
  const bool associate = st.range(0) == 0;
  for (auto _ : st) {
    ne.clear();
    counts = model.linearize(x, associate ? first : later, ne);
    benchmark::DoNotOptimize(ne.HtWH.data());
  }
  st.counters["points"] = static_cast<double>(pts.size());
  st.counters["matched"] = counts.used;
  st.counters["map_points"] = static_cast<double>(map.num_points());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(pts.size()));
}
BENCHMARK(BM_LidarModel_Linearize)->ArgName("accumulate_only")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

/// IMU mean and covariance propagation (eq. 1) for one 200 Hz sample.
void BM_ImuPropagate(benchmark::State& st) {
  State x0;
  x0.R_G_I = so3::Exp(Eigen::Vector3d(0.1, -0.2, 0.7));
  x0.v_G_I = Eigen::Vector3d(1.0, 0.1, 0.0);
  const StateMat P0 = prior_covariance();
  const ImuConfig noise;
  const Eigen::Vector3d gyro(0.01, -0.02, 0.2), accel(0.1, 0.05, 9.81);
  State x = x0;
  StateMat P = P0;
  int64_t k = 0;
  for (auto _ : st) {
    propagate(x, P, gyro, accel, 0.005, noise);
    benchmark::DoNotOptimize(P.data());
    if (++k % 2000 == 0) {  // keep the covariance in a realistic range (an update per scan would)
      x = x0;
      P = P0;
    }
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ImuPropagate);

/// The mean alone, for comparison (the covariance is what costs).
void BM_ImuPropagateMean(benchmark::State& st) {
  State x;
  const Eigen::Vector3d gyro(0.01, -0.02, 0.2), accel(0.1, 0.05, 9.81);
  for (auto _ : st) {
    x = propagate_mean(x, gyro, accel, 0.005);
    benchmark::DoNotOptimize(x.p_G_I.data());
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ImuPropagateMean);

/// preprocess_scan (stride 2, blind, 0.4 m voxel downsampling) on the 28,800-ray RS-32-pattern scan, into a reused
/// buffer.
void BM_PreprocessScan(benchmark::State& st) {
  const Scene& sc = scene();
  const LidarConfig cfg;
  size_t out = 0;
  std::vector<LidarPoint> pts;  // reused, as LidarUpdater does
  for (auto _ : st) {
    preprocess_scan(sc.scan, cfg, pts);
    out = pts.size();
    benchmark::DoNotOptimize(pts.data());
  }
  st.counters["points_in"] = static_cast<double>(sc.scan.points.size());
  st.counters["points_out"] = static_cast<double>(out);
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(sc.scan.points.size()));
}
BENCHMARK(BM_PreprocessScan)->Unit(benchmark::kMillisecond);

/// deskew (backward propagation to the scan end) of range(0) = 0: the raw 28,800-ray scan, 1: its
/// preprocessed (downsampled) points, with a 200 Hz IMU trajectory of a turning, accelerating vehicle.
void BM_Deskew(benchmark::State& st) {
  const Scene& sc = scene();
  ImuTrajectory traj;
  for (int i = -1; i <= 21; ++i) {
    TrajectorySample s;
    s.t = sc.scan.t_start + 0.005 * i;
    s.R_G_I = so3::Exp(Eigen::Vector3d(0.0, 0.0, 0.3 * 0.005 * i));
    s.p_G_I = Eigen::Vector3d(1.5 * 0.005 * i, 0.0, 0.0);
    s.v_G_I = Eigen::Vector3d(1.5, 0.0, 0.0);
    s.omega_I = Eigen::Vector3d(0.0, 0.0, 0.3);
    s.a_G = Eigen::Vector3d(0.2, 0.0, 0.0);
    traj.push(s);
  }
  const std::vector<LidarPoint> pts = st.range(0) == 0 ? sc.scan.points : preprocess_scan(sc.scan, LidarConfig{});
  std::vector<Eigen::Vector3f> out;  // reused, as LidarUpdater does
  for (auto _ : st) {
    deskew(pts, sc.scan.t_start, sc.scan.t_end, traj, sc.x_true.R_I_L, sc.x_true.p_I_L, out);
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["points"] = static_cast<double>(pts.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(pts.size()));
}
BENCHMARK(BM_Deskew)->ArgName("downsampled")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace liuw::bench

BENCHMARK_MAIN();
