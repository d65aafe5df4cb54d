// Engine speed: particle-steps per second of a settled, discharging hopper
// (the fig1 preset) at 1500 and 50,000 grains, on one and two threads, every
// run from the same settled state (app/bench.h).
#include <benchmark/benchmark.h>

#include <memory>

#include "app/bench.h"
#include "engine/thread_pool.h"

namespace {

// an iteration: 100 steps (as `hopper bench` times them)
constexpr int64_t kStepsAnIteration = 100;

void BM_HopperStep(benchmark::State& state) {
  // every run from the same settled state (not timed)
  auto s = hopper::make_settled_hopper(state.range(0), static_cast<int>(state.range(1)));
  auto& sim = *s;
  double grains = 0;
  for (auto _ : state) grains += hopper::run_counting(sim, kStepsAnIteration);
  state.counters["particle_steps_per_s"] = benchmark::Counter(grains, benchmark::Counter::kIsRate);
  state.counters["grains"] = static_cast<double>(sim.in_hopper());
}

}  // namespace

// the windows of `hopper bench` and of the LAMMPS peer (tests/bench/lammps):
// 30,000 steps of the 1500-grain hopper, 10,000 of the 50,000-grain one
// (the time is that of 100 steps)
BENCHMARK(BM_HopperStep)->Args({1500, 1})->Args({1500, 2})->Iterations(300)
    ->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_HopperStep)->Args({50000, 1})->Args({50000, 2})->Iterations(100)
    ->Unit(benchmark::kMillisecond)->UseRealTime();

namespace {

// The size curve (`hopper bench --curve`): a freshly filled fig1 hopper of
// N grains, one thread, steps only, 100 steps untimed after the fill, then
// 1,000 timed (the time is that of 100 steps, in batches as the command's);
// particle-steps per second against N, and the process's resident memory
// grown over the run, bytes a grain.
void BM_SizeCurve(benchmark::State& state) {
  const double n = static_cast<double>(state.range(0));
  const double before = hopper::resident_bytes();
  auto s = hopper::make_fresh_hopper(state.range(0), 1);
  auto& sim = *s;
  hopper::time_steps(sim, 100);
  double grains = 0;
  for (auto _ : state) grains += hopper::run_counting(sim, kStepsAnIteration);
  state.counters["particle_steps_per_s"] = benchmark::Counter(grains, benchmark::Counter::kIsRate);
  state.counters["bytes_per_grain"] = (hopper::resident_bytes() - before) / n;
}

}  // namespace

BENCHMARK(BM_SizeCurve)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Iterations(10)
    ->Unit(benchmark::kMillisecond)->UseRealTime();

namespace {

// The fixed cost of a step on a team: the signals of one step (a wake, the
// two barriers between drift, forces and gather, a join) with no work in
// between. On two threads this is what a second thread has to win back
// from its half of the work (docs/performance.md).
void BM_TeamStepSignals(benchmark::State& state) {
  hopper::ThreadPool pool(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    pool.run([&](int t) {
      pool.barrier(t);
      pool.barrier(t);
    });
  }
}

}  // namespace

BENCHMARK(BM_TeamStepSignals)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();
