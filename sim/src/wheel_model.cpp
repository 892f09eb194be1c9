#include "liuw/sim/wheel_model.hpp"

#include <algorithm>
#include <cmath>

#include "liuw/sim/random.hpp"

namespace liuw::sim {

double true_wheel_speed(const TrueState& s) { return (s.R_G_W.transpose() * s.v_G_W).x(); }

double slip_factor(const SlipZone& z, double u) {
  if (!(z.ramp > 0.0)) return (u >= z.d_begin && u < z.d_end) ? 1.0 + z.slip : 1.0;  // a step (bit-identical)
  const double w = std::clamp(std::min(u - z.d_begin, z.d_end - u) / z.ramp, 0.0, 1.0);
  return 1.0 + z.slip * w;
}

std::vector<WheelSample> simulate_wheel(const Scenario& sc, const Trajectory& traj, double duration) {
  const WheelSpec& wh = sc.wheel;
  if (!(wh.rate > 0.0)) throw ScenarioError("scenario " + sc.name + ": wheel.rate must be > 0");
  const auto n = static_cast<size_t>(std::ceil(duration * wh.rate - 1e-9));
  Rng rng(derive_seed(sc.seed, Stream::kWheel));
  std::normal_distribution<double> gauss(0.0, 1.0);
  const bool noisy = !sc.noise_free;
  std::vector<WheelSample> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / wh.rate;
    const double n_speed = gauss(rng), n_yaw = gauss(rng);
    const TrueState s = traj.state(t);
    double speed = true_wheel_speed(s);
    const bool moving = s.u_dot > 1e-4;  // encoders read exactly 0 at rest
    if (noisy && moving) {
      speed *= 1.0 + wh.scale_error;
      for (const SlipZone& z : wh.slip_zones) speed *= slip_factor(z, s.u);
      const double sigma = wh.speed_noise_per_speed > 0.0 ? wh.speed_noise + wh.speed_noise_per_speed * std::abs(speed)
                                                          : wh.speed_noise;
      speed += sigma * n_speed;
    }
    for (const auto& w : sc.faults.wheel_slip) {
      if (w.window.contains(t)) speed *= 1.0 + w.slip;
    }
    for (const TimeWindow& w : sc.faults.wheel_stuck) {
      if (w.contains(t)) speed = 0.0;
    }
    WheelSample m;
    m.t = sc.t0 + t;
    m.v_W = Eigen::Vector3d(speed, 0.0, 0.0);
    m.yaw_rate = s.w_W.z() + (noisy && moving ? wh.yaw_rate_noise * n_yaw : 0.0);
    out.push_back(m);
  }
  return out;
}

}  // namespace liuw::sim
