// Work split into chunks over threads, for loops whose chunks are independent.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <system_error>
#include <thread>
#include <vector>

namespace patchwave {

// `requested`, or every core when it is 0.
inline unsigned resolveThreads(unsigned requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Runs fn(chunk) for chunk in [0, chunkCount) on up to `threads` threads, the caller's
// included. Threads the system refuses to start are simply not used. `done` (may be
// empty) hears on the caller's thread how many chunks are done after each it ran.
template <class Fn>
void forEachChunk(size_t chunkCount, unsigned threads, const Fn& fn, const std::function<void(size_t)>& done = {}) {
  std::atomic<size_t> next{0}, finished{0};
  auto work = [&](bool caller) {
    for (size_t chunk; (chunk = next.fetch_add(1, std::memory_order_relaxed)) < chunkCount;) {
      fn(chunk);
      const size_t count = finished.fetch_add(1, std::memory_order_relaxed) + 1;
      if (caller && done) done(count);
    }
  };
  std::vector<std::thread> helpers;
  const size_t helperCount = std::min<size_t>(threads, chunkCount) - (chunkCount > 0 ? 1 : 0);
  for (size_t i = 0; i < helperCount; ++i) {
    try {
      helpers.emplace_back(work, false);
    } catch (const std::system_error&) {
      break;
    }
  }
  work(true);
  for (std::thread& t : helpers) t.join();
}

}  // namespace patchwave
