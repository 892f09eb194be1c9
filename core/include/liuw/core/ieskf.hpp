// The iterated update of eq. (4): Gauss-Newton on the MAP cost
//   || x (-) x_hat ||^2_{P_hat} + sum_i || r_i(x) ||^2_{R_i^{-1}}
// over the error state, with the boxminus Jacobian J of the prior term as in FAST-LIO2. Each measurement model
// adds its rows' normal-equation contribution H^T R^{-1} H (only the columns it touches) and H^T R^{-1} r, so
// the cost is O(n^3) per iteration for the kStateDim (42) solve plus O(m k^2) for m rows touching k columns.
#pragma once

#include <Eigen/Core>
#include <array>
#include <initializer_list>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/state.hpp"

namespace liuw {

/// Start indices of the 3-column state blocks a contribution touches, held in place (no allocation per row):
/// `{idx::kRot, idx::kPos}`, or a std::vector<int>.
class BlockList {
 public:
  BlockList(std::initializer_list<int> starts) { assign(starts.begin(), starts.end()); }
  BlockList(const std::vector<int>& starts) { assign(starts.begin(), starts.end()); }  // NOLINT: implicit on purpose
  /// The first n blocks.
  BlockList prefix(int n) const {
    BlockList b = *this;
    b.n_ = n < n_ ? (n < 0 ? 0 : n) : n_;
    return b;
  }
  int size() const { return n_; }
  int operator[](int i) const { return start_[static_cast<size_t>(i)]; }

 private:
  template <class It>
  void assign(It b, It e) {
    for (; b != e && n_ < kStateDim / 3; ++b) start_[static_cast<size_t>(n_++)] = *b;
  }
  std::array<int, kStateDim / 3> start_{};
  int n_ = 0;
};

/// Accumulated Gauss-Newton normal equations of the measurement terms.
/// Convention: residual r = z - h(x), H = dh/d(dx), so r(x (+) dx) ~ r - H dx.
struct NormalEquations {
  StateMat HtWH = StateMat::Zero();
  StateVec HtWr = StateVec::Zero();
  double cost = 0.0;  ///< sum r^T W r
  int rows = 0;
  void clear();
  /// Adds rows touching the state blocks whose start indices are `cols` (3 columns each):
  /// H is m x (3 * cols.size()), W is the m x m information matrix.
  void add(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& r,
           const Eigen::Ref<const Eigen::MatrixXd>& W, const BlockList& cols);
  /// Adds an already reduced contribution (HtWH over the listed 3-blocks, HtWr, cost).
  void add_reduced(const Eigen::Ref<const Eigen::MatrixXd>& HtWH_k, const Eigen::Ref<const Eigen::VectorXd>& HtWr_k,
                   double cost_k, int rows_k, const BlockList& cols);
};

struct LinearizeContext {
  int iteration = 0;
  const State* x_prior = nullptr;
  const StateMat* P_prior = nullptr;
};

/// What one linearisation of a model used: rows (measurements) that entered the normal equations, and those it
/// rejected (no plane found, chi-square gate, robust gate).
struct RowCounts {
  int used = 0;
  int rejected = 0;
};

/// One measurement type (LiDAR planes, UWB ranges, UWB positions, wheel velocity). A model owns its measurements.
class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;
  /// Linearises at x and adds its terms to ne; returns what it used and rejected. Models may gate (e.g.
  /// chi-square) at iteration 0 and keep the decision in later iterations.
  virtual RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) = 0;
  /// Asked when the step of the linearisation at `ctx` converged at x: return true to go on iterating because the
  /// model's linearisation would change (new nearest neighbours at the next linearisation, or a different robust
  /// weighting after the first iteration).
  virtual bool wants_another_iteration(const State& /*x*/, const LinearizeContext& /*ctx*/) { return false; }
};

struct IekfOptions {
  int max_iterations = 5;
  double convergence_eps = 1e-4;
  /// Which error-state indices are estimated; the others (e.g. fixed extrinsics) are held.
  std::vector<bool> active = std::vector<bool>(kStateDim, true);
};

/// The options of the configuration: iterations, convergence, and which states are estimated (gravity unless its
/// prior std is 0, the extrinsics marked `estimate`; never the UWB antenna's rotation, which a point cannot show).
IekfOptions make_iekf_options(const Config& config);

struct UpdateResult {
  int iterations = 0;
  bool converged = false;
  double cost_before = 0.0;  ///< MAP cost at the prior
  double cost_after = 0.0;   ///< MAP cost at the last linearisation point
  int rows = 0;              ///< measurement rows of the last iteration
  std::vector<RowCounts> counts;  ///< per model (in the order given), of the last linearisation
  StateMat P_post = StateMat::Zero();
  bool ok = true;            ///< false if the normal equations were not positive definite
};

/// What `model` (one of `models`, as passed to iterated_update) used and rejected in `update`; zeros when it was not
/// part of the update.
RowCounts counts_of(const UpdateResult& update, const std::vector<MeasurementModel*>& models,
                    const MeasurementModel* model);

/// Iterated update: x is the prior on entry and the posterior on exit; P is replaced by P_post.
UpdateResult iterated_update(State& x, StateMat& P, const std::vector<MeasurementModel*>& models,
                             const IekfOptions& options);

}  // namespace liuw
