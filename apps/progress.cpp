#include "progress.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace liuw::apps {
namespace {

constexpr auto kBarPeriod = std::chrono::milliseconds(200);
constexpr auto kLinePeriod = std::chrono::seconds(60);

double seconds(Progress::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

double eta_s(double fraction, double elapsed_s) {
  return fraction > 1e-6 ? elapsed_s * (1.0 - fraction) / fraction : 0.0;
}

}  // namespace

std::string format_progress_line(const std::string& prefix, double fraction, double elapsed_s, std::size_t scans,
                                 double data_span_s) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double el = std::max(elapsed_s, 1e-9);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %3.0f %% (%.1f of %.1f s of data) after %.1f s: %.1f scans/s, %.1fx real time, ETA %.0f s",
                prefix.c_str(), 100.0 * fraction, fraction * data_span_s, data_span_s, elapsed_s,
                static_cast<double>(scans) / el, fraction * data_span_s / el, eta_s(fraction, elapsed_s));
  return buf;
}

Progress::Progress(std::FILE* out, bool tty, bool enabled, std::string prefix, double data_span_s,
                   Clock::time_point start)
    : out_(out),
      tty_(tty),
      enabled_(enabled),
      prefix_(std::move(prefix)),
      span_(data_span_s),
      start_(start),
      last_draw_(start - kBarPeriod),
      last_line_(start) {}

void Progress::update(double fraction, std::size_t scans, Clock::time_point now) {
  if (!enabled_) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double elapsed = seconds(now - start_);
  if (tty_) {
    if (now - last_draw_ < kBarPeriod && fraction < 1.0) return;
    last_draw_ = now;
    draw_bar(fraction, scans, elapsed);
    return;
  }
  // Tolerance: 0.1 * 3 is 0.30000000000000004, and the reader reports exactly 1.0 at the end.
  const bool decile = fraction + 1e-9 >= 0.1 * next_decile_ && next_decile_ <= 10;
  if (!decile && now - last_line_ < kLinePeriod) return;
  if (decile) next_decile_ = static_cast<int>(std::floor(fraction * 10.0 + 1e-9)) + 1;
  last_line_ = now;
  std::fprintf(out_, "%s\n", format_progress_line(prefix_, fraction, elapsed, scans, span_).c_str());
  std::fflush(out_);
  ++lines_;
}

void Progress::draw_bar(double fraction, std::size_t scans, double elapsed_s) {
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::fprintf(out_, "\r[%s%s] %5.1f%%  %6.1f scans/s  ETA %4.0fs ",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), 100.0 * fraction,
               static_cast<double>(scans) / std::max(elapsed_s, 1e-9), eta_s(fraction, elapsed_s));
  std::fflush(out_);
  bar_drawn_ = true;
}

void Progress::message(const std::string& line) {
  if (tty_ && bar_drawn_) std::fprintf(out_, "\r\033[K");  // clear the bar's line; the next update redraws it
  std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

void Progress::finish() {
  if (enabled_ && tty_ && bar_drawn_) std::fprintf(out_, "\n");
  bar_drawn_ = false;
}

}  // namespace liuw::apps
