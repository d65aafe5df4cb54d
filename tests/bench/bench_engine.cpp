// Engine speed: particle-steps per second of a settled, discharging hopper
// (the fig1 preset) at 1500 and 50,000 grains, on one and two threads.
#include <benchmark/benchmark.h>

#include <memory>

#include "app/bench.h"

namespace {

void BM_HopperStep(benchmark::State& state) {
  // every run from the same settled state (not timed)
  auto s = hopper::make_settled_hopper(state.range(0), static_cast<int>(state.range(1)));
  auto& sim = *s;
  double grains = 0;
  for (auto _ : state) {
    grains += static_cast<double>(sim.in_hopper());
    sim.step();
  }
  state.counters["particle_steps_per_s"] = benchmark::Counter(grains, benchmark::Counter::kIsRate);
  state.counters["grains"] = static_cast<double>(sim.in_hopper());
}

}  // namespace

BENCHMARK(BM_HopperStep)->Args({1500, 1})->Args({1500, 2})->Args({50000, 1})->Args({50000, 2})
    ->Unit(benchmark::kMicrosecond)->UseRealTime()->MinTime(2.0);
