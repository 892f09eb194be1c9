#include "liuw/core/lidar_model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "liuw/core/parallel.hpp"
#include "liuw/core/so3.hpp"

namespace liuw {

bool fit_plane(const Eigen::Vector3f* pts, int n, double threshold, Plane& plane) {
  if (n < 3) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) c += pts[i].cast<double>();
  c /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = pts[i].cast<double>() - c;
    C += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  plane.n = es.eigenvectors().col(0).normalized();
  plane.d = -plane.n.dot(c);
  plane.spread = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = std::abs(plane.n.dot(pts[i].cast<double>()) + plane.d);
    if (e > threshold) return false;
    plane.spread = std::max(plane.spread, e);
  }
  // Reject collinear neighbours: the plane normal would be arbitrary.
  return es.eigenvalues()(1) > 1e-6;
}

double point_to_plane(const State& x, const Eigen::Vector3d& p_L, const Plane& plane,
                      Eigen::Matrix<double, 1, 12>* H) {
  const Eigen::Vector3d p_I = x.R_I_L * p_L + x.p_I_L;
  const Eigen::Vector3d p_G = x.R_G_I * p_I + x.p_G_I;
  if (H) {
    const Eigen::RowVector3d nR = plane.n.transpose() * x.R_G_I;
    H->segment<3>(0) = -nR * so3::hat(p_I);
    H->segment<3>(3) = plane.n.transpose();
    H->segment<3>(6) = -nR * x.R_I_L * so3::hat(p_L);
    H->segment<3>(9) = nR;
  }
  return plane.n.dot(p_G) + plane.d;
}

namespace {

/// so3::hat, inlined.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

/// point_to_plane for the accumulation loop: inlined, and the extrinsic columns (6-11) only when they are
/// estimated. The same expressions as point_to_plane, so the same values bit for bit.
template <bool kExtrinsic>
inline double point_to_plane_row(const State& x, const Eigen::Vector3d& p_L, const Plane& plane,
                                 Eigen::Matrix<double, 1, 12>& H) {
  const Eigen::Vector3d p_I = x.R_I_L * p_L + x.p_I_L;
  const Eigen::Vector3d p_G = x.R_G_I * p_I + x.p_G_I;
  const Eigen::RowVector3d nR = plane.n.transpose() * x.R_G_I;
  H.segment<3>(0) = -nR * skew(p_I);
  H.segment<3>(3) = plane.n.transpose();
  if (kExtrinsic) {
    H.segment<3>(6) = -nR * x.R_I_L * skew(p_L);
    H.segment<3>(9) = nR;
  }
  return plane.n.dot(p_G) + plane.d;
}

/// The normal equations of the used rows: A += wi H^T H (upper triangle), b += wi r H^T, cost += wi r^2.
struct RowSums {
  /// spread_weighted: the rows' weights carry the planes' spread, so the information without it is summed apart.
  RowSums(int columns, bool spread_weighted) : nc(columns), separate_information(spread_weighted) {}
  // The upper triangle of A written out (Eigen's rankUpdate goes through a generic BLAS-like kernel per row); the
  // products are formed as rankUpdate forms them, (wi H_c) H_j, so the sums are bit-identical.
  void add(const Eigen::Matrix<double, 1, 12>& H, double r, double wi, double wg) {
    for (int c = 0; c < nc; ++c) {
      const double s = wi * H(c);
      for (int j = 0; j <= c; ++j) A(j, c) += s * H(j);
    }
    if (separate_information) {
      for (int c = 0; c < 6; ++c) {
        const double s = wg * H(c);
        for (int j = 0; j <= c; ++j) G(j, c) += s * H(j);
      }
    }
    b += H.transpose() * (wi * r);
    cost += wi * r * r;
    ++m;
  }
  /// The pose's information without the planes' spread weight (information()): A's top-left block unless the
  /// weights carry the spread, then G.
  Eigen::Matrix<double, 6, 6> information() const {
    Eigen::Matrix<double, 6, 6> I = separate_information ? G : Eigen::Matrix<double, 6, 6>(A.topLeftCorner<6, 6>());
    I.triangularView<Eigen::StrictlyLower>() = I.transpose();
    return I;
  }
  int nc;  ///< 12 with the extrinsic's columns, else 6
  bool separate_information;
  Eigen::Matrix<double, 12, 12> A = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();  ///< upper triangle, used when separate
  Eigen::Matrix<double, 12, 1> b = Eigen::Matrix<double, 12, 1>::Zero();
  double cost = 0.0;
  int m = 0;
};

}  // namespace

LidarModel::LidarModel(const LidarConfig& config, const VoxelMap& map, bool estimate_extrinsic, int threads)
    : cfg_(config), map_(map), estimate_extrinsic_(estimate_extrinsic), threads_(threads) {}

bool LidarModel::wants_another_iteration(const State& x, const LinearizeContext& ctx) {
  const double dp = (x.p_G_I - p_assoc_).norm();
  const double dr = so3::Log(R_assoc_.transpose() * x.R_G_I).norm();
  search_next_ = dp > 0.01 || dr > 0.05 * M_PI / 180.0;
  return search_next_ || ctx.iteration == 0;  // the first iteration's weights are not the configured kernel
}

State LidarModel::pose_in_map(const State& x) {
  State m = x;
  m.R_G_I = x.R_G_M.transpose() * x.R_G_I;
  m.p_G_I = x.G_to_map(x.p_G_I);
  return m;
}

void LidarModel::associate(const State& x_G) {
  const State x = pose_in_map(x_G);  // the map is stored in M
  const size_t n = points_L_.size();
  planes_.resize(n);
  valid_.assign(n, 0);
  R_assoc_ = x_G.R_G_I;
  p_assoc_ = x_G.p_G_I;
  const Eigen::Matrix3d R_G_L = x.R_G_I * x.R_I_L;
  const Eigen::Vector3d p_G_L = x.R_G_I * x.p_I_L + x.p_G_I;
  const int k = cfg_.num_neighbors;
  const float max_d2 = static_cast<float>(cfg_.max_neighbor_dist * cfg_.max_neighbor_dist);
  parallel_for(n, threads_, [&](size_t i) {
    Eigen::Vector3f nn[16];
    float d2[16];
    const Eigen::Vector3d p_G = R_G_L * points_L_[i].cast<double>() + p_G_L;
    const int found = map_.knn(p_G.cast<float>(), k, max_d2, nn, d2);
    if (found < k) return;
    Plane pl;
    if (!fit_plane(nn, found, cfg_.plane_threshold, pl)) return;
    const double r = pl.n.dot(p_G) + pl.d;
    if (std::abs(r) > cfg_.max_residual) return;
    planes_[i] = pl;
    valid_[i] = 1;
  });
}

RowCounts LidarModel::linearize(const State& x_G, const LinearizeContext& ctx, NormalEquations& ne) {
  if (ctx.iteration == 0 || search_next_) {
    associate(x_G);
    search_next_ = false;
  }
  const State x = pose_in_map(x_G);
  const double noise2 = cfg_.noise_std * cfg_.noise_std;
  const double w = 1.0 / noise2;
  const double spread_k = cfg_.plane_spread_factor;
  const bool spread_weighted = spread_k > 0.0;  // the rows' weights carry the planes' spread
  const double gate = cfg_.inlier_gate * cfg_.noise_std;
  // The first iteration uses a wide Cauchy weight so that a prior off by decimetres (after a blackout) still pulls
  // the scan in; from the second on, the configured (by default redescending) kernel.
  constexpr double kFirstIterationCauchyScale = 3.0;
  const bool first = ctx.iteration == 0;
  const double c_kernel = (first ? kFirstIterationCauchyScale : cfg_.kernel_scale) * cfg_.noise_std;
  const bool gm = !first && cfg_.kernel == RobustKernel::kGemanMcClure;
  auto weight = [gm, w](double u2) { return gm ? w / ((1.0 + u2) * (1.0 + u2)) : w / (1.0 + u2); };
  // One row of eq. (14): its Jacobian H, residual r and robust weight wi; false when the row is not used.
  auto row = [&](size_t i, Eigen::Matrix<double, 1, 12>& H, double& r, double& wi, double& wg) {
    if (!valid_[i]) return false;
    const Eigen::Vector3d p_L = points_L_[i].cast<double>();
    const double h = estimate_extrinsic_ ? point_to_plane_row<true>(x, p_L, planes_[i], H)
                                         : point_to_plane_row<false>(x, p_L, planes_[i], H);
    r = -h;  // z = 0
    // Once the first iteration has pulled the scan in, a row far beyond the noise is a wrong association (a point
    // on a roof matched to the beam under it, a leg's edge): it is dropped rather than merely down-weighted.
    if (gate > 0.0 && !first && std::abs(r) > gate) return false;
    // Robust weight (iteratively reweighted): thin structure and mixed neighbourhoods do not bias the pose.
    // The plane's own error: variance noise_std^2 + (k e)^2 (lidar.plane_spread_factor), so that a neighbourhood
    // that is not quite a plane (across a structure's edge, a curved wall, a rough rib) pulls less: f = noise_std^2 /
    // (noise_std^2 + (k e)^2). The kernel judges the residual against noise_std (a row far off is suspect, whatever
    // its plane).
    const double q = spread_k * planes_[i].spread;
    const double f = noise2 / (noise2 + q * q);
    const double u2 = (r / c_kernel) * (r / c_kernel);
    wi = weight(u2) * f;
    // The degeneracy measure and the map drift read the information without the spread weight and with the kernel
    // at the residual over the row's own std (u^2 f): a row whose offset its plane's spread explains counts in full,
    // so that a structured stretch (the steel sets' edges) still counts as structured (information()). At k = 0,
    // f = 1 and wg = wi.
    wg = spread_weighted ? weight(u2 * f) : wi;
    return true;
  };
  RowSums sums(estimate_extrinsic_ ? 12 : 6, spread_weighted);
  if (threads_ == 1) {
    Eigen::Matrix<double, 1, 12> H = Eigen::Matrix<double, 1, 12>::Zero();  // columns 6-11 stay 0 without extrinsic
    double r = 0.0, wi = 0.0, wg = 0.0;
    for (size_t i = 0; i < points_L_.size(); ++i)
      if (row(i, H, r, wi, wg)) sums.add(H, r, wi, wg);
  } else {
    // The rows on the threads, then the same sums in the same (point) order: the same result for any thread count.
    rows_.resize(points_L_.size());
    parallel_for(points_L_.size(), threads_, [&](size_t i) {
      Row& o = rows_[i];
      o.H.setZero();
      o.used = row(i, o.H, o.r, o.wi, o.wg);
    });
    for (const Row& o : rows_)
      if (o.used) sums.add(o.H, o.r, o.wi, o.wg);
  }
  const RowCounts counts{sums.m, static_cast<int>(points_L_.size()) - sums.m};
  information_.setZero();
  if (sums.m < cfg_.min_matches) return counts;
  information_ = sums.information();
  sums.A.triangularView<Eigen::StrictlyLower>() = sums.A.transpose();
  add_to_state(x_G, sums.A, sums.b, sums.cost, sums.m, ne);
  return counts;
}

// The rows were linearised in M, over e = [dtheta (body), dp_M, dtheta_I_L, dp_I_L] (FAST-LIO2's point-to-plane
// Jacobian of the pose in the map). With the anchor's error about p_G_ref, e = T dx over the state's
// [dtheta_G_I, dp_G_I, dtheta_I_L, dp_I_L, dtheta_G_M, dp_G_M]:
//   dtheta = dtheta_G_I - R_G_I^T dtheta_G_M,   dp_M = R_M_G (dp_G_I - dp_G_M + [p_G_I - p_G_ref]x dtheta_G_M).
// In LIW, the translation along the degenerate direction d is projected out of the rows first (H_p -> H_p Pi).
void LidarModel::add_to_state(const State& x, const Eigen::Matrix<double, 12, 12>& A_e,
                              const Eigen::Matrix<double, 12, 1>& b_e, double cost, int rows, NormalEquations& ne) const {
  const int ne_cols = estimate_extrinsic_ ? 12 : 6;
  Eigen::Matrix<double, 12, 12> D = Eigen::Matrix<double, 12, 12>::Identity();
  if (degenerate_dir_.squaredNorm() > 0.5) {
    const Eigen::Vector3d d_M = x.R_G_M.transpose() * degenerate_dir_;
    D.block<3, 3>(3, 3) -= d_M * d_M.transpose();
  }
  // T: ne_cols rows (e) x (ne_cols + 6) columns (the state blocks, the anchor last).
  Eigen::Matrix<double, 12, 18> T = Eigen::Matrix<double, 12, 18>::Zero();
  const Eigen::Matrix3d R_M_G = x.R_G_M.transpose();
  const int a = ne_cols;  // first anchor column
  T.block<3, 3>(0, 0).setIdentity();
  T.block<3, 3>(0, a) = -x.R_G_I.transpose();
  T.block<3, 3>(3, 3) = R_M_G;
  T.block<3, 3>(3, a) = R_M_G * so3::hat(x.p_G_I - x.p_G_ref);
  T.block<3, 3>(3, a + 3) = -R_M_G;
  if (estimate_extrinsic_) T.block<6, 6>(6, 6).setIdentity();
  const int n = ne_cols + 6;
  // Sized at run time, bounded at compile time: on the stack (no heap allocation per iteration); the same products
  // as with MatrixXd, so the same sums.
  using Mat12x18 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 18>;
  using Mat18 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 18, 18>;
  using Vec18 = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 18, 1>;
  const Mat12x18 DT = D.topLeftCorner(ne_cols, ne_cols) * T.topLeftCorner(ne_cols, n);
  const Mat18 A_s = DT.transpose() * A_e.topLeftCorner(ne_cols, ne_cols) * DT;
  const Vec18 b_s = DT.transpose() * b_e.head(ne_cols);
  if (estimate_extrinsic_) {
    ne.add_reduced(A_s, b_s, cost, rows, {idx::kRot, idx::kPos, idx::kRotIL, idx::kPosIL, idx::kRotGM, idx::kPosGM});
  } else {
    ne.add_reduced(A_s, b_s, cost, rows, {idx::kRot, idx::kPos, idx::kRotGM, idx::kPosGM});
  }
}

}  // namespace liuw
