#include "engine/thread_pool.h"

#include <algorithm>
#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define HOPPER_PAUSE() _mm_pause()
#else
#define HOPPER_PAUSE() ((void)0)
#endif

namespace hopper {

namespace {

// with more threads than cores (a thread being waited for may need the
// waiter's core): pauses, then yields, before sleeping
constexpr int kSpinRounds = 256;
constexpr int kYieldRounds = 64;

// the threads of every team of the process (the callers included), against
// the cores: a waiter spins long only while each has a core
std::atomic<int> g_team_threads{0};
const int g_cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

bool reached(uint32_t v, uint32_t target) { return static_cast<int32_t>(v - target) >= 0; }

#if defined(__linux__)
static_assert(sizeof(std::atomic<uint32_t>) == sizeof(uint32_t) &&
              std::atomic<uint32_t>::is_always_lock_free);
// the futex is the counter's own word: a sleeper wakes when it changes
void sleep_while(const std::atomic<uint32_t>& a, uint32_t v) {
  syscall(SYS_futex, reinterpret_cast<const uint32_t*>(&a), FUTEX_WAIT_PRIVATE, v, nullptr,
          nullptr, 0);
}
void wake_all(std::atomic<uint32_t>& a) {
  syscall(SYS_futex, reinterpret_cast<uint32_t*>(&a), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr,
          nullptr, 0);
}
#else
void sleep_while(const std::atomic<uint32_t>& a, uint32_t v) { a.wait(v, std::memory_order_seq_cst); }
void wake_all(std::atomic<uint32_t>& a) { a.notify_all(); }
#endif
}  // namespace

void ThreadPool::wait_at_least(const std::atomic<uint32_t>& a, uint32_t target) const {
  if (reached(a.load(std::memory_order_acquire), target)) return;
  if (g_team_threads.load(std::memory_order_relaxed) <= g_cores) {
    const auto t0 = std::chrono::steady_clock::now();
    do {
      for (int i = 0; i < 64; ++i) {
        HOPPER_PAUSE();
        if (reached(a.load(std::memory_order_acquire), target)) return;
      }
    } while (!resting_.load(std::memory_order_relaxed) &&
             std::chrono::steady_clock::now() - t0 < kSpin);
  } else {
    for (int i = 0; i < kSpinRounds; ++i) {
      HOPPER_PAUSE();
      if (reached(a.load(std::memory_order_acquire), target)) return;
    }
    for (int i = 0; i < kYieldRounds; ++i) {
      std::this_thread::yield();
      if (reached(a.load(std::memory_order_acquire), target)) return;
    }
  }
  // asleep: counted first, so that a signal after the load below sees the
  // count (both sequentially consistent) and wakes; a signal before it
  // changed the word, which the futex checks before sleeping
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  for (;;) {
    const uint32_t v = a.load(std::memory_order_seq_cst);
    if (reached(v, target)) break;
    sleep_while(a, v);
  }
  sleepers_.fetch_sub(1, std::memory_order_relaxed);
}

void ThreadPool::signal(std::atomic<uint32_t>& a, uint32_t v) {
  a.store(v, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) != 0) wake_all(a);
}

ThreadPool::ThreadPool(int threads)
    : size_(threads < 1 ? 1 : threads), lines_(new Line[static_cast<size_t>(size_)]) {
  if (size_ > 1) g_team_threads.fetch_add(size_, std::memory_order_relaxed);
  for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { worker(t); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_release);
  signal(generation_, generation_.load(std::memory_order_relaxed) + 1);
  for (auto& th : threads_) th.join();
  if (size_ > 1) g_team_threads.fetch_sub(size_, std::memory_order_relaxed);
}

void ThreadPool::run(const std::function<void(int)>& fn) {
  if (size_ == 1) {
    fn(0);
    return;
  }
  // (written only when it changes: a caller that hands the same job every
  // time leaves its line in the other cores' caches)
  if (job_ != &fn) job_ = &fn;
  if (resting_.load(std::memory_order_relaxed)) resting_.store(false, std::memory_order_relaxed);
  // only this thread writes the generation: a store, not a read-modify-write
  const uint32_t g = generation_.load(std::memory_order_relaxed) + 1;
  signal(generation_, g);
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
  signal(mine, e);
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
    signal(lines_[t].done, seen);
  }
}

}  // namespace hopper
