#include "liuw/sim/smooth_steps.hpp"

#include <stdexcept>

namespace liuw::sim {

namespace {

// Smoothstep H(u) = 3u^2 - 2u^3 on u in [0, 1], its derivative and its antiderivative P(u) = u^3 - u^4 / 2.
double h(double u) { return u <= 0.0 ? 0.0 : (u >= 1.0 ? 1.0 : u * u * (3.0 - 2.0 * u)); }
double dh(double u) { return (u <= 0.0 || u >= 1.0) ? 0.0 : 6.0 * u * (1.0 - u); }
double ddh(double u) { return (u <= 0.0 || u >= 1.0) ? 0.0 : 6.0 - 12.0 * u; }
// Integral of H from u = 0 to u (in units of u).
double ih(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 0.5 + (u - 1.0);
  return u * u * u - 0.5 * u * u * u * u;
}

}  // namespace

void SmoothSteps::add_step(double at, double delta, double width) {
  if (!(width > 0.0)) throw std::invalid_argument("SmoothSteps: step width must be > 0");
  steps_.push_back({at, delta, width});
}

double SmoothSteps::value(double x) const {
  double f = base_;
  for (const Step& s : steps_) f += s.delta * h((x - s.at) / s.width + 0.5);
  return f;
}

double SmoothSteps::derivative(double x) const {
  double d = 0.0;
  for (const Step& s : steps_) d += s.delta * dh((x - s.at) / s.width + 0.5) / s.width;
  return d;
}

double SmoothSteps::second_derivative(double x) const {
  double d = 0.0;
  for (const Step& s : steps_) d += s.delta * ddh((x - s.at) / s.width + 0.5) / (s.width * s.width);
  return d;
}

double SmoothSteps::integral(double x) const {
  double f = base_ * x;
  for (const Step& s : steps_) {
    // The integral of a step from 0 to x is delta * width * (IH(u(x)) - IH(u(0))).
    const double u0 = (0.0 - s.at) / s.width + 0.5;
    const double ux = (x - s.at) / s.width + 0.5;
    f += s.delta * s.width * (ih(ux) - ih(u0));
  }
  return f;
}

}  // namespace liuw::sim
