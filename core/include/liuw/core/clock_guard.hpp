// Stamps that run back. A sensor clock that resyncs moves every later stamp of every stream back by the same
// amount; the pipeline would drop seconds of data as "late". ClockGuard finds the jump in the first stream whose
// stamps run back by more than pipeline.clock_jump (its size is that stream's step back plus its last sampling
// interval), and re-bases the later stamps of that stream, and of every other stream from the moment its own stamps
// run back, by the jump: the time line stays continuous and nothing is dropped. Only backward jumps are handled (a
// forward jump is a gap, reported as such).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace liuw {

/// The input streams of the pipeline, each with its own stamps.
enum class Stream { kImu, kScan, kWheel, kUwbRange, kUwbPosition };
const char* to_string(Stream s);

/// A jump found: its size [s] (stamps after it are this much too early), the first raw stamp after it and the
/// re-based one, and the stream that showed it.
struct ClockJump {
  double size = 0.0;
  double t_raw = 0.0;
  double t_mapped = 0.0;
  Stream stream = Stream::kImu;
};
/// "the imu clock jumped back 3.000 s (stamp ...): every stream's later stamps are re-based by +3.000 s"
std::string describe(const ClockJump& jump);

class ClockGuard {
 public:
  /// threshold [s]: a stamp this far before its stream's newest is a jump; 0 disables the guard (stamps pass as they
  /// are, and the pipeline drops what runs back).
  explicit ClockGuard(double threshold);
  /// The re-based stamp of a raw stamp of stream `s`; `found` is set when this stamp revealed a new jump.
  double map(Stream s, double t_raw, std::optional<ClockJump>& found);
  /// Jumps found so far.
  const std::vector<double>& jumps() const { return jumps_; }

 private:
  struct StreamClock {
    bool seen = false;
    double last_raw = 0.0;  // the newest raw stamp
    double last_dt = 0.0;   // the last forward step between raw stamps
    size_t applied = 0;     // jumps this stream's stamps have shown
    double offset = 0.0;    // the sum of those jumps
  };
  /// A stream that starts after jumps were found takes the number of them that brings it closest to the newest time.
  void start_stream(StreamClock& c, double t_raw) const;
  double threshold_;
  std::array<StreamClock, 5> streams_{};
  std::vector<double> jumps_;
  double newest_mapped_ = -1e300;
};

}  // namespace liuw
