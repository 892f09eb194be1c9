#include "liuw/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#ifdef LIUW_HAVE_TBB
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace liuw::detail {
namespace {

/// Worker threads started on first use and kept for the life of the process. One loop runs at a time (callers
/// from several threads take turns); a loop started from inside a loop body runs inline.
class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  void run(size_t n, size_t grain, int threads, RangeBody body, void* ctx) {
    if (inside_) {  // nested: this thread is already one of the loop's workers
      body(ctx, 0, n);
      return;
    }
    std::lock_guard<std::mutex> one_loop(submit_);
    ensure_workers(threads - 1);
    {
      std::lock_guard<std::mutex> lk(m_);
      body_ = body;
      ctx_ = ctx;
      n_ = n;
      grain_ = grain;
      next_.store(0, std::memory_order_relaxed);
      wanted_ = threads - 1;
      ++job_;
    }
    cv_work_.notify_all();
    inside_ = true;
    work();
    inside_ = false;
    std::unique_lock<std::mutex> lk(m_);
    wanted_ = 0;  // workers that have not joined yet stay out: every range is taken
    cv_done_.wait(lk, [&] { return running_ == 0; });
  }

  ~Pool() {
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    cv_work_.notify_all();
    for (auto& t : workers_) t.join();
  }

 private:
  Pool() = default;

  void ensure_workers(int n) {
    std::lock_guard<std::mutex> lk(m_);
    while (static_cast<int>(workers_.size()) < n) workers_.emplace_back([this] { loop(); });
  }

  /// Takes ranges until none is left.
  void work() {
    for (;;) {
      const size_t b = next_.fetch_add(grain_, std::memory_order_relaxed);
      if (b >= n_) return;
      body_(ctx_, b, std::min(n_, b + grain_));
    }
  }

  void loop() {
    inside_ = true;
    uint64_t seen = 0;
    std::unique_lock<std::mutex> lk(m_);
    for (;;) {
      cv_work_.wait(lk, [&] { return stop_ || (job_ != seen && wanted_ > 0); });
      if (stop_) return;
      seen = job_;
      --wanted_;
      ++running_;
      lk.unlock();
      work();
      lk.lock();
      if (--running_ == 0) cv_done_.notify_all();
    }
  }

  std::mutex submit_;
  std::mutex m_;
  std::condition_variable cv_work_, cv_done_;
  std::vector<std::thread> workers_;
  bool stop_ = false;
  uint64_t job_ = 0;
  int wanted_ = 0, running_ = 0;
  // The current loop (written under m_ before job_ changes, read by the workers that joined it).
  RangeBody body_ = nullptr;
  void* ctx_ = nullptr;
  size_t n_ = 0, grain_ = 1;
  std::atomic<size_t> next_{0};
  static thread_local bool inside_;
};

thread_local bool Pool::inside_ = false;

}  // namespace

int resolve_threads(int threads) {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return threads <= 0 ? hw : threads;
}

void pool_parallel_ranges(size_t n, size_t grain, int threads, RangeBody body, void* ctx) {
  const int t = resolve_threads(threads);
  grain = std::max<size_t>(1, grain);
  if (t == 1 || n <= grain) {
    body(ctx, 0, n);
    return;
  }
  Pool::instance().run(n, grain, t, body, ctx);
}

void parallel_ranges(size_t n, size_t grain, int threads, RangeBody body, void* ctx) {
#ifdef LIUW_HAVE_TBB
  const int t = resolve_threads(threads);
  grain = std::max<size_t>(1, grain);
  if (t == 1 || n <= grain) {
    body(ctx, 0, n);
    return;
  }
  static thread_local std::unique_ptr<tbb::task_arena> arena;
  static thread_local int arena_threads = 0;
  if (!arena || arena_threads != t) {
    arena = std::make_unique<tbb::task_arena>(t);
    arena_threads = t;
  }
  arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                      [&](const tbb::blocked_range<size_t>& r) { body(ctx, r.begin(), r.end()); });
  });
#else
  pool_parallel_ranges(n, grain, threads, body, ctx);
#endif
}

}  // namespace liuw::detail
