// Copyright poseinit authors.
#include "poseinit/visualhull/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace poseinit {

int ResolveThreads(int requested) {
  if (requested > 0) return requested;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

void ParallelFor(int64_t n, int num_threads, int64_t grain,
                 const std::function<void(int64_t, int64_t, int)>& fn) {
  if (n <= 0) return;
  grain = std::max<int64_t>(1, grain);
  const int64_t chunks = (n + grain - 1) / grain;
  const int threads = static_cast<int>(std::min<int64_t>(num_threads, chunks));
  if (threads <= 1) {
    fn(0, n, 0);
    return;
  }
  std::atomic<int64_t> next(0);
  auto work = [&](int thread) {
    for (;;) {
      const int64_t chunk = next.fetch_add(1);
      if (chunk >= chunks) return;
      fn(chunk * grain, std::min(n, (chunk + 1) * grain), thread);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& thread : pool) thread.join();
}

}  // namespace poseinit
