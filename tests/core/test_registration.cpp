// Scan-level registration: a scan of a known synthetic scene, offset by a known pose, is registered back to
// within 1 cm and 0.1 degree by the LiDAR model and the iterated update, from several starting perturbations.
#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <string>

#include "liuw/core/ieskf.hpp"
#include "liuw/core/lidar_model.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/voxel_map.hpp"

using namespace liuw;

namespace {

/// A room with a pillar and a cabinet: enough planes to constrain all six degrees of freedom.
std::vector<Eigen::Vector3f> scene(double step) {
  std::vector<Eigen::Vector3f> pts;
  auto rect = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const int na = static_cast<int>(a.norm() / step), nb = static_cast<int>(b.norm() / step);
    for (int i = 0; i <= na; ++i)
      for (int j = 0; j <= nb; ++j) pts.push_back((o + a * (double(i) / na) + b * (double(j) / nb)).cast<float>());
  };
  rect({-5, -3, 0}, {15, 0, 0}, {0, 6, 0});   // floor
  rect({-5, -3, 3}, {15, 0, 0}, {0, 6, 0});   // roof
  rect({-5, -3, 0}, {15, 0, 0}, {0, 0, 3});   // right wall
  rect({-5, 3, 0}, {15, 0, 0}, {0, 0, 3});    // left wall
  rect({10, -3, 0}, {0, 6, 0}, {0, 0, 3});    // end wall
  rect({-5, -3, 0}, {0, 6, 0}, {0, 0, 3});    // back wall
  rect({4, 1, 0}, {0.6, 0, 0}, {0, 0, 3});    // pillar faces
  rect({4, 1.6, 0}, {0.6, 0, 0}, {0, 0, 3});
  rect({4, 1, 0}, {0, 0.6, 0}, {0, 0, 3});
  rect({4.6, 1, 0}, {0, 0.6, 0}, {0, 0, 3});
  rect({1, -3, 1.2}, {1.5, 0, 0}, {0, 0.8, 0});  // cabinet top
  rect({1, -2.2, 0}, {1.5, 0, 0}, {0, 0, 1.2});  // cabinet front
  return pts;
}

/// The scene densely sampled into a map that keeps every point.
VoxelMap dense_scene_map() {
  MapConfig mcfg;
  mcfg.min_point_distance = 0.05;
  mcfg.max_points_per_voxel = 200;
  VoxelMap map(mcfg);
  map.insert(scene(0.1));
  return map;
}

}  // namespace

TEST(Registration, ScanRegistersBackFromSeveralPerturbations) {
  const VoxelMap map = dense_scene_map();
  // The true pose of the scan and the scan (in L) from a sparser, shifted sampling of the same scene.
  State truth;
  truth.R_G_I = so3::Exp(Eigen::Vector3d(0.02, -0.01, 0.3));
  truth.p_G_I = Eigen::Vector3d(1.5, 0.3, 1.0);
  truth.R_I_L = so3::Exp(Eigen::Vector3d(0.0, 0.02, 0.0));
  truth.p_I_L = Eigen::Vector3d(0.1, 0.0, 0.3);
  const Eigen::Matrix3d R_G_L = truth.R_G_I * truth.R_I_L;
  const Eigen::Vector3d p_G_L = truth.R_G_I * truth.p_I_L + truth.p_G_I;
  std::vector<Eigen::Vector3f> scan_L;
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.005);
  int idx_pt = 0;
  for (const auto& p : scene(0.23)) {
    if (idx_pt++ % 2) continue;
    const Eigen::Vector3d pn = p.cast<double>() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    scan_L.push_back((R_G_L.transpose() * (pn - p_G_L)).cast<float>());
  }
  LidarConfig lcfg;
  lcfg.max_residual = 1.0;
  const std::vector<Eigen::Vector3d> dtheta = {{0.0, 0.0, 0.05}, {0.02, -0.02, -0.08}, {-0.01, 0.01, 0.03}};
  const std::vector<Eigen::Vector3d> dp = {{0.2, -0.1, 0.05}, {-0.25, 0.2, -0.1}, {0.3, 0.25, 0.1}};
  for (size_t k = 0; k < dp.size(); ++k) {
    State x = truth;
    x.R_G_I = truth.R_G_I * so3::Exp(dtheta[k]);
    x.p_G_I = truth.p_G_I + dp[k];
    StateMat P = StateMat::Identity() * 1e-8;
    P.topLeftCorner<6, 6>() = Eigen::Matrix<double, 6, 6>::Identity() * 1.0;
    LidarModel model(lcfg, map, false, 1);
    model.points_L() = scan_L;
    IekfOptions opt;
    opt.max_iterations = 30;
    opt.convergence_eps = 1e-6;
    const UpdateResult res = iterated_update(x, P, {&model}, opt);
    ASSERT_TRUE(res.ok);
    ASSERT_EQ(res.counts.size(), 1u);
    EXPECT_GT(res.counts[0].used, 500);
    EXPECT_LT((x.p_G_I - truth.p_G_I).norm(), 0.01) << "perturbation " << k;
    EXPECT_LT(so3::Log(truth.R_G_I.transpose() * x.R_G_I).norm() * 180.0 / M_PI, 0.1) << "perturbation " << k;
  }
}

/// A scan of the scene at a known pose in which every fifth floor and roof point is raised by 8 cm: one-sided
/// wrong associations, as roof points matched to the beam under them are in a real tunnel.
struct OneSidedScene {
  VoxelMap map = dense_scene_map();
  State truth;
  std::vector<Eigen::Vector3f> scan_L;
  OneSidedScene() {
    truth.p_G_I = Eigen::Vector3d(1.5, 0.3, 1.0);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.005);
    int idx_pt = 0;
    for (const auto& p : scene(0.23)) {
      Eigen::Vector3d pn = p.cast<double>() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      const bool horizontal = std::abs(p.z()) < 1e-3 || std::abs(p.z() - 3.0) < 1e-3;
      if (horizontal && idx_pt++ % 5 == 0) pn.z() += 0.08;
      scan_L.push_back((pn - truth.p_G_I).cast<float>());
    }
  }
  /// Registers from truth + offset and returns the z error of the result.
  double register_with(const std::string& kernel, double scale, double gate, const Eigen::Vector3d& offset,
                       const IekfOptions& opt) const {
    State x = truth;
    x.p_G_I += offset;
    StateMat P = StateMat::Identity() * 1e-8;
    P.topLeftCorner<6, 6>() = Eigen::Matrix<double, 6, 6>::Identity() * 1.0;
    LidarConfig lcfg;
    lcfg.kernel = kernel == "gm" ? RobustKernel::kGemanMcClure : RobustKernel::kCauchy;
    lcfg.kernel_scale = scale;
    lcfg.inlier_gate = gate;
    LidarModel model(lcfg, map, false, 1);
    model.points_L() = scan_L;
    EXPECT_TRUE(iterated_update(x, P, {&model}, opt).ok);
    return x.p_G_I.z() - truth.p_G_I.z();
  }
  static IekfOptions tight() {
    IekfOptions opt;
    opt.max_iterations = 30;
    opt.convergence_eps = 1e-7;
    return opt;
  }
};

// Wrong associations at structure edges (a roof point matched to the beam under it) are one-sided: in
// OneSidedScene a fifth of the floor and roof points of the scan lie 8 cm above their surface. The redescending
// Geman-McClure kernel (default) rejects them; the Cauchy kernel at the first iteration's scale is pulled (down)
// by them. A hard lidar.inlier_gate below the offset drops them too.
TEST(Registration, RedescendingKernelRejectsOneSidedWrongAssociations) {
  const OneSidedScene s;
  const Eigen::Vector3d offset(0.05, -0.04, 0.03);
  const double dz_gm = s.register_with("gm", 1.5, 0.0, offset, OneSidedScene::tight());
  const double dz_cauchy = s.register_with("cauchy", 3.0, 0.0, offset, OneSidedScene::tight());
  std::cout << "z bias from one-sided outliers: gm " << dz_gm * 1000 << " mm, cauchy " << dz_cauchy * 1000 << " mm\n";
  EXPECT_LT(std::abs(dz_gm), 0.003);
  // Precondition, not the point of the test: the Cauchy kernel's weakness (raised floor and roof points pull the
  // scan, hence the pose, down) must show, or the scene does not test the kernel.
  EXPECT_LT(dz_cauchy, -0.006);
  // The hard gate (2 sigma = 6 cm, below the 8 cm offset) drops them whatever the kernel.
  const double dz_gated = s.register_with("cauchy", 3.0, 2.0, offset, OneSidedScene::tight());
  std::cout << "with inlier_gate 2: cauchy " << dz_gated * 1000 << " mm\n";
  EXPECT_LT(std::abs(dz_gated), 0.003);
}

// The first iteration uses a wide Cauchy weight, the later ones the configured kernel. A prior that already sits at
// the Cauchy minimum makes the first step tiny; that is not convergence of the configured problem, so the update
// must go on with the configured kernel even with a loose convergence threshold and the default iteration limit.
TEST(Registration, FirstIterationKernelIsNotMistakenForConvergence) {
  const OneSidedScene s;
  const double dz_cauchy = s.register_with("cauchy", 3.0, 0.0, {0.0, 0.0, 0.0}, OneSidedScene::tight());
  ASSERT_LT(dz_cauchy, -0.006);  // precondition: the Cauchy minimum is biased (see the test above)
  IekfOptions loose;  // the default iteration limit and FAST-LIO2's threshold
  loose.max_iterations = 5;
  loose.convergence_eps = 1e-3;
  const double dz_gm = s.register_with("gm", 1.5, 0.0, {0.0, 0.0, dz_cauchy}, loose);
  const double dz_gm_tight = s.register_with("gm", 1.5, 0.0, {0.0, 0.0, dz_cauchy}, OneSidedScene::tight());
  std::cout << "from the Cauchy minimum (" << dz_cauchy * 1000 << " mm): gm, loose options " << dz_gm * 1000
            << " mm, tight " << dz_gm_tight * 1000 << " mm\n";
  EXPECT_LT(std::abs(dz_gm), 0.003);
  EXPECT_NEAR(dz_gm, dz_gm_tight, 0.001);
}

// LidarModel's normal equations (its per-row accumulation, with and without the extrinsic columns) against an
// independent accumulation of point_to_plane rows (whose Jacobian test_models checks by finite differences) over
// the same associations (VoxelMap::knn and fit_plane, as documented for eq. 14): at the first iteration's Cauchy
// weight (3 sigma) and at the configured Geman-McClure weight (kernel_scale sigma) of the next one, with the planes'
// spread weight (lidar.plane_spread_factor 2, the default) and without it (0: every plane alike).
TEST(Registration, NormalEquationsEqualThoseOfPointToPlaneRows) {
  const VoxelMap map = dense_scene_map();
  State x;
  x.R_G_I = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.2));
  x.p_G_I = Eigen::Vector3d(1.4, 0.35, 1.05);
  x.R_I_L = so3::Exp(Eigen::Vector3d(0.0, 0.02, 0.01));
  x.p_I_L = Eigen::Vector3d(0.1, 0.0, 0.3);
  const Eigen::Matrix3d R_G_L = x.R_G_I * x.R_I_L;
  const Eigen::Vector3d p_G_L = x.R_G_I * x.p_I_L + x.p_G_I;
  // The scene seen from a pose 3 cm and 0.5 deg away from x.
  const Eigen::Matrix3d R_true = R_G_L * so3::Exp(Eigen::Vector3d(0.0, 0.0, 0.0087));
  const Eigen::Vector3d p_true = p_G_L + Eigen::Vector3d(0.03, -0.01, 0.01);
  std::vector<Eigen::Vector3f> scan_L;
  for (const auto& p : scene(0.23)) scan_L.push_back((R_true.transpose() * (p.cast<double>() - p_true)).cast<float>());
  for (const double k : {2.0, 0.0}) {
    LidarConfig lcfg;
    lcfg.plane_spread_factor = k;
    ASSERT_EQ(lcfg.kernel, RobustKernel::kGemanMcClure);
    ASSERT_EQ(lcfg.inlier_gate, 0.0);  // no row dropped at the second iteration
    const double w = 1.0 / (lcfg.noise_std * lcfg.noise_std);
    const float max_d2 = static_cast<float>(lcfg.max_neighbor_dist * lcfg.max_neighbor_dist);
    for (const int iteration : {0, 1}) {
      // The robust weight of a row at u^2 = (r / c)^2: Cauchy at 3 sigma first, then Geman-McClure.
      const double c = (iteration == 0 ? 3.0 : lcfg.kernel_scale) * lcfg.noise_std;
      auto kernel = [&](double u2) { return iteration == 0 ? w / (1.0 + u2) : w / ((1.0 + u2) * (1.0 + u2)); };
      for (const bool extrinsic : {false, true}) {
        SCOPED_TRACE(std::string(extrinsic ? "with extrinsic" : "pose only") + ", k " + std::to_string(k) +
                     ", iteration " + std::to_string(iteration));
        LidarModel model(lcfg, map, extrinsic, 1);
        model.points_L() = scan_L;
        NormalEquations ne;
        LinearizeContext ctx;
        ctx.iteration = 0;  // associates the scan
        RowCounts counts = model.linearize(x, ctx, ne);
        if (iteration == 1) {
          ne = NormalEquations{};
          ctx.iteration = 1;  // the same associations, the configured kernel
          counts = model.linearize(x, ctx, ne);
        }
        {  // the rows computed on two threads and summed in point order: the same sums bit for bit
          LidarModel model2(lcfg, map, extrinsic, 2);
          model2.points_L() = scan_L;
          NormalEquations ne2;
          LinearizeContext ctx2;
          ctx2.iteration = 0;
          model2.linearize(x, ctx2, ne2);
          if (iteration == 1) {
            ne2 = NormalEquations{};
            ctx2.iteration = 1;
            model2.linearize(x, ctx2, ne2);
          }
          EXPECT_EQ(ne2.HtWH, ne.HtWH);
          EXPECT_EQ(ne2.HtWr, ne.HtWr);
          EXPECT_EQ(ne2.cost, ne.cost);
          EXPECT_EQ(model2.information(), model.information());  // the threads' rows carry the measure's weight
        }

        Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Zero();
        Eigen::Matrix<double, 6, 6> A_measure = Eigen::Matrix<double, 6, 6>::Zero();  // what information() must be
        Eigen::Matrix<double, 6, 6> A_raw = Eigen::Matrix<double, 6, 6>::Zero();  // kernel at the raw residual
        Eigen::Matrix<double, 12, 1> b = Eigen::Matrix<double, 12, 1>::Zero();
        double cost = 0.0;
        int m = 0, spread_rows = 0;
        for (const auto& p : scan_L) {
          const Eigen::Vector3d p_G = R_G_L * p.cast<double>() + p_G_L;
          Eigen::Vector3f nn[16];
          float d2[16];
          const int found = map.knn(p_G.cast<float>(), lcfg.num_neighbors, max_d2, nn, d2);
          Plane pl;
          if (found < lcfg.num_neighbors || !fit_plane(nn, found, lcfg.plane_threshold, pl)) continue;
          if (std::abs(pl.n.dot(p_G) + pl.d) > lcfg.max_residual) continue;
          Eigen::Matrix<double, 1, 12> H;
          const double r = -point_to_plane(x, p.cast<double>(), pl, &H);
          const double q = k * pl.spread;  // the plane's own error (lidar.plane_spread_factor)
          const double f = (1.0 / w) / (1.0 / w + q * q);  // noise_std^2 / (noise_std^2 + q^2)
          const double u2 = (r / c) * (r / c);
          const double wi = kernel(u2) * f;
          if (q > 0.3 * lcfg.noise_std) ++spread_rows;
          A += wi * H.transpose() * H;
          // The measure's rows: no spread weight, the kernel at the residual over the row's own std.
          const Eigen::Matrix<double, 6, 6> HtH = H.leftCols<6>().transpose() * H.leftCols<6>();
          A_measure += kernel(u2 * f) * HtH;
          A_raw += kernel(u2) * HtH;
          b += wi * r * H.transpose();
          cost += wi * r * r;
          ++m;
        }
        ASSERT_GT(m, 500);
        EXPECT_EQ(counts.used, m);
        EXPECT_EQ(ne.rows, m);
        EXPECT_NEAR(ne.cost, cost, 1e-9 * cost);
        const double tol = 1e-9 * A_measure.cwiseAbs().maxCoeff();
        // information() is the geometry's: the degeneracy measure and the map drift do not see the spread weight,
        // and a row's kernel weight there is taken at its residual over its own std (its plane's spread explains
        // the rest). At k = 0 it is the rows' own information, A's pose block.
        EXPECT_LT((model.information() - A_measure).cwiseAbs().maxCoeff(), tol);
        if (k > 0.0) {
          EXPECT_GT(spread_rows, 20);  // neighbourhoods across the scene's edges: the spread's weight is exercised
          // Neither the rows' information nor the kernel at the raw residual: the test tells the three apart.
          EXPECT_GT((A_measure - A.topLeftCorner<6, 6>()).cwiseAbs().maxCoeff(), 1e-3 * A_measure.cwiseAbs().maxCoeff());
          EXPECT_GT((A_measure - A_raw).cwiseAbs().maxCoeff(), 1e3 * tol);
        } else {
          EXPECT_EQ(spread_rows, 0);
          EXPECT_LT((model.information() - A.topLeftCorner<6, 6>()).cwiseAbs().maxCoeff(), tol);
        }
        const int blocks[] = {idx::kRot, idx::kPos, idx::kRotIL, idx::kPosIL};
        const int nb = extrinsic ? 4 : 2;
        const double scale = A.topLeftCorner<6, 6>().cwiseAbs().maxCoeff();
        for (int i = 0; i < 4; ++i) {
          for (int j = 0; j < 4; ++j) {
            const Eigen::Matrix3d want = (i < nb && j < nb) ? Eigen::Matrix3d(A.block<3, 3>(3 * i, 3 * j))
                                                            : Eigen::Matrix3d::Zero();
            EXPECT_LT((ne.HtWH.block<3, 3>(blocks[i], blocks[j]) - want).cwiseAbs().maxCoeff(), 1e-9 * scale)
                << i << j;
          }
          const Eigen::Vector3d want_b = i < nb ? Eigen::Vector3d(b.segment<3>(3 * i)) : Eigen::Vector3d::Zero();
          EXPECT_LT((ne.HtWr.segment<3>(blocks[i]) - want_b).cwiseAbs().maxCoeff(), 1e-9 * b.cwiseAbs().maxCoeff())
              << i;
        }
      }
    }
  }
}

// LIW's projection (beyond the paper): with a degenerate direction d, the LiDAR rows carry no translation
// information along d (H_p d = 0 for every row), and the rest of their information is unchanged.
TEST(Registration, LiwProjectionRemovesTheInformationAlongTheDegenerateDirection) {
  const VoxelMap map = dense_scene_map();
  State x;
  x.p_G_I = Eigen::Vector3d(1.5, 0.3, 1.0);
  std::vector<Eigen::Vector3f> scan_L;
  for (const auto& p : scene(0.23)) scan_L.push_back((p.cast<double>() - x.p_G_I).cast<float>());
  const LidarConfig lcfg;
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.4, 0.0).normalized();
  auto information = [&](const Eigen::Vector3d& dir) {
    LidarModel model(lcfg, map, false, 1);
    model.points_L() = scan_L;
    model.set_degenerate_direction(dir);
    NormalEquations ne;
    LinearizeContext ctx;
    const RowCounts c = model.linearize(x, ctx, ne);
    EXPECT_GT(c.used, 500);
    return ne;
  };
  const NormalEquations full = information(Eigen::Vector3d::Zero());
  const NormalEquations proj = information(d);
  const Eigen::Matrix3d Hpp_full = full.HtWH.block<3, 3>(idx::kPos, idx::kPos);
  const Eigen::Matrix3d Hpp_proj = proj.HtWH.block<3, 3>(idx::kPos, idx::kPos);
  EXPECT_GT(d.dot(Hpp_full * d), 1e4) << "the scene constrains d without the projection";
  EXPECT_LT((Hpp_proj * d).norm(), 1e-9 * Hpp_full.norm());
  EXPECT_LT((proj.HtWH.block<3, 3>(idx::kRot, idx::kPos) * d).norm(), 1e-9 * Hpp_full.norm());
  const Eigen::Matrix3d Pi = Eigen::Matrix3d::Identity() - d * d.transpose();
  EXPECT_LT((Hpp_proj - Pi * Hpp_full * Pi).norm(), 1e-9 * Hpp_full.norm()) << "only the part along d is removed";
  const Eigen::Matrix3d Hrr_full = full.HtWH.block<3, 3>(idx::kRot, idx::kRot);
  const Eigen::Matrix3d Hrr_proj = proj.HtWH.block<3, 3>(idx::kRot, idx::kRot);
  EXPECT_EQ(Hrr_proj, Hrr_full);
}

// The LiDAR rows constrain the pose in the map (T_M_I = T_M_G T_G_I): their normal equations over the state (pose,
// map anchor) against finite differences of the cost, with a constant weight (a very wide Cauchy kernel) and the
// associations of the first linearisation held.
TEST(Registration, NormalEquationsOfPoseAndAnchorMatchFiniteDifferences) {
  const VoxelMap map = dense_scene_map();
  State x;
  x.R_G_I = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.2));
  x.p_G_I = Eigen::Vector3d(1.5, 0.3, 1.0);
  x.R_G_M = so3::Exp(Eigen::Vector3d(0.004, -0.003, 0.01));
  x.p_G_M = Eigen::Vector3d(0.05, -0.02, 0.01);
  x.p_G_ref = x.p_G_I + Eigen::Vector3d(-3.0, 1.0, 0.2);
  std::vector<Eigen::Vector3f> scan_L;
  const State x_M = LidarModel::pose_in_map(x);
  for (const auto& p : scene(0.23)) {
    const Eigen::Vector3d p_L = x_M.R_G_I.transpose() * (p.cast<double>() - x_M.p_G_I) + Eigen::Vector3d(0.004, 0.0, -0.003);
    scan_L.push_back(p_L.cast<float>());
  }
  LidarConfig lcfg;
  lcfg.kernel = RobustKernel::kCauchy;
  lcfg.kernel_scale = 1e6;
  LidarModel model(lcfg, map, false, 1);
  model.points_L() = scan_L;
  model.set_degenerate_direction(Eigen::Vector3d::Zero());
  LinearizeContext ctx;
  NormalEquations ne;
  model.linearize(x, ctx, ne);  // associates
  ctx.iteration = 1;            // later linearisations keep the associations
  ne.clear();
  model.linearize(x, ctx, ne);
  auto cost = [&](const StateVec& dx) {
    NormalEquations e;
    model.linearize(x.boxplus(dx), ctx, e);
    return e.cost;
  };
  const double h = 1e-6;
  for (int k : {idx::kRot, idx::kRot + 2, idx::kPos, idx::kPos + 1, idx::kRotGM, idx::kRotGM + 1, idx::kRotGM + 2,
                idx::kPosGM, idx::kPosGM + 2}) {
    StateVec d = StateVec::Zero();
    d(k) = h;
    const double grad = (cost(d) - cost(-d)) / (2 * h);
    EXPECT_NEAR(grad, -2.0 * ne.HtWr(k), 1e-4 * (1.0 + std::abs(grad))) << "column " << k;
  }
  // The anchor's rows mirror the pose's: moving the pose and the map together leaves the residuals unchanged.
  StateVec both = StateVec::Zero();
  both.segment<3>(idx::kPos) = Eigen::Vector3d(0.01, -0.02, 0.005);
  both.segment<3>(idx::kPosGM) = Eigen::Vector3d(0.01, -0.02, 0.005);
  EXPECT_NEAR(both.dot(ne.HtWH * both), 0.0, 1e-9 * ne.HtWH.norm());
}
