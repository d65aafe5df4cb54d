// ThreadPool: a fixed team of worker threads that run one function together.
//
// The engine's step is a few short phases (a few microseconds each for a
// small hopper), so the workers spin briefly on a generation counter before
// they sleep on it (C++20 atomic wait), instead of a condition variable per
// phase. Work is split by the caller into ranges of particles; every output
// element is written by exactly one thread and every reduction is done over
// fixed blocks in a fixed order, so results do not depend on the thread count.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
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

  // Inside run(): waits until every thread of the team has reached it. Each
  // thread must call it the same number of times in one run.
  void barrier();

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

  int size_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<uint32_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::atomic<int> barrier_count_{0};
  std::atomic<uint32_t> barrier_generation_{0};
};

}  // namespace hopper
