// Read-ahead: a bag (or any source with `BagSummary read(const BagVisitor&)` and an `on_warning` hook) is read
// and decoded on a second thread while the calling thread consumes the messages, so that reading and the odometry
// overlap. Messages, warnings and progress reach the visitor on the calling thread in exactly the order the
// source produced them, so the consumer sees the same sequence as a sequential read (and computes the same
// output). The queue between the threads is bounded (by the bytes of decoded data waiting), so memory stays at
// a few scans more than a sequential read.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "liuw/io/source.hpp"

namespace liuw::io {

struct ReadAheadOptions {
  /// Decoded data waiting for the consumer, at most (one batch always fits, however large) [bytes].
  size_t max_queued_bytes = size_t{1} << 20;
};

/// Runs read(v) on a second thread and delivers what it hands to v to `visitor` on this thread, in order; the
/// warnings that read reports through `warning_hook` go to the hook's current function, also on this thread
/// and in order (the hook is restored on return). An exception of read is rethrown here after everything read
/// before it has been delivered (as in a sequential read); an exception of the visitor stops the reading thread
/// and is rethrown. Returns read's summary.
BagSummary read_ahead(const std::function<BagSummary(const BagVisitor&)>& read,
                      std::function<void(const std::string&)>& warning_hook, const BagVisitor& visitor,
                      const ReadAheadOptions& options = {});

/// The same for a source object (an io::Source from open_source, or any type with read(const BagVisitor&) and
/// on_warning).
template <class Source>
BagSummary read_ahead(Source& source, const BagVisitor& visitor, const ReadAheadOptions& options = {}) {
  return read_ahead([&source](const BagVisitor& v) { return source.read(v); }, source.on_warning, visitor, options);
}

}  // namespace liuw::io
