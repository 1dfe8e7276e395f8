// Copyright poseinit authors. A parallel loop over an index range.
#pragma once

#include <cstdint>
#include <functional>

namespace poseinit {

/// `requested` threads, or one per core for 0 (at least 1).
int ResolveThreads(int requested);

/// Calls fn(begin, end, thread) on chunks of [0, n) of `grain` items, handed
/// out to `num_threads` threads (the caller's among them, thread 0) as they
/// finish; returns when all are done. fn must not throw (catch inside it).
void ParallelFor(int64_t n, int num_threads, int64_t grain,
                 const std::function<void(int64_t, int64_t, int)>& fn);

}  // namespace poseinit
