// Deterministic parallel loops: each index (or each fixed chunk of indices) is processed independently, so results
// do not depend on the thread count. With TBB (when the build found it) the work runs in a task arena of
// `threads` threads; without it, on a pool of threads started once per process (never a thread spawn per call).
// The loop body is a template argument: no std::function call per index.
#pragma once

#include <cstddef>
#include <type_traits>

namespace liuw {

namespace detail {
/// Calls body(ctx, begin, end) on disjoint ranges covering [0, n) (of about `grain` indices) on up to `threads`
/// threads (0 = all cores), the calling thread included; returns when all are done.
using RangeBody = void (*)(void* ctx, size_t begin, size_t end);
void parallel_ranges(size_t n, size_t grain, int threads, RangeBody body, void* ctx);
/// The same on the process's own thread pool (what parallel_ranges uses without TBB); exposed for the tests.
void pool_parallel_ranges(size_t n, size_t grain, int threads, RangeBody body, void* ctx);
/// threads, with 0 (or less) meaning all cores.
int resolve_threads(int threads);
}  // namespace detail

/// Loops shorter than this run inline: the hand-off to other threads costs more than it saves.
constexpr size_t kParallelMinItems = 256;

/// Calls f(i) for i in [0, n) on up to `threads` threads (0 = all cores, 1 = inline).
template <class F>
void parallel_for(size_t n, int threads, F&& f) {
  if (threads == 1 || n < kParallelMinItems) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  using Fn = std::remove_reference_t<F>;
  detail::parallel_ranges(
      n, 64, threads,
      [](void* ctx, size_t b, size_t e) {
        Fn& g = *static_cast<Fn*>(ctx);
        for (size_t i = b; i < e; ++i) g(i);
      },
      const_cast<void*>(static_cast<const void*>(&f)));
}

/// Calls f(chunk, begin, end) for the chunks [c * chunk_size, min(n, (c + 1) * chunk_size)) of [0, n), on up to
/// `threads` threads. The chunks do not depend on the thread count, so per-chunk partial results combined in chunk
/// order (a deterministic reduction) are the same for any thread count.
template <class F>
void parallel_chunks(size_t n, size_t chunk_size, int threads, F&& f) {
  const size_t chunks = chunk_size == 0 ? 0 : (n + chunk_size - 1) / chunk_size;
  if (threads == 1 || n < kParallelMinItems || chunks < 2) {
    for (size_t c = 0; c < chunks; ++c) f(c, c * chunk_size, c + 1 == chunks ? n : (c + 1) * chunk_size);
    return;
  }
  using Fn = std::remove_reference_t<F>;
  struct Call {
    Fn* f;
    size_t n, chunk_size;
  } call{&f, n, chunk_size};
  detail::parallel_ranges(
      chunks, 1, threads,
      [](void* ctx, size_t b, size_t e) {
        const Call& c = *static_cast<const Call*>(ctx);
        for (size_t k = b; k < e; ++k) {
          const size_t end = (k + 1) * c.chunk_size;
          (*c.f)(k, k * c.chunk_size, end < c.n ? end : c.n);
        }
      },
      &call);
}

}  // namespace liuw
