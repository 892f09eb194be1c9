// A deterministic parallel loop: each index is processed independently, so results do not depend on the
// thread count. Uses TBB when the build found it, else plain std::thread chunks.
#pragma once

#include <cstddef>
#include <functional>

namespace liuw {

/// Calls f(i) for i in [0, n) on up to `threads` threads (0 = all cores, 1 = inline).
void parallel_for(size_t n, int threads, const std::function<void(size_t)>& f);

}  // namespace liuw
