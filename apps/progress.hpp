// Progress of a long offline run on stderr. On a terminal: a bar redrawn in place, at most five times a second.
// Without one (CI, `| tee log`, a launch file's log): one line at every 10 % of the data and at least once a
// minute, each with the rate and the ETA, so that a log stays readable.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>

namespace liuw::apps {

/// "liuw run: 40 % (10.8 of 27.0 s of data) after 4.1 s: 25.4 scans/s, 2.6x real time, ETA 6 s"
std::string format_progress_line(const std::string& prefix, double fraction, double elapsed_s, std::size_t scans,
                                 double data_span_s);

class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  /// `tty`: draw the bar (else log lines); `data_span_s`: seconds of data the run reads (for the lines);
  /// `prefix`: e.g. "liuw run". Writes nothing when `enabled` is false.
  Progress(std::FILE* out, bool tty, bool enabled, std::string prefix, double data_span_s,
           Clock::time_point start = Clock::now());

  /// `fraction` of the data read, `scans` processed so far.
  void update(double fraction, std::size_t scans, Clock::time_point now = Clock::now());
  /// Prints one message line (a warning, a log line) without mixing it into the bar: on a terminal the bar's
  /// line is cleared first and redrawn at the next update.
  void message(const std::string& line);
  /// Ends the bar's line on a terminal (call once, when the run is over).
  void finish();

  /// Lines written without a terminal (for tests).
  std::size_t lines_written() const { return lines_; }

 private:
  void draw_bar(double fraction, std::size_t scans, double elapsed_s);

  std::FILE* out_;
  bool tty_, enabled_;
  std::string prefix_;
  double span_;
  Clock::time_point start_, last_draw_, last_line_;
  int next_decile_ = 1;  ///< the next 10 % step that prints a line
  bool bar_drawn_ = false;
  std::size_t lines_ = 0;
};

}  // namespace liuw::apps
