// A piecewise-constant function of one variable whose jumps are smoothed by cubic smoothsteps (C1), with its
// derivative and its first integral in closed form. Used for the curvature kappa(s) and the floor grade g(s) of
// the drive, so that heading, position and the IMU's rates and accelerations are exact (no finite differences).
#pragma once

#include <vector>

namespace liuw::sim {

class SmoothSteps {
 public:
  /// f(x) = base for x far before every step; a step of `delta` centred at `at` ramps over `width` (> 0).
  explicit SmoothSteps(double base = 0.0) : base_(base) {}
  void add_step(double at, double delta, double width);

  double value(double x) const;
  double derivative(double x) const;
  double second_derivative(double x) const;
  /// Integral of f from 0 to x (x may be negative).
  double integral(double x) const;

 private:
  struct Step {
    double at, delta, width;
  };
  double base_;
  std::vector<Step> steps_;
};

}  // namespace liuw::sim
