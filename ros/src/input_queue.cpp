#include "input_queue.hpp"

#include <algorithm>
#include <utility>

namespace liuw::ros_node {
namespace {

bool is_cloud(const QueueItem& item) { return std::holds_alternative<PendingScan>(item.measurement); }

}  // namespace

InputQueue::InputQueue(size_t max_clouds) : max_clouds_(std::max<size_t>(max_clouds, 1)) {}

PushResult InputQueue::push(QueueItem item) {
  PushResult result;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return result;
    if (is_cloud(item)) {
      if (clouds_waiting_ >= max_clouds_) {
        auto oldest = std::find_if(items_.begin(), items_.end(), is_cloud);
        items_.erase(oldest);  // exists: clouds_waiting_ > 0
        --clouds_waiting_;
        ++clouds_dropped_;
        result.dropped_cloud = true;
      }
      ++clouds_waiting_;
    }
    items_.push_back(std::move(item));
    result.size = items_.size();
  }
  ready_.notify_one();
  return result;
}

std::optional<QueueItem> InputQueue::pop() {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [this] { return closed_ || !items_.empty(); });
  if (items_.empty()) return std::nullopt;
  QueueItem item = std::move(items_.front());
  items_.pop_front();
  if (is_cloud(item)) --clouds_waiting_;
  return item;
}

void InputQueue::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

size_t InputQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return items_.size();
}

size_t InputQueue::clouds_waiting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clouds_waiting_;
}

size_t InputQueue::clouds_dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clouds_dropped_;
}

}  // namespace liuw::ros_node
