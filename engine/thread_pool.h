// ThreadPool: a fixed team of worker threads that run one function together.
//
// The engine's step is a few short phases (a few microseconds each for a
// small hopper), so a waiting thread spins before it sleeps (a futex on the
// counter it waits for), instead of a condition variable per phase: while
// the teams of the process have a core a thread, for up to kSpin (the steps
// of a run follow each other within that, and a sleep and a wake-up cost
// more than a step), with more threads than cores briefly, yielding the
// core. Every signal between threads is a store to a cache line of the
// signalling thread's own, which the others only read, so that a wake, a
// barrier or a join costs about one transfer of a line between cores; it
// makes a system call only when a thread of this pool is asleep (the pool
// counts its sleepers). Work is split by the caller into ranges of
// particles; every output element is written by exactly one thread and every
// reduction is done over fixed blocks in a fixed order, so results do not
// depend on the thread count.
#pragma once

#include <atomic>
#include <chrono>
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

  // Between runs, by the caller that will go on alone for a while: the
  // other threads go to sleep at once instead of spinning for the next run
  // (which wakes them). Where the machine runs two threads on one core (a
  // virtual machine's vCPUs on one physical core, say), a spinning thread
  // takes part of the core from the caller.
  void rest() {
    if (!resting_.load(std::memory_order_relaxed)) resting_.store(true, std::memory_order_relaxed);
  }
  bool resting() const { return resting_.load(std::memory_order_relaxed); }
  // the threads of the team asleep now (waiting in a futex)
  int asleep() const { return static_cast<int>(sleepers_.load(std::memory_order_relaxed)); }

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

  // A few words that thread t hands to the others with its next arrival,
  // in the cache line of its count, so that one transfer of the line
  // carries both: put(t, w, v) before arrive(t) (or barrier(t)), and any
  // thread u that has waited for that arrival reads take(t, w). A word put
  // for one barrier must not be put again before every reader has taken
  // it (the readers alternate between words by the barrier's parity, say).
  static constexpr int kWords = 4;
  void put(int t, int w, uint64_t v) { lines_[t].words[w].store(v, std::memory_order_relaxed); }
  uint64_t take(int u, int w) const { return lines_[u].words[w].load(std::memory_order_relaxed); }

  // how long a waiting thread spins before it sleeps, while the teams of
  // the process have a core a thread (with more threads than cores it spins
  // 256 pauses, then yields 64 times)
  static constexpr std::chrono::microseconds kSpin{200};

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
  // waits until the counter a has reached target (wrapping difference)
  void wait_at_least(const std::atomic<uint32_t>& a, uint32_t target) const;
  // stores v in a and wakes the threads asleep on it, if any are asleep
  void signal(std::atomic<uint32_t>& a, uint32_t v);

  // one cache line a thread: what it signals to the others
  // (32-bit counters, compared by their wrapping difference; a sleeping
  // waiter is a futex on the counter itself)
  struct alignas(64) Line {
    std::atomic<uint32_t> done{0};      // the last run it finished (workers)
    std::atomic<uint32_t> arrived{0};   // the barriers it has reached, counted over all runs
    std::atomic<uint64_t> words[kWords] = {};   // put()
  };
  static_assert(sizeof(Line) == 64);

  int size_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* job_ = nullptr;
  alignas(64) std::atomic<uint32_t> generation_{0};   // the runs begun (the caller's line)
  std::atomic<bool> stop_{false};
  std::atomic<bool> resting_{false};   // rest(): a worker waiting for a run sleeps at once
  std::unique_ptr<Line[]> lines_;
  // the threads asleep in wait_at_least (its own line: written only by a
  // thread that goes to sleep or wakes up, read by every signal)
  alignas(64) mutable std::atomic<uint32_t> sleepers_{0};
};

}  // namespace hopper
