#include "engine/thread_pool.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define HOPPER_PAUSE() _mm_pause()
#else
#define HOPPER_PAUSE() ((void)0)
#endif

namespace hopper {

namespace {
// a step's phases follow each other within microseconds while the engine
// runs, and sleeping between them would cost more than the phase itself: so
// spin a little, then yield the core (when there are more threads than cores
// the thread being waited for needs it), and only then sleep
constexpr int kSpinRounds = 256;
constexpr int kYieldRounds = kSpinRounds + 64;

inline void backoff(int round) {
  if (round < kSpinRounds) {
    HOPPER_PAUSE();
  } else {
    std::this_thread::yield();
  }
}
}  // namespace

ThreadPool::ThreadPool(int threads) : size_(threads < 1 ? 1 : threads) {
  for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { worker(t); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (auto& th : threads_) th.join();
}

void ThreadPool::run(const std::function<void(int)>& fn) {
  if (size_ == 1) {
    fn(0);
    return;
  }
  job_ = &fn;
  pending_.store(size_ - 1, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  fn(0);
  // wait for the others
  for (int spin = 0; pending_.load(std::memory_order_acquire) != 0; ++spin) {
    if (spin < kYieldRounds) {
      backoff(spin);
    } else {
      int p = pending_.load(std::memory_order_acquire);
      if (p != 0) pending_.wait(p, std::memory_order_acquire);
    }
  }
}

void ThreadPool::barrier() {
  if (size_ == 1) return;
  const uint32_t g = barrier_generation_.load(std::memory_order_acquire);
  if (barrier_count_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    // the last to arrive opens it for the others
    barrier_count_.store(0, std::memory_order_relaxed);
    barrier_generation_.fetch_add(1, std::memory_order_acq_rel);
    barrier_generation_.notify_all();
    return;
  }
  for (int spin = 0; barrier_generation_.load(std::memory_order_acquire) == g; ++spin) {
    if (spin < kYieldRounds) {
      backoff(spin);
    } else {
      barrier_generation_.wait(g, std::memory_order_acquire);
    }
  }
}

void ThreadPool::worker(int t) {
  // the generation at construction, not at thread start: a run() may begin
  // before this thread is first scheduled
  uint32_t seen = 0;
  for (;;) {
    uint32_t g;
    for (int spin = 0; (g = generation_.load(std::memory_order_acquire)) == seen; ++spin) {
      if (spin < kYieldRounds) {
        backoff(spin);
      } else {
        generation_.wait(seen, std::memory_order_acquire);
      }
    }
    seen = g;
    if (stop_.load(std::memory_order_acquire)) return;
    (*job_)(t);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace hopper
