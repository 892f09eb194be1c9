// The reading thread decodes into batches (one batch per scan and the IMU, wheel and UWB messages before it),
// pushes them into a bounded FIFO and blocks while the FIFO holds more than max_queued_bytes; the calling thread
// pops batches and replays each item to the visitor.
#include "liuw/io/read_ahead.hpp"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

namespace liuw::io {
namespace {

struct Progress {
  double fraction = 0.0;
};
struct Warning {
  std::string text;
};
using Item = std::variant<ImuSample, LidarScan, WheelSample, UwbRange, UwbPosition, Progress, Warning>;

struct Batch {
  std::vector<Item> items;
  size_t bytes = 0;
};

/// Thrown inside the reading thread's callbacks when the consumer has stopped (its visitor threw).
struct Cancelled {};

constexpr size_t kMaxItemsPerBatch = 256;

class Channel {
 public:
  explicit Channel(size_t max_bytes) : max_bytes_(max_bytes) {}

  // ---- reading thread ----
  void add(Item&& item, size_t bytes, bool flush_now) {
    pending_.bytes += sizeof(Item) + bytes;
    pending_.items.push_back(std::move(item));
    if (flush_now || pending_.items.size() >= kMaxItemsPerBatch) flush();
  }
  void flush() {
    if (pending_.items.empty()) return;
    std::unique_lock<std::mutex> lk(m_);
    // Always let one batch through, however large; otherwise wait for room.
    not_full_.wait(lk, [&] { return cancelled_ || queued_bytes_ == 0 || queued_bytes_ + pending_.bytes <= max_bytes_; });
    if (cancelled_) throw Cancelled{};
    queued_bytes_ += pending_.bytes;
    queue_.push_back(std::move(pending_));
    pending_ = Batch{};
    pending_.items.reserve(64);
    lk.unlock();
    not_empty_.notify_one();
  }
  void finish(std::exception_ptr error) {
    {
      std::lock_guard<std::mutex> lk(m_);
      done_ = true;
      error_ = std::move(error);
    }
    not_empty_.notify_one();
  }

  // ---- calling thread ----
  /// The next batch; false when the reader is done and everything was taken.
  bool pop(Batch& out) {
    std::unique_lock<std::mutex> lk(m_);
    not_empty_.wait(lk, [&] { return done_ || !queue_.empty(); });
    if (queue_.empty()) return false;
    out = std::move(queue_.front());
    queue_.pop_front();
    queued_bytes_ -= out.bytes;
    // Wake the reader only once the queue is half empty: it then refills it in one go instead of being woken
    // (and, on a busy machine, waiting for a CPU) after every batch.
    const bool wake = 2 * queued_bytes_ <= max_bytes_;
    lk.unlock();
    if (wake) not_full_.notify_one();
    return true;
  }
  void cancel() {
    {
      std::lock_guard<std::mutex> lk(m_);
      cancelled_ = true;
    }
    not_full_.notify_one();
  }
  std::exception_ptr error() {
    std::lock_guard<std::mutex> lk(m_);
    return error_;
  }

 private:
  const size_t max_bytes_;
  Batch pending_;  // only the reading thread touches it
  std::mutex m_;
  std::condition_variable not_empty_, not_full_;
  std::deque<Batch> queue_;
  size_t queued_bytes_ = 0;
  bool done_ = false, cancelled_ = false;
  std::exception_ptr error_;
};

/// Replays one item to the visitor (or the warning hook).
void deliver(Item& item, const BagVisitor& v, const std::function<void(const std::string&)>& warn) {
  switch (item.index()) {
    case 0: v.on_imu(std::get<ImuSample>(item)); break;
    case 1: v.on_scan(std::move(std::get<LidarScan>(item))); break;
    case 2: v.on_wheel(std::get<WheelSample>(item)); break;
    case 3: v.on_uwb_range(std::get<UwbRange>(item)); break;
    case 4: v.on_uwb_position(std::get<UwbPosition>(item)); break;
    case 5: v.on_progress(std::get<Progress>(item).fraction); break;
    default:
      if (warn) warn(std::get<Warning>(item).text);
      break;
  }
}

}  // namespace

BagSummary read_ahead(const std::function<BagSummary(const BagVisitor&)>& read,
                      std::function<void(const std::string&)>& warning_hook, const BagVisitor& visitor,
                      const ReadAheadOptions& options) {
  Channel ch(options.max_queued_bytes);
  // The visitor the reading thread sees: each callback the consumer has is forwarded through the channel.
  BagVisitor fwd;
  if (visitor.on_imu) fwd.on_imu = [&ch](const ImuSample& s) { ch.add(s, 0, false); };
  if (visitor.on_scan) {
    fwd.on_scan = [&ch](LidarScan&& s) {
      const size_t bytes = s.points.capacity() * sizeof(LidarPoint);
      ch.add(std::move(s), bytes, true);
    };
  }
  if (visitor.on_wheel) fwd.on_wheel = [&ch](const WheelSample& s) { ch.add(s, 0, false); };
  if (visitor.on_uwb_range) fwd.on_uwb_range = [&ch](const UwbRange& s) { ch.add(s, 0, false); };
  if (visitor.on_uwb_position) fwd.on_uwb_position = [&ch](const UwbPosition& s) { ch.add(s, 0, false); };
  if (visitor.on_progress) fwd.on_progress = [&ch](double f) { ch.add(Progress{f}, 0, false); };
  fwd.t_from = visitor.t_from;  // the time window: the source seeks and filters as in a sequential read
  fwd.t_to = visitor.t_to;
  const std::function<void(const std::string&)> warn = warning_hook;
  warning_hook = [&ch](const std::string& w) { ch.add(Warning{w}, w.size(), false); };

  BagSummary summary;
  std::thread reader([&] {
    std::exception_ptr error;
    try {
      summary = read(fwd);
      ch.flush();
    } catch (const Cancelled&) {
    } catch (...) {
      error = std::current_exception();
      try {
        ch.flush();  // what was read before the error is delivered first
      } catch (const Cancelled&) {
      }
    }
    ch.finish(error);
  });

  std::exception_ptr consumer_error;
  try {
    Batch batch;
    while (ch.pop(batch)) {
      for (Item& item : batch.items) deliver(item, visitor, warn);
      batch.items.clear();
    }
  } catch (...) {
    consumer_error = std::current_exception();
    ch.cancel();
  }
  reader.join();
  warning_hook = warn;
  if (consumer_error) std::rethrow_exception(consumer_error);
  if (auto e = ch.error()) std::rethrow_exception(e);
  return summary;
}

}  // namespace liuw::io
