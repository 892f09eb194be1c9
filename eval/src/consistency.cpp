#include "liuw/eval/consistency.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/eval/text_lines.hpp"

namespace liuw::eval {
namespace {

constexpr std::array<const char*, 6> kCovAxes = {"rx", "ry", "rz", "px", "py", "pz"};

struct Row {
  double t = 0.0;
  std::string mode;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();  ///< [rot (body), pos (G)]
  Eigen::Matrix3d info = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());  ///< info_* in G
};

/// The name of covariance entry (i, j), i <= j, of the scans CSV.
std::string cov_column(int i, int j) {
  return i == j ? std::string("var_") + kCovAxes[i] : std::string("cov_") + kCovAxes[i] + "_" + kCovAxes[j];
}

std::vector<Row> read_rows(const std::string& path) {
  CsvReader csv(path, "scans CSV");
  const std::string hint = "a scans.csv of liuw run with the full pose covariance: var_* and cov_*";
  const char* pose_cols[] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
  std::vector<std::size_t> pose_idx;
  for (const char* c : pose_cols) pose_idx.push_back(csv.column(c, hint));
  std::size_t cov_idx[6][6];
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) {
      cov_idx[i][j] = cov_idx[j][i] = csv.column(cov_column(i, j), hint);
    }
  const std::size_t mode_idx = csv.column("mode", hint);
  const char* xyz = "xyz";
  std::size_t info_idx[3][3];
  bool has_info = true;
  for (int i = 0; i < 3 && has_info; ++i)
    for (int j = i; j < 3 && has_info; ++j) {
      const std::string name = std::string("info_") + xyz[i] + xyz[j];
      has_info = csv.has(name);
      if (has_info) info_idx[i][j] = info_idx[j][i] = csv.column(name);
    }
  std::vector<Row> rows;
  std::vector<std::string> f;
  while (csv.next(f)) {
    Row r;
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = csv.number(f, pose_idx[static_cast<size_t>(k)]);
    r.t = v[0];
    r.p = Eigen::Vector3d(v[1], v[2], v[3]);
    r.q = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) r.P(i, j) = csv.number(f, cov_idx[i][j]);
    if (has_info)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.info(i, j) = csv.number(f, info_idx[i][j]);
    r.mode = trim(f[mode_idx]);
    rows.push_back(r);
  }
  if (rows.empty()) throw EvalError(where(path, 0, "no scan rows"));
  return rows;
}

/// The ground-truth pose at t (linear position, slerp rotation); false outside its span.
bool gt_at(const Trajectory& gt, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) {
  const std::optional<Bracket> b = bracket(gt, t);
  if (!b) return false;
  p = (1.0 - b->a) * gt.poses[b->i].p_G_I + b->a * gt.poses[b->j].p_G_I;
  q = Eigen::Quaterniond(gt.poses[b->i].R_G_I).slerp(b->a, Eigen::Quaterniond(gt.poses[b->j].R_G_I));
  return true;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void summarise(ConsistencyResult& r) {
  for (auto& a : r.axes) a = AxisConsistency{};
  std::vector<double> pose, position;
  for (const ScanConsistency& s : r.scans) {
    for (std::size_t k = 0; k < kConsistencyAxes.size(); ++k) {
      AxisConsistency& a = r.axes[k];
      const double u = s.error[k] / s.sigma[k];
      ++a.n;
      a.within_3sigma += std::abs(u) <= 3.0 ? 1 : 0;
      a.sum_sq_normalized += u * u;
      a.max_abs_error = std::max(a.max_abs_error, std::abs(s.error[k]));
    }
    pose.push_back(s.nees_pose);
    position.push_back(s.nees_position);
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  };
  r.nees_pose_mean = mean(pose);
  r.nees_pose_median = median(pose);
  r.nees_position_mean = mean(position);
  r.nees_position_median = median(position);
}

}  // namespace

double AxisConsistency::rms_normalized() const { return n ? std::sqrt(sum_sq_normalized / double(n)) : 0.0; }

bool has_pose_covariance(const std::string& scans_path) {
  const CsvReader csv(scans_path, "scans CSV");
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j)
      if (!csv.has(cov_column(i, j))) return false;
  return true;
}

ConsistencyResult evaluate_consistency(const std::string& scans_path, const Trajectory& gt) {
  if (!gt.has_stamps()) throw EvalError("--scans needs a TUM ground truth (with times)");
  std::vector<double> path_length(gt.size(), 0.0);  // cumulative ground-truth distance
  for (std::size_t i = 1; i < gt.size(); ++i)
    path_length[i] = path_length[i - 1] + (gt.poses[i].p_G_I - gt.poses[i - 1].p_G_I).norm();
  ConsistencyResult res;
  for (const Row& r : read_rows(scans_path)) {
    if (r.mode == "INIT") continue;
    Eigen::Vector3d p_gt;
    Eigen::Quaterniond q_gt;
    Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(r.P);
    if (!gt_at(gt, r.t, p_gt, q_gt) || llt.info() != Eigen::Success) {
      ++res.skipped;
      continue;
    }
    const Eigen::Matrix3d R_gt = q_gt.toRotationMatrix();
    const double yaw = std::atan2(R_gt(1, 0), R_gt(0, 0));
    Eigen::Matrix3d axes;  // rows: along, lateral, vertical (from the ground truth's heading)
    axes.row(0) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    axes.row(1) = Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0.0);
    axes.row(2) = Eigen::Vector3d::UnitZ();
    Eigen::Matrix<double, 6, 1> e;  // [rot (body), pos (G)], the order of P
    e.head<3>() = log_so3(R_gt.transpose() * r.q.toRotationMatrix());
    e.tail<3>() = r.p - p_gt;
    ScanConsistency s;
    s.t = r.t;
    s.mode = r.mode;
    const Eigen::Matrix3d Ppp = axes * r.P.bottomRightCorner<3, 3>() * axes.transpose();
    const Eigen::Vector3d e_p = axes * e.tail<3>();
    for (int k = 0; k < 3; ++k) {
      s.error[static_cast<size_t>(k)] = e_p(k);
      s.sigma[static_cast<size_t>(k)] = std::sqrt(Ppp(k, k));
      s.error[static_cast<size_t>(3 + k)] = e(k);
      s.sigma[static_cast<size_t>(3 + k)] = std::sqrt(r.P(k, k));
      s.error[static_cast<size_t>(6 + k)] = e(3 + k);  // G's x, y, z
      s.sigma[static_cast<size_t>(6 + k)] = std::sqrt(r.P(3 + k, 3 + k));
    }
    const auto it = std::lower_bound(gt.stamps.begin(), gt.stamps.end(), r.t);
    s.distance = path_length[std::min<std::size_t>(static_cast<std::size_t>(it - gt.stamps.begin()), gt.size() - 1)];
    const Eigen::Vector3d u = axes.row(0).transpose();
    s.info_along = u.dot(r.info * u);
    s.nees_pose = e.dot(llt.solve(e));
    s.nees_position = e.tail<3>().dot(r.P.bottomRightCorner<3, 3>().ldlt().solve(e.tail<3>()));
    res.scans.push_back(s);
  }
  if (res.scans.empty()) {
    throw EvalError(where(scans_path, 0, "no scan inside the ground truth's time span (or no valid covariance)"));
  }
  summarise(res);
  res.drops = information_drops(res.scans);
  return res;
}

InformationDrops information_drops(const std::vector<ScanConsistency>& scans, double factor, std::size_t min_scans) {
  InformationDrops d;
  d.factor = factor;
  std::vector<double> levels;
  for (const auto& s : scans)
    if (std::isfinite(s.info_along) && s.info_along > 0.0) levels.push_back(s.info_along);
  if (!levels.empty()) {
    std::sort(levels.begin(), levels.end());
    d.reference = levels[static_cast<std::size_t>(0.9 * static_cast<double>(levels.size() - 1))];
  }
  // Runs of consecutive scans for which `in(s)` holds, at least `min_len` long.
  auto runs = [&](auto in, std::size_t min_len) {
    std::vector<ScanInterval> out;
    std::size_t b = 0, n = 0;
    for (std::size_t i = 0; i <= scans.size(); ++i) {
      if (i < scans.size() && in(scans[i])) {
        if (n++ == 0) b = i;
        continue;
      }
      if (n >= min_len) out.push_back({scans[b].t, scans[i - 1].t, scans[b].distance, scans[i - 1].distance});
      n = 0;
    }
    return out;
  };
  if (d.reference > 0.0) {
    const double low = d.reference / factor;
    d.low_info = runs([&](const ScanConsistency& s) { return std::isfinite(s.info_along) && s.info_along < low; },
                      min_scans);
  }
  d.liw = runs([](const ScanConsistency& s) { return s.mode == "LIW"; }, 1);
  return d;
}

ConsistencyResult pool(const std::vector<ConsistencyResult>& runs) {
  ConsistencyResult p;
  for (const auto& r : runs) {
    p.scans.insert(p.scans.end(), r.scans.begin(), r.scans.end());
    p.skipped += r.skipped;
  }
  summarise(p);
  return p;
}

std::string format_consistency(const ConsistencyResult& r) {
  std::ostringstream o;
  char buf[200];
  o << "consistency: " << r.scans.size() << " scans (" << r.skipped << " skipped)\n";
  std::snprintf(buf, sizeof buf, "%-10s %8s %14s %16s %14s\n", "axis", "n", "within 3 sigma", "RMS(e / sigma)",
                "max |e|");
  o << buf;
  for (std::size_t k = 0; k < kConsistencyAxes.size(); ++k) {
    const AxisConsistency& a = r.axes[k];
    const std::string name = k < 6 ? kConsistencyAxes[k] : std::string(kConsistencyAxes[k]) + " (G)";
    std::snprintf(buf, sizeof buf, "%-10s %8zu %13.1f%% %16.3f %14.4f %s\n", name.c_str(), a.n,
                  100.0 * a.share_within_3sigma(), a.rms_normalized(), a.max_abs_error,
                  is_rotation_axis(k) ? "rad" : "m");
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "NEES pose (6 dof): mean %.2f, median %.2f; position (3 dof): mean %.2f, median %.2f\n",
                r.nees_pose_mean, r.nees_pose_median, r.nees_position_mean, r.nees_position_median);
  o << buf;
  const InformationDrops& d = r.drops;
  if (d.reference > 0.0 || !d.liw.empty()) {
    std::snprintf(buf, sizeof buf, "LIW and the along-roadway LiDAR information (structured level %.4g /m^2, low: below 1/%g of it)\n",
                  d.reference, d.factor);
    o << buf;
    auto list = [&](const char* name, const std::vector<ScanInterval>& v) {
      o << "  " << name << ":" << (v.empty() ? " none" : "") << "\n";
      for (const auto& i : v) {
        std::snprintf(buf, sizeof buf, "    t %9.2f .. %9.2f s   s %8.1f .. %8.1f m\n", i.t_begin, i.t_end, i.s_begin,
                      i.s_end);
        o << buf;
      }
    };
    list("LIW", d.liw);
    list("low information", d.low_info);
  }
  return o.str();
}

std::string consistency_json(const ConsistencyResult& r) {
  std::ostringstream o;
  o << "{\"axes\": {";
  for (std::size_t k = 0; k < kConsistencyAxes.size(); ++k) {
    const AxisConsistency& a = r.axes[k];
    o << (k ? ", " : "") << "\"" << kConsistencyAxes[k] << "\": {\"n\": " << a.n
      << ", \"within_3sigma\": " << a.within_3sigma << ", \"share_within_3sigma\": " << json_number(a.share_within_3sigma())
      << ", \"rms_normalized\": " << json_number(a.rms_normalized()) << ", \"max_abs_error\": " << json_number(a.max_abs_error)
      << "}";
  }
  o << "}, \"scans\": " << r.scans.size() << ", \"skipped\": " << r.skipped
    << ", \"nees_pose_mean\": " << json_number(r.nees_pose_mean) << ", \"nees_pose_median\": " << json_number(r.nees_pose_median)
    << ", \"nees_position_mean\": " << json_number(r.nees_position_mean)
    << ", \"nees_position_median\": " << json_number(r.nees_position_median)
    << ", \"info_reference\": " << json_number(r.drops.reference);
  auto intervals = [&](const char* name, const std::vector<ScanInterval>& v) {
    o << ", \"" << name << "\": [";
    for (std::size_t i = 0; i < v.size(); ++i)
      o << (i ? ", " : "") << "{\"t_begin\": " << json_number(v[i].t_begin) << ", \"t_end\": " << json_number(v[i].t_end)
        << ", \"s_begin\": " << json_number(v[i].s_begin) << ", \"s_end\": " << json_number(v[i].s_end) << "}";
    o << "]";
  };
  intervals("liw", r.drops.liw);
  intervals("low_info", r.drops.low_info);
  o << "}";
  return o.str();
}

void write_consistency_csv(const ConsistencyResult& r, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw EvalError(where(path, 0, "cannot write the consistency CSV"));
  out << "t,mode";
  for (const char* a : kConsistencyAxes) out << ",e_" << a << ",sigma_" << a;
  out << ",nees_pose,nees_position,distance,info_along\n";
  char buf[64];
  for (const ScanConsistency& s : r.scans) {
    std::snprintf(buf, sizeof buf, "%.6f", s.t);
    out << buf << "," << s.mode;
    for (std::size_t k = 0; k < kConsistencyAxes.size(); ++k) {
      std::snprintf(buf, sizeof buf, ",%.9g,%.9g", s.error[k], s.sigma[k]);
      out << buf;
    }
    std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.6f,%.9g\n", s.nees_pose, s.nees_position, s.distance, s.info_along);
    out << buf;
  }
  if (!out) throw EvalError(where(path, 0, "write failed"));
}

}  // namespace liuw::eval
