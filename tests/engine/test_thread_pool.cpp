// ThreadPool: every thread runs each job once, barriers order the phases
// (what one thread writes before a barrier, every thread reads after it; a
// thread that waits for some of the others reads what they wrote),
// and the team survives many short runs and long idle gaps, as the step's
// phases use it.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "engine/thread_pool.h"

namespace hopper {
namespace {

TEST(ThreadPool, EveryThreadRunsEachJobOnce) {
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    ASSERT_EQ(pool.size(), threads);
    std::vector<int> hits(static_cast<size_t>(threads), 0);
    for (int r = 0; r < 1000; ++r) pool.run([&](int t) { ++hits[static_cast<size_t>(t)]; });
    for (int t = 0; t < threads; ++t) EXPECT_EQ(hits[static_cast<size_t>(t)], 1000) << threads;
  }
  ThreadPool none(0);   // fewer than one thread: the caller alone
  EXPECT_EQ(none.size(), 1);
}

// rest(): the workers go to sleep instead of spinning, and the next run
// wakes them; runs with barriers between rests stay whole
TEST(ThreadPool, RestedWorkersSleepAndTheNextRunWakesThem) {
  ThreadPool pool(3);
  std::vector<int> hits(3, 0);
  for (int r = 0; r < 200; ++r) {
    pool.run([&](int t) {
      pool.barrier(t);
      ++hits[static_cast<size_t>(t)];
    });
    EXPECT_FALSE(pool.resting());
    pool.rest();
    EXPECT_TRUE(pool.resting());
    if (r % 50 == 0) {
      // both workers asleep, long before a spin would have ended on its own
      // time on a loaded machine too (the deadline only bounds a failure)
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (pool.asleep() < 2 && std::chrono::steady_clock::now() < until)
        std::this_thread::yield();
      EXPECT_EQ(pool.asleep(), 2) << r;
    }
  }
  pool.run([&](int t) { ++hits[static_cast<size_t>(t)]; });
  EXPECT_FALSE(pool.resting());
  for (int h : hits) EXPECT_EQ(h, 201);
}

TEST(ThreadPool, BarriersOrderThePhasesOfARun) {
  for (int threads : {2, 3, 4}) {
    ThreadPool pool(threads);
    const size_t T = static_cast<size_t>(threads);
    std::vector<int> a(T, 0), b(T, 0);
    int64_t errors = 0;
    std::vector<int64_t> seen(T, 0);
    for (int r = 1; r <= 2000; ++r) {
      pool.run([&](int t) {
        const size_t me = static_cast<size_t>(t);
        a[me] = r;   // phase 1: each writes its own
        pool.barrier(t);
        int64_t s = 0;   // phase 2: each reads all of phase 1
        for (size_t u = 0; u < T; ++u) s += a[u] == r ? 0 : 1;
        b[me] = r;
        pool.barrier(t);
        for (size_t u = 0; u < T; ++u) s += b[u] == r ? 0 : 1;   // phase 3
        seen[me] = s;
      });
      for (int64_t s : seen) errors += s;
    }
    EXPECT_EQ(errors, 0) << threads << " threads";
  }
}

TEST(ThreadPool, WordsPutBeforeABarrierAreTakenAfterIt) {
  // a batch's drift results: each thread puts its words for a barrier by
  // the barrier's parity, and reads every thread's after it, while a
  // thread that is through may already put the next barrier's
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    const size_t T = static_cast<size_t>(threads);
    std::vector<int64_t> errors(T, 0);
    pool.run([&](int t) {
      for (uint64_t r = 1; r <= 20000; ++r) {
        const int w = 2 * static_cast<int>(r & 1);
        pool.put(t, w, r * 1000 + static_cast<uint64_t>(t));
        pool.put(t, w + 1, ~r);
        pool.barrier(t);
        for (int u = 0; u < threads; ++u) {
          errors[static_cast<size_t>(t)] += pool.take(u, w) != r * 1000 + static_cast<uint64_t>(u);
          errors[static_cast<size_t>(t)] += pool.take(u, w + 1) != ~r;
        }
      }
    });
    for (size_t t = 0; t < T; ++t) EXPECT_EQ(errors[t], 0) << threads << " threads, thread " << t;
  }
}

TEST(ThreadPool, WaitForOrdersAThreadAfterTheOnesItNeeds) {
  // the step's gather: thread t needs what the threads before it wrote
  // before arriving, and nothing from the threads after it
  for (int threads : {2, 3, 4}) {
    ThreadPool pool(threads);
    const size_t T = static_cast<size_t>(threads);
    std::vector<int> a(T, 0);
    std::vector<int64_t> seen(T, 0);
    int64_t errors = 0;
    for (int r = 1; r <= 2000; ++r) {
      pool.run([&](int t) {
        const size_t me = static_cast<size_t>(t);
        a[me] = r;
        const uint32_t e = pool.arrive(t);
        for (int u = 0; u < t; ++u) pool.wait_for(u, e);
        int64_t s = 0;
        for (size_t u = 0; u < me; ++u) s += a[u] == r ? 0 : 1;
        seen[me] = s;
        pool.barrier(t);   // arrivals stay counted alike on every thread
      });
      for (int64_t s : seen) errors += s;
    }
    EXPECT_EQ(errors, 0) << threads << " threads";
  }
}

TEST(ThreadPool, WakesAfterSleepingAndParallelForCoversTheRange) {
  ThreadPool pool(2);
  std::atomic<int> total{0};
  for (int r = 0; r < 3; ++r) {
    // long enough for the worker to stop spinning and sleep
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    pool.run([&](int) { total.fetch_add(1); });
  }
  EXPECT_EQ(total.load(), 6);
  std::vector<int> hit(1001, 0);
  pool.parallel_for(hit.size(), [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) ++hit[i];
  });
  for (size_t i = 0; i < hit.size(); ++i) ASSERT_EQ(hit[i], 1) << i;
}

TEST(ThreadPool, TeamsSideBySideWithSleepersAndMoreThreadsThanCores) {
  // one team left asleep while others run short jobs with barriers: the
  // sleeper must not miss its wake-up, nor the others theirs; the teams
  // together have more threads than this machine has cores (the short spin)
  ThreadPool idle(2);
  idle.run([](int) {});
  std::this_thread::sleep_for(std::chrono::milliseconds(5));   // its worker asleep
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> callers;
  std::vector<int> sums(2, 0);
  for (int c = 0; c < 2; ++c)
    callers.emplace_back([&, c] {
      ThreadPool team(cores + 1);
      std::vector<int> part(static_cast<size_t>(team.size()), 0);
      for (int r = 0; r < 300; ++r)
        team.run([&](int t) {
          part[static_cast<size_t>(t)] += 1;
          team.barrier(t);
          if (t == 0)
            for (int u = 1; u < team.size(); ++u) part[0] += part[static_cast<size_t>(u)] - r - 1;
        });
      sums[static_cast<size_t>(c)] = part[0];
    });
  for (auto& th : callers) th.join();
  EXPECT_EQ(sums[0], 300);
  EXPECT_EQ(sums[1], 300);
  std::atomic<int> woke{0};
  idle.run([&](int) { woke.fetch_add(1); });
  EXPECT_EQ(woke.load(), 2);
}

}  // namespace
}  // namespace hopper
