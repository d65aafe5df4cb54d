// ThreadPool: a fixed team of worker threads that run one function together.
//
// The engine's step is a few short phases (a few microseconds each for a
// small hopper), so the workers spin briefly before they sleep (C++20
// atomic wait), instead of a condition variable per phase; and every
// signal between threads is a store to a cache line of the signalling
// thread's own, which the others only read, so that a wake, a barrier or a
// join costs about one transfer of a line between cores. Work is split by
// the caller into ranges of particles; every output element is written by
// exactly one thread and every reduction is done over fixed blocks in a
// fixed order, so results do not depend on the thread count.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

namespace hopper {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return size_; }

  // Runs fn(t) for every t in [0, size()), the caller taking t = 0, and
  // returns when all have finished.
  void run(const std::function<void(int)>& fn);

  // Inside run(), called by thread t: waits until every thread of the team
  // has reached it. Each thread must call it the same number of times in
  // one run.
  void barrier(int t);

  // A barrier in two halves, for a thread that needs only some of the
  // others: arrive(t) marks that thread t has reached its next barrier and
  // returns that barrier's number; wait_for(u, e) waits until thread u has
  // reached barrier e. barrier(t) is arrive(t) and waiting for every other
  // thread; every thread still arrives at every barrier.
  uint32_t arrive(int t);
  void wait_for(int u, uint32_t e) const;

  // Splits [0, n) into size() contiguous ranges and runs fn(begin, end) on each.
  template <class F>
  void parallel_for(size_t n, F&& fn) {
    if (size_ == 1 || n < 2 * static_cast<size_t>(size_)) {
      fn(size_t{0}, n);
      return;
    }
    run([&](int t) {
      size_t b = n * static_cast<size_t>(t) / static_cast<size_t>(size_);
      size_t e = n * static_cast<size_t>(t + 1) / static_cast<size_t>(size_);
      fn(b, e);
    });
  }

 private:
  void worker(int t);

  // one cache line a thread: what it signals to the others
  // (32-bit counters, compared by their wrapping difference: waiting on a
  // 32-bit atomic is a futex on the counter itself, with no shared state)
  struct alignas(64) Line {
    std::atomic<uint32_t> done{0};      // the last run it finished (workers)
    std::atomic<uint32_t> arrived{0};   // the barriers it has reached, counted over all runs
  };

  int size_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* job_ = nullptr;
  alignas(64) std::atomic<uint32_t> generation_{0};   // the runs begun (the caller's line)
  std::atomic<bool> stop_{false};
  std::unique_ptr<Line[]> lines_;
};

}  // namespace hopper
