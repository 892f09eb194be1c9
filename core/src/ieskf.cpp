#include "liuw/core/ieskf.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

namespace liuw {

void NormalEquations::clear() {
  HtWH.setZero();
  HtWr.setZero();
  cost = 0.0;
  rows = 0;
}

namespace {

// Matrices of at most the state's size on the stack (the update's temporaries: no heap allocation per iteration
// or per measurement).
using MatS = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kStateDim, kStateDim>;
using VecS = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kStateDim, 1>;

/// The indices of the states the update estimates.
std::vector<int> active_indices(const IekfOptions& opt) {
  std::vector<int> act;
  for (int i = 0; i < kStateDim; ++i)
    if (opt.active[static_cast<size_t>(i)]) act.push_back(i);
  return act;
}

/// The prior information P_a^-1 of the active block (symmetrised); false when P_a is not invertible.
bool prior_information(const StateMat& P_prior, const std::vector<int>& act, MatS& Pinv) {
  const int na = static_cast<int>(act.size());
  const MatS Pa = P_prior(act, act);
  Eigen::LDLT<MatS> ldlt_prior(Pa);
  if (ldlt_prior.info() != Eigen::Success) return false;
  Pinv = ldlt_prior.solve(MatS::Identity(na, na));
  Pinv = 0.5 * (Pinv + Pinv.transpose()).eval();
  return true;
}

/// After a step below convergence_eps: whether a model asks for another iteration (every model is asked).
bool any_wants_another_iteration(const std::vector<MeasurementModel*>& models, const State& x,
                                 const LinearizeContext& ctx) {
  bool again = false;
  for (auto* m : models) again = m->wants_another_iteration(x, ctx) || again;
  return again;
}

/// The posterior covariance: the inverse of the Gauss-Newton Hessian `Lambda` at the last linearisation point on
/// the active block, the prior's on the held states, no cross-covariance between the two (held states carry no
/// uncertainty).
StateMat posterior_covariance(const MatS& Lambda, const std::vector<int>& act, const IekfOptions& opt,
                              const StateMat& P_prior) {
  const int na = static_cast<int>(act.size());
  MatS Pa_post = Lambda.ldlt().solve(MatS::Identity(na, na));
  Pa_post = 0.5 * (Pa_post + Pa_post.transpose()).eval();
  StateMat Pp = P_prior;
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < na; ++j) Pp(act[static_cast<size_t>(i)], act[static_cast<size_t>(j)]) = Pa_post(i, j);
  for (int i = 0; i < kStateDim; ++i)
    for (int j = 0; j < kStateDim; ++j)
      if (opt.active[static_cast<size_t>(i)] != opt.active[static_cast<size_t>(j)]) Pp(i, j) = 0.0;
  return Pp;
}

}  // namespace

void NormalEquations::add(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixXd>& W, const BlockList& cols) {
  if (H.rows() <= kStateDim && H.cols() <= kStateDim) {
    const MatS HtW = H.transpose() * W;
    const MatS A = HtW * H;
    const VecS b = HtW * r;
    const VecS Wr = W * r;
    add_reduced(A, b, r.dot(Wr), static_cast<int>(r.size()), cols);
    return;
  }
  const Eigen::MatrixXd HtW = H.transpose() * W;
  add_reduced(HtW * H, HtW * r, r.dot(W * r), static_cast<int>(r.size()), cols);
}

void NormalEquations::add_reduced(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                                  double cost_k, int rows_k, const BlockList& cols) {
  const int nb = cols.size();
  for (int i = 0; i < nb; ++i) {
    HtWr.segment<3>(cols[i]) += b.segment<3>(3 * i);
    for (int j = 0; j < nb; ++j) HtWH.block<3, 3>(cols[i], cols[j]) += A.block<3, 3>(3 * i, 3 * j);
  }
  cost += cost_k;
  rows += rows_k;
}

IekfOptions make_iekf_options(const Config& c) {
  IekfOptions o;
  o.max_iterations = c.iekf.max_iterations;
  o.convergence_eps = c.iekf.convergence_eps;
  auto set_active = [&](int i, bool on) {
    for (int k = 0; k < 3; ++k) o.active[static_cast<size_t>(i + k)] = on;
  };
  set_active(idx::kGrav, c.init.gravity_std > 0.0);
  set_active(idx::kRotIL, c.T_I_L.estimate);
  set_active(idx::kPosIL, c.T_I_L.estimate);
  set_active(idx::kRotIU, false);
  set_active(idx::kPosIU, c.T_I_U.estimate);
  set_active(idx::kRotIW, c.T_I_W.estimate);
  set_active(idx::kPosIW, c.T_I_W.estimate);
  return o;
}

RowCounts counts_of(const UpdateResult& update, const std::vector<MeasurementModel*>& models,
                    const MeasurementModel* model) {
  const auto it = std::find(models.begin(), models.end(), model);
  const size_t i = static_cast<size_t>(it - models.begin());
  if (model == nullptr || it == models.end() || i >= update.counts.size()) return {};
  return update.counts[i];
}

UpdateResult iterated_update(State& x, StateMat& P, const std::vector<MeasurementModel*>& models,
                             const IekfOptions& opt) {
  UpdateResult res;
  const State x_prior = x;
  const StateMat P_prior = P;
  const std::vector<int> act = active_indices(opt);
  const int na = static_cast<int>(act.size());
  MatS Pinv(na, na);  // prior information on the active block
  if (!prior_information(P_prior, act, Pinv)) {
    res.ok = false;
    return res;
  }

  NormalEquations ne;
  LinearizeContext ctx;
  ctx.x_prior = &x_prior;
  ctx.P_prior = &P_prior;
  MatS Lambda(na, na);
  for (int it = 0; it < opt.max_iterations; ++it) {
    ctx.iteration = it;
    ne.clear();
    res.counts.resize(models.size());
    for (size_t i = 0; i < models.size(); ++i) res.counts[i] = models[i]->linearize(x, ctx, ne);
    const StateVec e_full = x.boxminus(x_prior);
    const StateMat J_full = boxminus_jacobian(e_full);
    const MatS J = J_full(act, act);
    const VecS e = e_full(act);
    const MatS JtPinv = J.transpose() * Pinv;
    Lambda = JtPinv * J + ne.HtWH(act, act);
    const VecS b = ne.HtWr(act) - JtPinv * e;
    const double prior_cost = e.dot(Pinv * e);
    if (it == 0) res.cost_before = prior_cost + ne.cost;
    res.cost_after = prior_cost + ne.cost;
    res.rows = ne.rows;
    Eigen::LDLT<MatS> ldlt(Lambda);
    if (ldlt.info() != Eigen::Success || ldlt.isNegative()) {
      res.ok = false;
      break;
    }
    const VecS delta = ldlt.solve(b);
    if (!delta.allFinite()) {
      res.ok = false;
      break;
    }
    StateVec dx = StateVec::Zero();
    dx(act) = delta;
    x = x.boxplus(dx);
    res.iterations = it + 1;
    if (dx.cwiseAbs().maxCoeff() < opt.convergence_eps && !any_wants_another_iteration(models, x, ctx)) {
      res.converged = true;
      break;
    }
  }
  if (res.ok) {
    P = posterior_covariance(Lambda, act, opt, P_prior);
  } else {  // the prior, unchanged
    x = x_prior;
    P = P_prior;
  }
  res.P_post = P;
  return res;
}

}  // namespace liuw
