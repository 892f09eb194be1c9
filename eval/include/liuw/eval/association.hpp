// Time association of two stamped trajectories, as evo's sync.associate_trajectories does it.
#pragma once

#include "liuw/eval/trajectory.hpp"

namespace liuw::eval {

/// Both trajectories reduced to their associated poses: ref.poses[k] goes with est.poses[k].
struct AssociatedPair {
  Trajectory ref;
  Trajectory est;
};

/// evo's rule: for each stamp of the SHORTER trajectory (ties: ref counts as shorter) take the nearest
/// stamp of the longer one (first on ties) and keep the pair when |dt| <= max_diff. Throws EvalError when
/// nothing associates. Both must have stamps.
AssociatedPair associate(const Trajectory& ref, const Trajectory& est, double max_diff);

/// KITTI-style pairing by index; throws EvalError when the sizes differ.
AssociatedPair pair_by_index(const Trajectory& ref, const Trajectory& est);

}  // namespace liuw::eval
