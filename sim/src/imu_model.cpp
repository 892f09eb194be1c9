#include "liuw/sim/imu_model.hpp"

#include <cmath>

#include "liuw/sim/random.hpp"

namespace liuw::sim {

namespace {
bool in_any(const std::vector<TimeWindow>& windows, double t) {
  for (const TimeWindow& w : windows) {
    if (w.contains(t)) return true;
  }
  return false;
}
}  // namespace

Eigen::Vector3d specific_force(const TrueState& s, double gravity) {
  return s.R_G_I.transpose() * (s.a_G_I + Eigen::Vector3d(0.0, 0.0, gravity));
}

std::vector<ImuSample> simulate_imu(const Scenario& sc, const Trajectory& traj, double duration) {
  const ImuSpec& imu = sc.imu;
  if (!(imu.rate > 0.0)) throw ScenarioError("scenario " + sc.name + ": imu.rate must be > 0");
  const double dt = 1.0 / imu.rate;
  const auto n = static_cast<size_t>(std::ceil(duration * imu.rate - 1e-9));
  Rng rng(derive_seed(sc.seed, Stream::kImu));
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto draw = [&]() { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)); };
  const bool noisy = !sc.noise_free;
  const StartTruth start = draw_start(sc);
  Eigen::Vector3d bg = start.gyro_bias, ba = start.accel_bias;
  const double sg = imu.gyro_noise * std::sqrt(imu.rate), sa = imu.accel_noise * std::sqrt(imu.rate);
  const double rg = imu.gyro_bias_rw * std::sqrt(dt), ra = imu.accel_bias_rw * std::sqrt(dt);
  std::vector<ImuSample> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    // Noise is drawn for every sample, emitted or not, so that a gap does not shift the later noise.
    const Eigen::Vector3d ng = draw(), na = draw(), wg = draw(), wa = draw();
    if (!in_any(sc.faults.imu_gap, t)) {
      const TrueState s = traj.state(t);
      ImuSample m;
      m.t = sc.t0 + t;
      m.gyro = s.w_I + bg + (noisy ? Eigen::Vector3d(sg * ng) : Eigen::Vector3d::Zero());
      m.accel = specific_force(s, imu.gravity) + ba + (noisy ? Eigen::Vector3d(sa * na) : Eigen::Vector3d::Zero());
      out.push_back(m);
    }
    if (noisy) bg += rg * wg, ba += ra * wa;
  }
  return out;
}

}  // namespace liuw::sim
