#include "liuw/core/clock_guard.hpp"

#include <cmath>
#include <cstdio>

namespace liuw {

const char* to_string(Stream s) {
  switch (s) {
    case Stream::kImu: return "imu";
    case Stream::kScan: return "lidar";
    case Stream::kWheel: return "wheel";
    case Stream::kUwbRange: return "uwb_range";
    case Stream::kUwbPosition: return "uwb_position";
  }
  return "?";
}

std::string describe(const ClockJump& j) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "the %s clock jumped back %.3f s (stamp %.6f): every stream's later stamps are "
                "re-based by +%.3f s", to_string(j.stream), j.size, j.t_raw, j.size);
  return buf;
}

ClockGuard::ClockGuard(double threshold) : threshold_(threshold) {}

void ClockGuard::start_stream(StreamClock& c, double t_raw) const {
  double offset = 0.0, best = std::abs(t_raw - newest_mapped_);
  for (size_t k = 0; k < jumps_.size(); ++k) {
    offset += jumps_[k];
    if (std::abs(t_raw + offset - newest_mapped_) < best) {
      best = std::abs(t_raw + offset - newest_mapped_);
      c.applied = k + 1;
      c.offset = offset;
    }
  }
}

double ClockGuard::map(Stream s, double t_raw, std::optional<ClockJump>& found) {
  found.reset();
  if (!(threshold_ > 0.0) || !std::isfinite(t_raw)) return t_raw;
  StreamClock& c = streams_[static_cast<size_t>(s)];
  if (!c.seen) {
    if (!jumps_.empty()) start_stream(c, t_raw);
  } else if (t_raw < c.last_raw - threshold_) {
    if (c.applied == jumps_.size()) {  // this stream is the first to show the jump: measure it
      jumps_.push_back(c.last_raw - t_raw + c.last_dt);
      found = ClockJump{jumps_.back(), t_raw, 0.0, s};
    }
    c.offset += jumps_[c.applied++];
    c.last_raw = t_raw;
  } else if (t_raw > c.last_raw) {
    c.last_dt = t_raw - c.last_raw;
    c.last_raw = t_raw;
  }  // a stamp slightly back (late, below the threshold) keeps the newest: the pipeline drops or uses it
  if (!c.seen) c.last_raw = t_raw;
  c.seen = true;
  const double t = t_raw + c.offset;
  if (found) found->t_mapped = t;
  if (t > newest_mapped_) newest_mapped_ = t;
  return t;
}

}  // namespace liuw
