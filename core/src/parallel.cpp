#include "liuw/core/parallel.hpp"

#include <algorithm>
#include <memory>
#include <thread>
#include <vector>

#ifdef LIUW_HAVE_TBB
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace liuw {

void parallel_for(size_t n, int threads, const std::function<void(size_t)>& f) {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int t = threads <= 0 ? hw : threads;
  if (t == 1 || n < 256) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
#ifdef LIUW_HAVE_TBB
  static thread_local std::unique_ptr<tbb::task_arena> arena;
  static thread_local int arena_threads = 0;
  if (!arena || arena_threads != t) {
    arena = std::make_unique<tbb::task_arena>(t);
    arena_threads = t;
  }
  arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) f(i);
    });
  });
#else
  std::vector<std::thread> pool;
  const size_t chunk = (n + static_cast<size_t>(t) - 1) / static_cast<size_t>(t);
  for (int k = 0; k < t; ++k) {
    const size_t b = static_cast<size_t>(k) * chunk, e = std::min(n, b + chunk);
    if (b >= e) break;
    pool.emplace_back([&, b, e] {
      for (size_t i = b; i < e; ++i) f(i);
    });
  }
  for (auto& th : pool) th.join();
#endif
}

}  // namespace liuw
