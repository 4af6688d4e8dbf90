// Splitting a loop over [0, n) into contiguous slices on threads, for loops whose iterations
// are independent and write only their own outputs: the results are the serial loop's bytes
// for any thread count (every sum over the slices is left to the caller, in index order).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace vismap {

// body(begin, end) on min(threads, n / min_per_thread) slices (at least one), the calling
// thread taking the first. Starting a thread costs ~30 us, hence min_per_thread.
template <typename Body>
void ForSlices(size_t n, int threads, size_t min_per_thread, const Body& body) {
  const size_t per = std::max<size_t>(1, min_per_thread);
  const size_t count = std::max<size_t>(1, std::min<size_t>(std::max(threads, 1), n / per));
  if (count == 1) {
    body(size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(count - 1);
  for (size_t t = 1; t < count; ++t) pool.emplace_back([&body, n, count, t] { body(n * t / count, n * (t + 1) / count); });
  body(size_t{0}, n / count);
  for (std::thread& worker : pool) worker.join();
}

}  // namespace vismap
