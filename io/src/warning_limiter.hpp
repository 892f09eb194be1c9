// Warnings of one read, with repeats bounded: a bag whose every cloud fails the same way (e.g. a time field that
// the driver leaves at zero) gives a few lines and a count, not one line per message. Internal to io/.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>

namespace liuw::io::detail {

class WarningLimiter {
 public:
  static constexpr size_t kShown = 5;  ///< skips shown per topic and reason

  explicit WarningLimiter(const std::function<void(const std::string&)>& sink) : sink_(sink) {}

  void always(const std::string& text) const {
    if (sink_) sink_(text);
  }

  /// A skipped message: "<prefix><reason>", shown for the first kShown of each topic and kind of reason (the
  /// reason with its numbers left out: "at byte 48 of 556867" and "at byte 48 of 557027" are the same kind).
  void skipped(const std::string& topic, const std::string& prefix, const std::string& reason) {
    Count& c = counts_[{topic, kind_of(reason)}];
    if (c.n++ == 0) c.first = reason;
    if (c.n <= kShown) always(prefix + reason);
    if (c.n == kShown) always(topic + ": further messages skipped for the same reason are counted, not shown");
  }

  /// The totals of the reasons that were cut short.
  void finish() {
    for (const auto& kv : counts_) {
      if (kv.second.n > kShown) {
        always(kv.first.first + ": " + std::to_string(kv.second.n) +
               " messages skipped in all for: " + kv.second.first);
      }
    }
    counts_.clear();
  }

 private:
  struct Count {
    size_t n = 0;
    std::string first;  ///< the first reason of this kind, as shown
  };
  static std::string kind_of(const std::string& reason) {
    std::string k;
    for (const char c : reason) {
      const bool digit = c >= '0' && c <= '9';
      if (!digit) {
        k += c;
      } else if (k.empty() || k.back() != '#') {
        k += '#';
      }
    }
    return k;
  }

  const std::function<void(const std::string&)>& sink_;
  std::map<std::pair<std::string, std::string>, Count> counts_;
};

}  // namespace liuw::io::detail
