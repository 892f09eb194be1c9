#include "liuw/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace liuw::sim {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Smoothstep pieces of the time law (same polynomial as SmoothSteps).
double h(double x) { return x * x * (3.0 - 2.0 * x); }
double dh(double x) { return 6.0 * x * (1.0 - x); }
double ih(double x) { return x * x * x - 0.5 * x * x * x * x; }

// Sum of sines a_i sin(k_i u + phase_i): the floor bumps, with exact derivatives in u.
struct Waves {
  double a[2], k[2], ph[2];
  double f(double u) const { return a[0] * std::sin(k[0] * u + ph[0]) + a[1] * std::sin(k[1] * u + ph[1]); }
  double d(double u) const {
    return a[0] * k[0] * std::cos(k[0] * u + ph[0]) + a[1] * k[1] * std::cos(k[1] * u + ph[1]);
  }
  double dd(double u) const {
    return -a[0] * k[0] * k[0] * std::sin(k[0] * u + ph[0]) - a[1] * k[1] * k[1] * std::sin(k[1] * u + ph[1]);
  }
};

Waves roll_waves(double amp, double lambda) {
  const double k = 2.0 * M_PI / lambda;
  return {{0.6 * amp, 0.4 * amp}, {k, k / 0.61}, {0.0, 1.3}};
}
Waves pitch_waves(double amp, double lambda) {
  const double k = 2.0 * M_PI / lambda;
  return {{0.6 * amp, 0.4 * amp}, {k / 1.37, k / 0.43}, {0.5, 2.1}};
}

// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rot_zyx(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double segment_length(const SegmentSpec& seg) {
  return seg.type == "arc" ? seg.radius * std::abs(seg.angle_deg) * kDeg : seg.length;
}
double segment_curvature(const SegmentSpec& seg) {
  return seg.type == "arc" ? (seg.angle_deg >= 0.0 ? 1.0 : -1.0) / seg.radius : 0.0;
}

}  // namespace

Trajectory::Trajectory(const Scenario& sc) {
  if (sc.tunnel.segments.empty() || sc.tunnel.segments.front().type != "straight") {
    throw ScenarioError("scenario " + sc.name + ": tunnel.segments must start with a straight");
  }
  if (!(sc.motion.speed > 0.0) || !(sc.motion.travel >= 0.0)) {
    throw ScenarioError("scenario " + sc.name + ": motion.speed must be > 0 and motion.travel >= 0");
  }
  roll_amp_ = sc.motion.roll_amp_deg * kDeg;
  pitch_amp_ = sc.motion.pitch_amp_deg * kDeg;
  wavelength_ = sc.motion.bump_wavelength;
  R_I_W_ = sc.wheel.extrinsic.q_I_X.toRotationMatrix();
  p_I_W_ = sc.wheel.extrinsic.p_I_X;
  speed_ = sc.motion.speed;
  travel_ = sc.motion.travel;
  t_still_ = sc.motion.still_start;
  t_ramp_ = std::max(1e-3, std::min(sc.motion.accel_time, travel_ / speed_));
  t_cruise_ = travel_ / speed_ - t_ramp_;
  duration_ = t_still_ + t_cruise_ + 2.0 * t_ramp_ + sc.motion.still_end;
  build_profiles(sc);
  build_table();
}

void Trajectory::build_profiles(const Scenario& sc) {
  const auto& segs = sc.tunnel.segments;
  psi0_ = sc.tunnel.heading_deg * kDeg;
  // W's start: p_G_W = p_G_I - R_G_W p_W_I with R_G_W at u = 0 (grade of segment 0, bumps at u = 0).
  const double g0 = segs.front().grade;
  const double theta0 = -std::atan(g0) + pitch_waves(pitch_amp_, wavelength_).f(0.0);
  const double phi0 = roll_waves(roll_amp_, wavelength_).f(0.0);
  const Eigen::Matrix3d R_G_W0 = rot_zyx(psi0_, theta0, phi0);
  const Eigen::Vector3d p_W_I = -R_I_W_.transpose() * p_I_W_;
  const Eigen::Vector3d p_G_W0 = sc.motion.p_G_I - R_G_W0 * p_W_I;
  const Eigen::Vector2d dir0(std::cos(psi0_), std::sin(psi0_));
  s_start_ = (p_G_W0.head<2>() - sc.tunnel.start.head<2>()).dot(dir0);
  if (s_start_ < 0.0 || s_start_ > segs.front().length) {
    throw ScenarioError("scenario " + sc.name + ": motion.p_G_I is not on the first tunnel segment");
  }
  xy0_ = p_G_W0.head<2>();
  z0_ = p_G_W0.z();
  // Curvature and grade: piecewise constant per segment, smoothed over turn_transition at each join.
  kappa_ = SmoothSteps(segment_curvature(segs.front()));
  grade_ = SmoothSteps(g0);
  const double width = std::max(1e-3, sc.motion.turn_transition);
  double s = 0.0;
  for (size_t i = 0; i + 1 < segs.size(); ++i) {
    s += segment_length(segs[i]);
    const double u = s - s_start_;
    const double dk = segment_curvature(segs[i + 1]) - segment_curvature(segs[i]);
    const double dg = (segs[i + 1].type == "arc" ? 0.0 : segs[i + 1].grade) -
                      (segs[i].type == "arc" ? 0.0 : segs[i].grade);
    if (dk != 0.0) kappa_.add_step(u, dk, width);
    if (dg != 0.0) grade_.add_step(u, dg, width);
  }
}

void Trajectory::build_table() {
  // Nodes every table_step_ of the planar position, integrated with 5-point Gauss-Legendre; interpolated by cubic
  // Hermite with the exact tangents (error ~1e-10 m).
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  table_length_ = travel_ + 1.0;
  const size_t n = static_cast<size_t>(std::ceil(table_length_ / table_step_)) + 1;
  table_.resize(n + 1);
  table_[0] = xy0_;
  for (size_t k = 0; k < n; ++k) {
    const double a = static_cast<double>(k) * table_step_, half = 0.5 * table_step_;
    Eigen::Vector2d acc = Eigen::Vector2d::Zero();
    for (int j = 0; j < 5; ++j) {
      const double psi = psi0_ + kappa_.integral(a + half + half * xg[j]);
      acc += wg[j] * Eigen::Vector2d(std::cos(psi), std::sin(psi));
    }
    table_[k + 1] = table_[k] + half * acc;
  }
}

Trajectory::PathPoint Trajectory::path(double u) const {
  PathPoint pp;
  pp.psi = psi0_ + kappa_.integral(u);
  const double uc = std::clamp(u, 0.0, table_length_);
  const size_t k = std::min(static_cast<size_t>(uc / table_step_), table_.size() - 2);
  const double ua = static_cast<double>(k) * table_step_;
  const double tau = (uc - ua) / table_step_;
  const double pa = psi0_ + kappa_.integral(ua), pb = psi0_ + kappa_.integral(ua + table_step_);
  const Eigen::Vector2d ma(std::cos(pa), std::sin(pa)), mb(std::cos(pb), std::sin(pb));
  const double t2 = tau * tau, t3 = t2 * tau;
  pp.xy = (2 * t3 - 3 * t2 + 1) * table_[k] + (t3 - 2 * t2 + tau) * table_step_ * ma +
          (-2 * t3 + 3 * t2) * table_[k + 1] + (t3 - t2) * table_step_ * mb;
  if (u != uc) pp.xy += (u - uc) * Eigen::Vector2d(std::cos(pp.psi), std::sin(pp.psi));  // outside: tangent
  return pp;
}

void Trajectory::time_law(double t, double& u, double& ud, double& udd) const {
  const double V = speed_, Ta = t_ramp_, Tc = t_cruise_;
  double tp = t - t_still_;
  u = ud = udd = 0.0;
  if (tp <= 0.0) return;
  if (tp < Ta) {
    const double x = tp / Ta;
    u = V * Ta * ih(x), ud = V * h(x), udd = V * dh(x) / Ta;
    return;
  }
  if (tp < Ta + Tc) {
    u = V * Ta * 0.5 + V * (tp - Ta), ud = V;
    return;
  }
  tp -= Ta + Tc;
  if (tp < Ta) {
    const double x = tp / Ta;
    u = V * Ta * 0.5 + V * Tc + V * Ta * (x - ih(x)), ud = V * (1.0 - h(x)), udd = -V * dh(x) / Ta;
    return;
  }
  u = travel_;
}

double Trajectory::time_at_distance(double d) const {
  d = std::clamp(d, 0.0, travel_);
  double lo = t_still_, hi = t_still_ + t_cruise_ + 2.0 * t_ramp_;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    double u, ud, udd;
    time_law(mid, u, ud, udd);
    (u < d ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TrueState Trajectory::state(double t) const {
  TrueState s;
  s.t = t;
  double u, ud, udd;
  time_law(t, u, ud, udd);
  s.u = u, s.u_dot = ud;
  const PathPoint pp = path(u);
  const double kap = kappa_.value(u), dkap = kappa_.derivative(u);
  const double g = grade_.value(u), dg = grade_.derivative(u), ddg = grade_.second_derivative(u);
  // Position, velocity and acceleration of W.
  const Eigen::Vector3d tan(std::cos(pp.psi), std::sin(pp.psi), g);
  const Eigen::Vector3d dtan(-std::sin(pp.psi) * kap, std::cos(pp.psi) * kap, dg);
  s.p_G_W = Eigen::Vector3d(pp.xy.x(), pp.xy.y(), z0_ + grade_.integral(u));
  s.v_G_W = ud * tan;
  const Eigen::Vector3d a_G_W = udd * tan + ud * ud * dtan;
  // Euler angles (ZYX) of W and their first and second time derivatives.
  const Waves rw = roll_waves(roll_amp_, wavelength_), pw = pitch_waves(pitch_amp_, wavelength_);
  const double q = 1.0 + g * g;
  const double th_u = -dg / q + pw.d(u);
  const double th_uu = -(ddg * q - 2.0 * g * dg * dg) / (q * q) + pw.dd(u);
  const double psi = pp.psi, th = -std::atan(g) + pw.f(u), ph = rw.f(u);
  const double psd = kap * ud, thd = th_u * ud, phd = rw.d(u) * ud;
  const double psdd = dkap * ud * ud + kap * udd, thdd = th_uu * ud * ud + th_u * udd,
               phdd = rw.dd(u) * ud * ud + rw.d(u) * udd;
  s.R_G_W = rot_zyx(psi, th, ph);
  const double sth = std::sin(th), cth = std::cos(th), sph = std::sin(ph), cph = std::cos(ph);
  s.w_W = Eigen::Vector3d(phd - psd * sth, thd * cph + psd * cth * sph, -thd * sph + psd * cth * cph);
  const Eigen::Vector3d alpha_W(
      phdd - psdd * sth - psd * thd * cth,
      thdd * cph - thd * phd * sph + psdd * cth * sph - psd * thd * sth * sph + psd * phd * cth * cph,
      -thdd * sph - thd * phd * cph + psdd * cth * cph - psd * thd * sth * cph - psd * phd * cth * sph);
  // The IMU as a point of the rigid body: p_G_I = p_G_W + R_G_W p_W_I.
  const Eigen::Vector3d p_W_I = -R_I_W_.transpose() * p_I_W_;
  s.R_G_I = s.R_G_W * R_I_W_.transpose();
  s.p_G_I = s.p_G_W + s.R_G_W * p_W_I;
  s.v_G_I = s.v_G_W + s.R_G_W * s.w_W.cross(p_W_I);
  s.a_G_I = a_G_W + s.R_G_W * (alpha_W.cross(p_W_I) + s.w_W.cross(s.w_W.cross(p_W_I)));
  s.w_I = R_I_W_ * s.w_W;
  return s;
}

}  // namespace liuw::sim
