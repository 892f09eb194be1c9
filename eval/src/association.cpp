#include "liuw/eval/association.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "liuw/eval/eval_error.hpp"

namespace liuw::eval {
namespace {

/// Index of the stamp nearest to t in sorted `stamps` (the first one on a tie, like numpy's argmin).
std::size_t nearest(const std::vector<double>& stamps, double t) {
  const auto upper = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (upper == stamps.begin()) return 0;
  if (upper == stamps.end()) return stamps.size() - 1;
  const auto after = static_cast<std::size_t>(upper - stamps.begin());
  return (std::abs(stamps[after - 1] - t) <= std::abs(stamps[after] - t)) ? after - 1 : after;
}

}  // namespace

AssociatedPair associate(const Trajectory& ref, const Trajectory& est, double max_diff) {
  if (!ref.has_stamps() || !est.has_stamps()) {
    throw EvalError("association by time needs stamped (TUM) trajectories");
  }
  const bool est_longer = est.size() > ref.size();
  const Trajectory& shorter = est_longer ? ref : est;
  const Trajectory& longer = est_longer ? est : ref;
  std::vector<std::size_t> ids_short;
  std::vector<std::size_t> ids_long;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const std::size_t j = nearest(longer.stamps, shorter.stamps[i]);
    if (std::abs(longer.stamps[j] - shorter.stamps[i]) <= max_diff) {
      ids_short.push_back(i);
      ids_long.push_back(j);
    }
  }
  if (ids_short.empty()) {
    std::ostringstream msg;
    msg << "no pose of the estimate associates with the ground truth within a max. time difference of "
        << max_diff << " s (estimate spans " << est.stamps.front() << ".." << est.stamps.back()
        << " s, ground truth " << ref.stamps.front() << ".." << ref.stamps.back() << " s)";
    throw EvalError(msg.str());
  }
  AssociatedPair pair;
  pair.ref = select(ref, est_longer ? ids_short : ids_long);
  pair.est = select(est, est_longer ? ids_long : ids_short);
  return pair;
}

AssociatedPair pair_by_index(const Trajectory& ref, const Trajectory& est) {
  if (ref.size() != est.size()) {
    throw EvalError("poses are paired by index (no timestamps) but the ground truth has " +
                    std::to_string(ref.size()) + " poses and the estimate " + std::to_string(est.size()));
  }
  return AssociatedPair{ref, est};
}

}  // namespace liuw::eval
