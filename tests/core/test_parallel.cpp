// The parallel loops: every index exactly once for any thread count (TBB or the own pool), fixed chunks for a
// deterministic reduction, nested loops, and several threads starting loops at once (TSan runs this file).
#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <thread>
#include <vector>

#include "liuw/core/parallel.hpp"

using namespace liuw;

namespace {

/// Counts per index from detail::pool_parallel_ranges (the path without TBB).
void pool_count(size_t n, size_t grain, int threads, std::vector<std::atomic<int>>& hits) {
  detail::pool_parallel_ranges(
      n, grain, threads,
      [](void* ctx, size_t b, size_t e) {
        auto& h = *static_cast<std::vector<std::atomic<int>>*>(ctx);
        for (size_t i = b; i < e; ++i) h[i].fetch_add(1, std::memory_order_relaxed);
      },
      &hits);
}

}  // namespace

TEST(Parallel, ForVisitsEveryIndexOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8, 0}) {
    for (size_t n : {size_t{0}, size_t{1}, size_t{255}, size_t{256}, size_t{1000}, size_t{100003}}) {
      std::vector<std::atomic<int>> hits(n);
      parallel_for(n, threads, [&](size_t i) { hits[i].fetch_add(1, std::memory_order_relaxed); });
      for (size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "threads " << threads << " n " << n << " i " << i;
    }
  }
}

TEST(Parallel, OwnPoolVisitsEveryIndexOnce) {
  for (int threads : {2, 3, 8, 0}) {
    for (size_t grain : {size_t{1}, size_t{7}, size_t{64}}) {
      for (size_t n : {size_t{1}, size_t{64}, size_t{65}, size_t{5000}}) {
        std::vector<std::atomic<int>> hits(n);
        pool_count(n, grain, threads, hits);
        for (size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << threads << " " << grain << " " << n << " " << i;
      }
    }
  }
}

TEST(Parallel, ChunksAreFixedSoAReductionDoesNotDependOnThreads) {
  const size_t n = 10007, chunk = 256;
  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = 1.0 / static_cast<double>(i + 1);  // sums that depend on the order
  std::vector<double> first;
  for (int threads : {1, 2, 4, 0}) {
    std::vector<double> partial((n + chunk - 1) / chunk, 0.0);
    std::vector<std::atomic<int>> seen(partial.size());
    parallel_chunks(n, chunk, threads, [&](size_t c, size_t b, size_t e) {
      ASSERT_EQ(b, c * chunk);
      ASSERT_EQ(e, std::min(n, (c + 1) * chunk));
      seen[c].fetch_add(1);
      for (size_t i = b; i < e; ++i) partial[c] += x[i];
    });
    for (auto& s : seen) ASSERT_EQ(s.load(), 1);
    if (first.empty()) first = partial;
    EXPECT_EQ(partial, first) << "threads " << threads;  // bit for bit
  }
}

TEST(Parallel, NestedAndConcurrentLoops) {
  // Loops started from several threads at once, each with a nested loop inside its body, on the own pool and on
  // the configured backend.
  std::vector<std::thread> callers;
  std::atomic<long> total{0};
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&] {
      for (int rep = 0; rep < 20; ++rep) {
        parallel_for(300, 2, [&](size_t) {
          std::atomic<long> inner{0};
          parallel_for(300, 2, [&](size_t j) { inner.fetch_add(static_cast<long>(j), std::memory_order_relaxed); });
          total.fetch_add(inner.load(), std::memory_order_relaxed);
        });
        std::vector<std::atomic<int>> hits(1000);
        pool_count(1000, 16, 2, hits);
        for (auto& h : hits) ASSERT_EQ(h.load(), 1);
      }
    });
  }
  for (auto& t : callers) t.join();
  EXPECT_EQ(total.load(), 4L * 20 * 300 * (299L * 300 / 2));
}
