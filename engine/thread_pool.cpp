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

// waits until a counter has reached `target` (it only grows, and is within
// 2^31 of the target: the difference modulo 2^32 tells), spinning, yielding,
// then sleeping on its changes
void wait_at_least(const std::atomic<uint32_t>& a, uint32_t target) {
  for (int round = 0;; ++round) {
    const uint32_t v = a.load(std::memory_order_acquire);
    if (static_cast<int32_t>(v - target) >= 0) return;
    if (round < kSpinRounds) {
      HOPPER_PAUSE();
    } else if (round < kYieldRounds) {
      std::this_thread::yield();
    } else {
      a.wait(v, std::memory_order_acquire);
    }
  }
}
}  // namespace

ThreadPool::ThreadPool(int threads)
    : size_(threads < 1 ? 1 : threads), lines_(new Line[static_cast<size_t>(size_)]) {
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
  // only this thread writes the generation: a store, not a read-modify-write
  const uint32_t g = generation_.load(std::memory_order_relaxed) + 1;
  generation_.store(g, std::memory_order_release);
  generation_.notify_all();
  fn(0);
  for (int t = 1; t < size_; ++t) wait_at_least(lines_[t].done, g);
}

void ThreadPool::barrier(int t) {
  if (size_ == 1) return;
  // each thread counts its own arrivals on its own line, and waits for the
  // others' counts to reach its own
  const uint32_t e = arrive(t);
  for (int u = 0; u < size_; ++u)
    if (u != t) wait_at_least(lines_[u].arrived, e);
}

uint32_t ThreadPool::arrive(int t) {
  std::atomic<uint32_t>& mine = lines_[t].arrived;
  const uint32_t e = mine.load(std::memory_order_relaxed) + 1;
  mine.store(e, std::memory_order_release);
  mine.notify_all();
  return e;
}

void ThreadPool::wait_for(int u, uint32_t e) const { wait_at_least(lines_[u].arrived, e); }

void ThreadPool::worker(int t) {
  // the generation at construction, not at thread start: a run() may begin
  // before this thread is first scheduled
  uint32_t seen = 0;
  for (;;) {
    wait_at_least(generation_, seen + 1);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    (*job_)(t);
    lines_[t].done.store(seen, std::memory_order_release);
    lines_[t].done.notify_all();
  }
}

}  // namespace hopper
