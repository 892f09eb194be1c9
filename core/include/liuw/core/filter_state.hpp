// The filter's belief at one time: the state of eq. (2), its error-state covariance P (eq. 3) and its time.
#pragma once

#include "liuw/core/state.hpp"

namespace liuw {

struct FilterState {
  State x;
  StateMat P = StateMat::Zero();
  double t = 0.0;  ///< time of x and P [s]
};

}  // namespace liuw
