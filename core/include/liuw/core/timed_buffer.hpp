// A time-ordered buffer of stamped samples, the one buffer type of the pipeline (IMU, scans, wheel, UWB):
// insertion in time order (late samples of a stream may arrive out of order as long as their epoch has not been
// processed), duplicate rejection, iteration over a time window, pruning by age.
#pragma once

#include <algorithm>
#include <deque>
#include <utility>

#include "liuw/core/types.hpp"

namespace liuw {

/// The time that orders a sample: its stamp, the end of a sweep for a scan.
template <class T>
double stamp_of(const T& v) {
  return v.t;
}
inline double stamp_of(const LidarScan& s) { return s.t_end; }

/// Two samples that are the same measurement (the default: the same stamp).
template <class T>
bool same_measurement(const T& a, const T& b) {
  return stamp_of(a) == stamp_of(b);
}
inline bool same_measurement(const UwbRange& a, const UwbRange& b) { return a.t == b.t && a.anchor_id == b.anchor_id; }

template <class T>
class TimedBuffer {
 public:
  using const_iterator = typename std::deque<T>::const_iterator;

  /// Inserts v at its place in time; returns false (and stores nothing) for a duplicate of a stored sample.
  bool insert(T v) {
    const double t = stamp_of(v);
    if (buf_.empty() || t > stamp_of(buf_.back())) {  // the usual case: in order
      buf_.push_back(std::move(v));
      return true;
    }
    auto it = std::upper_bound(buf_.begin(), buf_.end(), t, [](double tt, const T& e) { return tt < stamp_of(e); });
    for (auto j = it; j != buf_.begin() && stamp_of(*(j - 1)) == t; --j)
      if (same_measurement(*(j - 1), v)) return false;
    buf_.insert(it, std::move(v));
    return true;
  }

  /// Samples with t0 < t <= t1, as an iterator range.
  std::pair<const_iterator, const_iterator> window(double t0, double t1) const {
    auto by_time = [](const T& e, double tt) { return stamp_of(e) <= tt; };
    const auto b = std::lower_bound(buf_.begin(), buf_.end(), t0, by_time);
    const auto e = std::lower_bound(b, buf_.end(), t1, by_time);
    return {b, e};
  }

  /// Drops every sample with t <= t_end; returns how many.
  size_t prune_through(double t_end) {
    size_t n = 0;
    while (!buf_.empty() && stamp_of(buf_.front()) <= t_end) {
      buf_.pop_front();
      ++n;
    }
    return n;
  }

  /// Drops every sample with t < t_begin; returns how many.
  size_t prune_before(double t_begin) {
    size_t n = 0;
    while (!buf_.empty() && stamp_of(buf_.front()) < t_begin) {
      buf_.pop_front();
      ++n;
    }
    return n;
  }

  bool empty() const { return buf_.empty(); }
  size_t size() const { return buf_.size(); }
  const T& front() const { return buf_.front(); }
  const T& back() const { return buf_.back(); }
  T take_front() {
    T v = std::move(buf_.front());
    buf_.pop_front();
    return v;
  }
  void clear() { buf_.clear(); }
  const_iterator begin() const { return buf_.begin(); }
  const_iterator end() const { return buf_.end(); }

 private:
  std::deque<T> buf_;
};

}  // namespace liuw
