// Splitting a loop over [0, n) into contiguous slices on threads, for loops whose iterations
// are independent and write only their own outputs: the results are the serial loop's bytes
// for any thread count (every sum over the slices is left to the caller, in index order).
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vismap {

// A stage's thread count: `threads` when positive, else every core (the CLI's `--threads 0`).
inline int ThreadsOrAllCores(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The number of slices ForSlices and SliceWorkers::Run cut [0, n) into.
inline size_t SliceCount(size_t n, int threads, size_t min_per_thread) {
  return std::max<size_t>(1, std::min<size_t>(std::max(threads, 1), n / std::max<size_t>(1, min_per_thread)));
}

// body(begin, end) on SliceCount(n, threads, min_per_thread) slices, the calling thread taking
// the first, each call starting its threads (~30-150 us each here, hence min_per_thread; see
// SliceWorkers for many short loops).
template <typename Body>
void ForSlices(size_t n, int threads, size_t min_per_thread, const Body& body) {
  const size_t count = SliceCount(n, threads, min_per_thread);
  if (count == 1) {
    body(size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(count - 1);
  for (size_t t = 1; t < count; ++t)
    pool.emplace_back([&body, n, count, t] { body(n * t / count, n * (t + 1) / count); });
  body(size_t{0}, n / count);
  for (std::thread& worker : pool) worker.join();
}

// body(begin, end) on chunks of `chunk` indices of [0, n) that `threads` threads (the calling
// one among them) take in turn: for loops whose iterations cost unevenly, where equal slices
// leave a thread waiting. The body must not throw.
template <typename Body>
void ForChunksInTurn(size_t n, size_t chunk, int threads, const Body& body) {
  chunk = std::max<size_t>(1, chunk);
  const size_t chunks = (n + chunk - 1) / chunk;
  const size_t count = std::min<size_t>(std::max(threads, 1), chunks);
  if (count <= 1) {
    if (n > 0) body(size_t{0}, n);
    return;
  }
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t c = next++; c < chunks; c = next++) body(c * chunk, std::min(n, (c + 1) * chunk));
  };
  std::vector<std::thread> pool;
  pool.reserve(count - 1);
  for (size_t t = 1; t < count; ++t) pool.emplace_back(work);
  work();
  for (std::thread& worker : pool) worker.join();
}

// ForSlices on threads started once: for a solver's dozens of short loops a solve. The bodies
// must not throw. Not reentrant: one Run at a time.
class SliceWorkers {
 public:
  explicit SliceWorkers(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { Work(static_cast<size_t>(t)); });
  }
  ~SliceWorkers() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  SliceWorkers(const SliceWorkers&) = delete;
  SliceWorkers& operator=(const SliceWorkers&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  template <typename Body>
  void Run(size_t n, size_t min_per_thread, const Body& body) {
    const size_t count = SliceCount(n, threads(), min_per_thread);
    if (count == 1) {
      body(size_t{0}, n);
      return;
    }
    const std::function<void(size_t, size_t)> job = [&body](size_t b, size_t e) { body(b, e); };
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &job;
      n_ = n;
      count_ = count;
      pending_ = count - 1;
      ++generation_;
    }
    wake_.notify_all();
    body(size_t{0}, n / count);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
  }

 private:
  void Work(size_t t) {
    uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (t >= count_) continue;  // this Run has fewer slices than threads
      const std::function<void(size_t, size_t)>* job = job_;
      const size_t n = n_, count = count_;
      lock.unlock();
      (*job)(n * t / count, n * (t + 1) / count);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t, size_t)>* job_ = nullptr;
  size_t n_ = 0, count_ = 0, pending_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace vismap
