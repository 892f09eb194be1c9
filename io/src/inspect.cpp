// `liuw inspect`: one pass over every message of a bag, decoding what liuw reads with the same decoders as
// `liuw run` (clouds sampled evenly, everything else in full), then the report and the starter config.
#include "liuw/io/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

#include "container.hpp"
#include "liuw/io/config_yaml.hpp"
#include "livox.hpp"
#include "msg_decode.hpp"
#include "topic_roles.hpp"

namespace liuw::io {
namespace {

using detail::Kind;

constexpr double kStandardGravity = 9.80665;

struct StopReading {};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string num(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// What one cloud topic accumulates during the read.
struct CloudAcc {
  CloudStats s;
  size_t index = 0, stride = 1;
  std::unique_ptr<detail::LivoxDecoder> livox;
  std::vector<double> points, sweeps, backward, gaps;
  std::map<std::string, size_t> stamp_at;
  double last_t = -1.0;
  bool layout_done = false;
  size_t constant = 0;
};

struct ImuAcc {
  ImuStats s;
  std::vector<ImuSample> samples;
  std::string first_error;
};

/// Where header.stamp lies relative to the sweep [t0, t1].
std::string stamp_position(double stamp, double t0, double t1) {
  const double tol = std::max(1e-4, 0.05 * (t1 - t0));
  if (std::abs(stamp - t0) <= tol) return "start";
  if (std::abs(stamp - t1) <= tol) return "end";
  if (stamp > t0 && stamp < t1) return "middle";
  return stamp < t0 ? "before" : "after";
}

void analyse_scan(const LidarScan& scan, double stamp, CloudAcc& a) {
  a.points.push_back(static_cast<double>(scan.points.size()));
  a.sweeps.push_back(scan.t_end - scan.t_start);
  size_t back = 0;
  for (size_t i = 1; i < scan.points.size(); ++i) back += scan.points[i].dt < scan.points[i - 1].dt ? 1 : 0;
  a.backward.push_back(static_cast<double>(back));
  if (back == 0) ++a.s.ordered;
  if (!scan.points.empty()) ++a.stamp_at[stamp_position(stamp, scan.t_start, scan.t_end)];
}

std::string fields_text(const PointCloud2View& v) {
  std::string out;
  for (const PointFieldView& f : v.fields) {
    out += (out.empty() ? "" : " ") + f.name + ":" + datatype_name(f.datatype) + "@" + std::to_string(f.offset);
    if (f.count != 1) out += "x" + std::to_string(f.count);
  }
  return out;
}

void decode_cloud(const detail::RawMessage& m, CloudAcc& a, LidarScan& scan, PointCloud2View& view) {
  DecodeOptions require;  // time_policy require, as liuw run defaults to
  DecodeOptions uniform{true, a.s.period > 0 ? a.s.period : 0.1};
  double stamp = 0.0;
  if (a.livox) {
    detail::LivoxFrameInfo fi;
    try {
      a.livox->decode(m.data, m.size, require, scan, &fi);
    } catch (const DecodeError& e) {
      const std::string why = e.what();
      if (why.find("same time") != std::string::npos) ++a.constant;
      throw;
    }
    if (!fi.timebase_on_header_clock) a.s.livox_timebase_on_header_clock = false;
    stamp = fi.header_stamp;
  } else {
    detail::WireReader r = detail::WireReader::make(m.wire, m.data, m.size);
    std::string frame;
    detail::decode_pointcloud2_view(r, view, &frame);
    if (!a.layout_done) {
      a.layout_done = true;
      a.s.fields = fields_text(view);
      a.s.point_step = view.point_step;
      a.s.big_endian = view.is_bigendian;
      a.s.frame_id = frame;
      a.s.time = describe_time_field(view);
    }
    stamp = view.stamp;
    try {
      decode_pointcloud2(view, require, scan);
    } catch (const DecodeError& e) {
      const std::string why = e.what();
      const bool constant = why.find("same time") != std::string::npos;
      const bool missing = why.find("no per-point time field") != std::string::npos;
      if (!constant && !missing) throw;
      if (constant) ++a.constant;
      if (a.s.first_error.empty()) a.s.first_error = why;
      ++a.s.failed;
      decode_pointcloud2(view, uniform, scan);  // still count the points
      a.points.push_back(static_cast<double>(scan.points.size()));
      return;
    }
  }
  ++a.s.decoded;
  analyse_scan(scan, stamp, a);
}

/// The first still second of the IMU data (or the stillest one): gravity, units and rest noise.
void analyse_imu(ImuAcc& a) {
  ImuStats& s = a.s;
  const std::vector<ImuSample>& v = a.samples;
  s.samples = v.size();
  if (v.size() < 20) return;
  const double span = v.back().t - v.front().t;
  s.rate_hz = span > 0 ? static_cast<double>(v.size() - 1) / span : 0.0;
  for (size_t i = 1; i < v.size(); ++i) {
    if (!(v[i].t > v[i - 1].t)) ++s.backwards;
    s.max_gap = std::max(s.max_gap, v[i].t - v[i - 1].t);
  }
  const size_t w = std::max<size_t>(20, static_cast<size_t>(std::lround(s.rate_hz * 1.0)));
  if (v.size() < w) return;
  struct Window {
    size_t begin;
    double mean_norm, std_norm, mean_rate;
  };
  auto window = [&](size_t b) {
    double sum = 0, sum2 = 0, rate = 0;
    for (size_t i = b; i < b + w; ++i) {
      const double n = v[i].accel.norm();
      sum += n;
      sum2 += n * n;
      rate += v[i].gyro.norm();
    }
    const double mean = sum / static_cast<double>(w);
    return Window{b, mean, std::sqrt(std::max(0.0, sum2 / static_cast<double>(w) - mean * mean)),
                  rate / static_cast<double>(w)};
  };
  const size_t step = std::max<size_t>(1, w / 4);
  const double horizon = v.front().t + 60.0;
  Window best{0, 0, 1e300, 0};
  bool found = false;
  for (size_t b = 0; b + w <= v.size() && v[b].t < horizon; b += step) {
    const Window cur = window(b);
    if (cur.std_norm < 0.01 * cur.mean_norm && cur.mean_rate < 0.05) {
      best = cur;
      found = true;
      break;
    }
    if (cur.std_norm < best.std_norm) best = cur;
  }
  s.rest_found = found;
  s.rest_t0 = v[best.begin].t;
  s.rest_t1 = v[best.begin + w - 1].t;
  s.gravity = best.mean_norm;
  s.unit = s.gravity > 9.0 && s.gravity < 10.6 ? "m/s^2" : s.gravity > 0.9 && s.gravity < 1.1 ? "g" : "unknown";
  const double to_si = s.unit == "g" ? kStandardGravity : 1.0;
  for (int k = 0; k < 3; ++k) {
    double sum = 0, sum2 = 0;
    for (size_t i = best.begin; i < best.begin + w; ++i) {
      sum += v[i].gyro[k];
      sum2 += v[i].gyro[k] * v[i].gyro[k];
    }
    const double mean = sum / static_cast<double>(w);
    s.gyro_mean[k] = mean;
    s.gyro_std[k] = std::sqrt(std::max(0.0, sum2 / static_cast<double>(w) - mean * mean));
  }
  // White noise of density q sampled at f Hz has a standard deviation of q sqrt(f).
  const double sqrt_rate = std::sqrt(std::max(s.rate_hz, 1e-9));
  s.gyro_density = (s.gyro_std[0] + s.gyro_std[1] + s.gyro_std[2]) / 3.0 / sqrt_rate;
  s.accel_std = best.std_norm * to_si;
  s.accel_density = s.accel_std / sqrt_rate;
}

}  // namespace

Inspection inspect_bag(const std::string& path, const InspectOptions& opt) {
  std::unique_ptr<detail::Container> c = detail::open_container(path);
  Inspection ins;
  ins.source = c->info();
  c->on_warning = [&ins](const std::string& w) { ins.warnings.push_back(w); };
  std::map<const TopicInfo*, size_t> topic_index;
  std::map<const TopicInfo*, CloudAcc> clouds;
  std::map<const TopicInfo*, ImuAcc> imus;
  std::map<const TopicInfo*, UwbRangeStats> ranges;
  std::map<const TopicInfo*, WheelStats> wheels;
  for (const TopicInfo& t : c->info().topics) {
    TopicStats ts;
    ts.info = t;
    ts.note = detail::unsupported_type_note(t.type);
    topic_index[&t] = ins.topics.size();
    ins.topics.push_back(ts);
    const auto kind = detail::kind_of_type(t.type);
    if (!kind) continue;
    if (*kind == Kind::kCloud || *kind == Kind::kLivox) {
      CloudAcc& a = clouds[&t];
      a.s.topic = t.name;
      a.s.type = t.type;
      a.stride = std::max<size_t>(1, (t.count + opt.max_clouds - 1) / std::max<size_t>(1, opt.max_clouds));
      if (*kind == Kind::kLivox) {
        a.s.livox = true;
        a.s.livox_definition = t.definition.empty() ? "built in (the bag carries none)" : "the bag's";
        try {
          a.livox = std::make_unique<detail::LivoxDecoder>(
              t.type, t.definition, t.encoding == "ros1" ? detail::Wire::kRos1 : detail::Wire::kCdr);
          a.s.fields = a.livox->point_fields();
          a.s.time = {true, "offset_time", "uint32", "from timebase", "ns"};
        } catch (const DecodeError& e) {
          a.s.first_error = e.what();
        }
      }
    } else if (*kind == Kind::kImu) {
      imus[&t].s.topic = t.name;
    } else if (*kind == Kind::kUwbRange) {
      ranges[&t].topic = t.name;
    } else if (*kind == Kind::kUwbPosition) {
      ins.uwb_positions.push_back(t.name);
    } else {
      WheelStats& w = wheels[&t];
      w.topic = t.name;
      w.type = t.type;
    }
  }
  std::map<const TopicInfo*, double> uwb_first, wheel_first;
  LidarScan scan;
  PointCloud2View view;
  const double t_begin = c->info().t_begin;
  double t_max = t_begin;
  try {
    c->read({}, detail::TimeWindow{}, [&](const detail::RawMessage& m) {
      if (opt.max_seconds > 0.0 && m.t > t_begin + opt.max_seconds) throw StopReading{};
      t_max = std::max(t_max, m.t);
      TopicStats& ts = ins.topics[topic_index.at(m.topic)];
      if (ts.seen++ == 0) ts.t_first = m.t;
      ts.t_last = m.t;
      if (auto it = clouds.find(m.topic); it != clouds.end()) {
        CloudAcc& a = it->second;
        if (a.last_t >= 0.0) a.gaps.push_back(m.t - a.last_t);
        a.last_t = m.t;
        if (a.index++ % a.stride != 0 || (a.s.livox && !a.livox)) return;
        try {
          decode_cloud(m, a, scan, view);
        } catch (const DecodeError& e) {
          ++a.s.failed;
          if (a.s.first_error.empty()) a.s.first_error = std::string(e.what()) + " (" + c->describe(m) + ")";
        }
      } else if (auto im = imus.find(m.topic); im != imus.end()) {
        try {
          detail::WireReader r = detail::WireReader::make(m.wire, m.data, m.size);
          im->second.samples.push_back(detail::decode_imu(r));
        } catch (const DecodeError& e) {
          ++im->second.s.failed;
        }
      } else if (auto ur = ranges.find(m.topic); ur != ranges.end()) {
        UwbRangeStats& u = ur->second;
        try {
          detail::WireReader r = detail::WireReader::make(m.wire, m.data, m.size);
          const UwbRange range = detail::decode_range(r);
          ++u.anchors[range.anchor_id];
          u.min_range = u.ranges == 0 ? range.range : std::min(u.min_range, range.range);
          u.max_range = std::max(u.max_range, range.range);
          ++u.ranges;
        } catch (const DecodeError& e) {
          if (u.failed++ == 0) u.first_error = e.what();
        }
      } else if (auto wh = wheels.find(m.topic); wh != wheels.end()) {
        WheelStats& w = wh->second;
        try {
          detail::WireReader r = detail::WireReader::make(m.wire, m.data, m.size);
          const bool odom = detail::kind_of_type(m.topic->type) == Kind::kWheelOdometry;
          const WheelSample s = odom ? detail::decode_odometry(r) : detail::decode_twist_stamped(r);
          w.max_speed = std::max(w.max_speed, std::abs(s.v_W.x()));
          ++w.samples;
        } catch (const DecodeError&) {
          ++w.failed;
        }
      }
    });
  } catch (const StopReading&) {
    ins.warnings.push_back("read only the first " + num(opt.max_seconds) + " s of the bag (--max-seconds)");
  } catch (const BagError& e) {
    ins.read_error = e.what();
  }
  ins.seconds_read = t_max - t_begin;
  for (TopicStats& ts : ins.topics) {
    if (ts.seen > 1 && ts.t_last > ts.t_first) ts.rate_hz = static_cast<double>(ts.seen - 1) / (ts.t_last - ts.t_first);
  }
  for (auto& kv : clouds) {
    CloudAcc& a = kv.second;
    a.s.period = median(a.gaps);
    a.s.time_constant = a.constant > 0;
    if (!a.points.empty()) {
      a.s.points_median = median(a.points);
      a.s.points_min = *std::min_element(a.points.begin(), a.points.end());
      a.s.points_max = *std::max_element(a.points.begin(), a.points.end());
    }
    if (!a.sweeps.empty()) {
      a.s.sweep_median = median(a.sweeps);
      a.s.sweep_min = *std::min_element(a.sweeps.begin(), a.sweeps.end());
      a.s.sweep_max = *std::max_element(a.sweeps.begin(), a.sweeps.end());
    }
    a.s.backward_median = median(a.backward);
    size_t best = 0;
    for (const auto& sa : a.stamp_at) {
      if (sa.second > best) best = sa.second, a.s.stamp_at = sa.first;
    }
    ins.clouds.push_back(a.s);
  }
  for (auto& kv : imus) {
    analyse_imu(kv.second);
    ins.imus.push_back(kv.second.s);
  }
  for (auto& kv : ranges) {
    UwbRangeStats& u = kv.second;
    const TopicStats& ts = ins.topics[topic_index.at(kv.first)];
    u.rate_hz = ts.rate_hz;
    ins.uwb_ranges.push_back(u);
  }
  for (auto& kv : wheels) {
    WheelStats& w = kv.second;
    w.rate_hz = ins.topics[topic_index.at(kv.first)].rate_hz;
    ins.wheels.push_back(w);
  }
  for (const std::string& n : c->info().notes) {
    if (std::find(ins.warnings.begin(), ins.warnings.end(), n) == ins.warnings.end()) ins.warnings.push_back(n);
  }
  return ins;
}

std::string format_inspection(const Inspection& ins) {
  std::ostringstream o;
  const SourceInfo& s = ins.source;
  const double span = s.t_end - s.t_begin;
  o << s.path << ": " << s.format << ", " << fixed(span, 3) << " s of data (" << fixed(s.t_begin, 3) << " .. "
    << fixed(s.t_end, 3) << ")\n";
  o << "  container: " << s.details << "\n";
  o << "  indexed: " << (s.indexed ? "yes" : "no (topics listed from a scan of the file)")
    << "; truncated: " << (s.truncated ? "yes (" + s.truncation + ")" : std::string("no")) << "\n";
  if (!ins.read_error.empty()) o << "  read ended early: " << ins.read_error << "\n";
  o << "topics (" << ins.topics.size() << "):\n";
  size_t wn = 5, wt = 4;
  for (const TopicStats& t : ins.topics) {
    wn = std::max(wn, t.info.name.size());
    wt = std::max(wt, t.info.type.size());
  }
  for (const TopicStats& t : ins.topics) {
    o << "  " << t.info.name << std::string(wn - t.info.name.size() + 2, ' ') << t.info.type
      << std::string(wt - t.info.type.size() + 2, ' ') << std::to_string(t.info.count) << " msgs";
    if (t.rate_hz > 0) o << ", " << fixed(t.rate_hz, 2) << " Hz";
    if (t.seen > 0) o << ", " << fixed(t.t_last - t.t_first, 3) << " s span";
    o << "\n";
  }
  for (const CloudStats& c : ins.clouds) {
    o << "LiDAR " << c.topic << " (" << c.type << "): " << c.decoded << " clouds decoded";
    if (c.failed) o << ", " << c.failed << " failed";
    o << "\n";
    if (c.livox) {
      o << "  Livox CustomMsg, definition: " << c.livox_definition << "; point fields: " << c.fields << "\n";
    } else {
      o << "  fields: " << c.fields << " (point_step " << c.point_step << ", " << (c.big_endian ? "big" : "little")
        << "-endian), frame " << (c.frame_id.empty() ? "\"\"" : c.frame_id) << "\n";
    }
    if (c.time.present) {
      o << "  time field: " << c.time.name << " (" << c.time.datatype << ", " << c.time.reference << ", " << c.time.unit
        << ")";
      if (c.time_constant) o << ": CONSTANT (one value per cloud): needs lidar.time_policy: uniform";
      o << "\n";
    } else {
      o << "  time field: none: needs lidar.time_policy: uniform (a uniform sweep of scan_period)\n";
    }
    if (c.livox && !c.livox_timebase_on_header_clock) {
      o << "  timebase is not on the header's clock (LiDAR not time-synchronised): point times from header.stamp\n";
    }
    if (c.decoded > 0) {
      o << "  header.stamp at the sweep " << c.stamp_at << "; sweep spread " << fixed(c.sweep_median, 4) << " s (min "
        << fixed(c.sweep_min, 4) << ", max " << fixed(c.sweep_max, 4) << ")\n";
    }
    if (c.period > 0) o << "  period " << fixed(c.period, 4) << " s (" << fixed(1.0 / c.period, 2) << " Hz)\n";
    if (c.points_median > 0) {
      o << "  points per scan: " << fixed(c.points_median, 0) << " median (min " << fixed(c.points_min, 0) << ", max "
        << fixed(c.points_max, 0) << ")\n";
    }
    if (c.decoded > 0) {
      if (c.ordered == c.decoded) {
        o << "  time-ordered: yes (every decoded cloud)\n";
      } else {
        o << "  time-ordered: no (" << c.decoded - c.ordered << " of " << c.decoded << " clouds; median "
          << fixed(c.backward_median, 0) << " points per cloud earlier than the point before)\n";
      }
    }
    if (!c.first_error.empty()) o << "  first error: " << c.first_error << "\n";
  }
  for (const ImuStats& m : ins.imus) {
    o << "IMU " << m.topic << ": " << m.samples << " samples at " << fixed(m.rate_hz, 1) << " Hz";
    if (m.failed) o << ", " << m.failed << " failed to decode";
    o << "; "
      << (m.backwards ? std::to_string(m.backwards) + " stamps not increasing" : std::string("stamps increasing"))
      << ", max gap " << fixed(m.max_gap, 4) << " s\n";
    if (m.unit.empty()) continue;
    o << "  " << (m.rest_found ? "at rest" : "no still second in the first 60 s; stillest")
      << " t = " << fixed(m.rest_t0 - ins.source.t_begin, 2) << " .. " << fixed(m.rest_t1 - ins.source.t_begin, 2)
      << " s: |accel| = " << fixed(m.gravity, 4);
    if (m.unit == "m/s^2") o << " -> m/s^2 (imu.accel_scale 1)\n";
    if (m.unit == "g") o << " -> in g: set imu.accel_scale: 9.80665\n";
    if (m.unit == "unknown") o << " -> neither m/s^2 nor g: check the IMU's units\n";
    o << "  gyro at rest: std " << num(m.gyro_std[0], 3) << " " << num(m.gyro_std[1], 3) << " " << num(m.gyro_std[2], 3)
      << " rad/s (white noise ~" << num(m.gyro_density, 3) << " rad/s/sqrt(Hz)), mean " << num(m.gyro_mean[0], 3) << " "
      << num(m.gyro_mean[1], 3) << " " << num(m.gyro_mean[2], 3) << " rad/s\n";
    o << "  accel at rest: |accel| std " << num(m.accel_std, 3) << " m/s^2 (~" << num(m.accel_density, 3)
      << " m/s^2/sqrt(Hz))\n";
  }
  for (const UwbRangeStats& u : ins.uwb_ranges) {
    o << "UWB ranges " << u.topic << ": " << u.ranges << " ranges from " << u.anchors.size() << " anchors:";
    for (const auto& kv : u.anchors) o << " " << kv.first << " (" << kv.second << ")";
    if (u.ranges) o << "; " << fixed(u.min_range, 2) << " .. " << fixed(u.max_range, 2) << " m";
    o << "\n";
    if (u.failed) o << "  " << u.failed << " not usable, first: " << u.first_error << "\n";
  }
  for (const std::string& p : ins.uwb_positions) o << "UWB positions " << p << " (geometry_msgs/PointStamped in G)\n";
  for (const WheelStats& w : ins.wheels) {
    o << "odometry " << w.topic << " (" << w.type << "): " << w.samples << " samples at " << fixed(w.rate_hz, 1)
      << " Hz, max speed " << fixed(w.max_speed, 2) << " m/s";
    if (w.failed) o << ", " << w.failed << " failed to decode";
    o << "\n";
  }
  bool header = false;
  for (const TopicStats& t : ins.topics) {
    if (t.note.empty()) continue;
    if (!header) o << "not read by liuw:\n";
    header = true;
    o << "  " << t.info.name << " (" << t.info.type << "): " << t.note << "\n";
  }
  for (const std::string& w : ins.warnings) o << "note: " << w << "\n";
  return o.str();
}

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// The topic of a role: the one with most messages, preferring names that say what they are.
template <class T, class Count, class Name>
const T* pick(const std::vector<T>& candidates, Count count, Name name, const std::vector<std::string>& hints) {
  const T* best = nullptr;
  double best_score = -1.0;
  for (const T& c : candidates) {
    double score = static_cast<double>(count(c));
    for (const std::string& h : hints) {
      if (name(c).find(h) != std::string::npos) score *= 4.0;
    }
    if (score > best_score) best = &c, best_score = score;
  }
  return best;
}

}  // namespace

std::string starter_config(const Inspection& ins, std::vector<std::string>* chosen) {
  std::ostringstream y;
  auto choose = [&](const std::string& line) {
    if (chosen) chosen->push_back(line);
  };
  y << "# liuw starter config for " << ins.source.path << " (" << ins.source.format << "), written by `liuw inspect "
    << "--write-config` from the bag's messages.\n"
    << "# Settings were detected in the bag; every \"GIVE:\" comment is something only you know. Until given, the\n"
    << "# defaults hold (docs/config.md): identity extrinsics, the start at the origin, UWB off.\n";
  // The cloud with a usable time field first (then one whose field is constant), then the most clouds.
  const CloudStats* lidar = pick(
      ins.clouds,
      [](const CloudStats& c) {
        const double n = static_cast<double>(c.decoded + c.failed + 1);
        return n * (c.time.present && !c.time_constant ? 3.0 : c.time.present ? 1.5 : 1.0);
      },
      [](const CloudStats& c) { return c.topic; }, {"points", "lidar", "livox", "cloud"});
  const ImuStats* imu = pick(
      ins.imus, [](const ImuStats& m) { return m.samples; }, [](const ImuStats& m) { return m.topic; }, {"imu"});
  const WheelStats* wheel = pick(
      ins.wheels, [](const WheelStats& w) { return w.samples; }, [](const WheelStats& w) { return w.topic; },
      {"odom", "wheel"});
  const UwbRangeStats* uwb = pick(
      ins.uwb_ranges, [](const UwbRangeStats& u) { return u.ranges; }, [](const UwbRangeStats& u) { return u.topic; },
      {"uwb"});
  const std::string* position = pick(
      ins.uwb_positions, [](const std::string&) { return 1; }, [](const std::string& s) { return s; }, {"uwb"});
  auto of = [](size_t n, const char* what) {
    return n > 1 ? " (of " + std::to_string(n) + " " + what + " topics)" : std::string();
  };
  y << "topics:\n";
  y << "  lidar: " << quoted(lidar ? lidar->topic : "") << "  # "
    << (lidar ? lidar->type + of(ins.clouds.size(), "cloud") : std::string("GIVE: no point cloud topic in the bag"))
    << "\n";
  y << "  imu: " << quoted(imu ? imu->topic : "") << "  # "
    << (imu ? "sensor_msgs/Imu, " + fixed(imu->rate_hz, 1) + " Hz" + of(ins.imus.size(), "IMU")
            : std::string("GIVE: no sensor_msgs/Imu topic in the bag (liuw needs one)"))
    << "\n";
  y << "  wheel: " << quoted(wheel ? wheel->topic : "") << "  # "
    << (wheel ? wheel->type + of(ins.wheels.size(), "wheel") : std::string("none in the bag")) << "\n";
  y << "  uwb_range: " << quoted(uwb ? uwb->topic : "") << "  # "
    << (uwb ? "sensor_msgs/Range" + of(ins.uwb_ranges.size(), "range") : std::string("none in the bag")) << "\n";
  y << "  uwb_position: " << quoted(position ? *position : "") << "  # "
    << (position ? "geometry_msgs/PointStamped" + of(ins.uwb_positions.size(), "position")
                 : std::string("none in the bag"))
    << "\n";
  choose("lidar: " + (lidar ? lidar->topic + of(ins.clouds.size(), "cloud") : std::string("none")));
  choose("imu: " + (imu ? imu->topic + of(ins.imus.size(), "IMU") : std::string("none")));
  choose("wheel: " + (wheel ? wheel->topic + of(ins.wheels.size(), "wheel") : std::string("none")));
  choose("uwb_range: " + (uwb ? uwb->topic + of(ins.uwb_ranges.size(), "range") : std::string("none")));
  choose("uwb_position: " + (position ? *position : std::string("none")));

  y << "lidar:\n";
  if (lidar) {
    const bool good_time = lidar->time.present && !lidar->time_constant;
    y << "  time_policy: " << (good_time ? "require" : "uniform") << "  # ";
    if (good_time) {
      y << "per-point time from '" << lidar->time.name << "' (" << lidar->time.datatype << ", " << lidar->time.reference
        << ", " << lidar->time.unit << ")\n";
    } else if (lidar->time_constant) {
      y << "the time field '" << lidar->time.name << "' holds one value per cloud: a uniform sweep is assumed\n";
    } else {
      y << "no per-point time field: a uniform sweep is assumed\n";
    }
    if (lidar->period > 0) {
      y << "  scan_period: " << num(std::round(lidar->period * 1e4) / 1e4, 6) << "  # measured between clouds ("
        << fixed(1.0 / lidar->period, 2) << " Hz)\n";
    }
    if (lidar->points_median > 0) {
      y << "  # " << fixed(lidar->points_median, 0) << " points per scan; with point_stride 2 and voxel_size 0.4 liuw "
        << "keeps a few thousand\n";
    }
  } else {
    y << "  # GIVE: topics.lidar (no sensor_msgs/PointCloud2 or Livox CustomMsg topic was found)\n";
  }

  y << "imu:\n";
  if (imu && !imu->unit.empty()) {
    const bool in_g = imu->unit == "g";
    const std::string why = "|accel| at rest = " + fixed(imu->gravity, 4) + " (" + imu->unit + ")";
    if (in_g) {
      y << "  accel_scale: 9.80665  # the accelerometer reports in g: " << why << "\n";
    } else {
      y << "  # accel_scale: 1.0  (not needed: " << why << ")\n";
    }
    y << "  # measured at rest (" << (imu->rest_found ? "a still second" : "the stillest second; no still one found")
      << "): gyro white noise ~" << num(imu->gyro_density, 3) << " rad/s/sqrt(Hz), accelerometer ~"
      << num(imu->accel_density, 3) << " m/s^2/sqrt(Hz)\n"
      << "  # GIVE: gyro_noise, accel_noise, gyro_bias_rw, accel_bias_rw from the IMU's datasheet (liuw's defaults "
         "are\n"
      << "  #       a few times above a good MEMS unit's, as FAST-LIO2 sets them; the rest noise above is a lower "
         "bound)\n";
  } else {
    y << "  # GIVE: the IMU's noise (gyro_noise, accel_noise, gyro_bias_rw, accel_bias_rw) from its datasheet\n";
  }

  y << "wheel:\n";
  if (wheel) {
    y << "  enabled: true\n"
      << "  # GIVE: noise_std: [sigma_x, sigma_y, sigma_z] of the wheel velocity [m/s] (default [0.05, 0.02, 0.02]);\n"
      << "  #       max speed seen " << fixed(wheel->max_speed, 2) << " m/s\n";
  } else {
    y << "  enabled: false  # no wheel odometry in the bag\n";
  }

  y << "uwb:\n";
  if (uwb || position) {
    y << "  enabled: false  # GIVE the anchors below, then set true\n";
    y << "  measurement: "
      << (uwb ? (position ? "ranges  # or position / both: the bag has both" : "ranges") : "position") << "\n";
    if (uwb) {
      y << "  # GIVE: anchors surveyed in the global frame G; ids seen in " << uwb->topic << ":\n";
      y << "  # anchors:\n";
      for (const auto& kv : uwb->anchors) {
        y << "  #   - {id: " << kv.first << ", position: [x, y, z]}  # " << kv.second << " ranges\n";
      }
      y << "  # GIVE: range_std and range_bias from the UWB calibration, sphere_center and sphere_radius of the\n"
        << "  #       anchors' coverage (eq. 18)\n";
    } else {
      y << "  # GIVE: position_std of the UWB positions, sphere_center and sphere_radius of the coverage (eq. 18)\n";
    }
  } else {
    y << "  enabled: false  # no UWB in the bag\n";
  }

  y << "init:\n"
    << "  # GIVE: p_G_I: [x, y, z] and yaw_deg: the surveyed start of the IMU in G (absent: the start is the origin)\n"
    << "  # GIVE: pos_std [m], yaw_std [rad]: how well that start is known; rot_std [rad]: roll/pitch from gravity\n"
    << "  #       (about accel_bias_std / g); gyro_bias_std [rad/s], accel_bias_std [m/s^2]: the IMU's turn-on bias\n"
    << "  #       from its datasheet (liuw's defaults: " << num(Config{}.init.pos_std, 3) << ", "
    << num(Config{}.init.yaw_std, 3) << ", " << num(Config{}.init.rot_std, 3) << ", "
    << num(Config{}.init.gyro_bias_std, 3) << ", " << num(Config{}.init.accel_bias_std, 3) << ")\n";
  if (imu && imu->rest_found) {
    y << "  # the IMU is still from t = " << fixed(imu->rest_t0 - ins.source.t_begin, 2)
      << " s: stationary_time (default 1 s) of rest is there for the initialisation\n";
  } else if (imu) {
    y << "  # no still second at the start: the initialisation needs init.stationary_time of rest\n";
  }
  y << "extrinsics:\n"
    << "  # GIVE: T_I_L (LiDAR), T_I_U (UWB tag) and T_I_W (wheel frame) in the IMU frame, each\n"
    << "  #       {translation: [x, y, z], rpy_deg: [roll, pitch, yaw]}; identity until given\n";
  return y.str();
}

}  // namespace liuw::io
