// Cost of the measurements against the step they observe: a settled,
// discharging fig1 hopper of 1500 grains (app/bench.h), stepped with the
// Measurements fed every step as `hopper run` feeds them. The target is an
// overhead below 10% of a step; `overhead_fraction` is measured directly,
// as CPU time of the one thread that runs both. The on-demand figures
// (spectrum, whole summary) are timed apart: a live panel asks for them at
// its frame rate, not every step. BM_ObservedSteps times whole observed
// steps against unobserved ones, in turns.
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <memory>
#include <random>
#include <vector>

#include "app/bench.h"
#include "engine/json_writer.h"
#include "engine/measurements.h"
#include "engine/spectrum.h"

namespace {

// CPU time of this thread: the machine may be shared, and a one-thread step
// and the measurements both run on it
double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_MeasurementOverhead(benchmark::State& state) {
  auto sim = hopper::make_settled_hopper(1500, 1);
  hopper::Measurements m(sim->params());
  constexpr int kBatch = 100;   // one density frame
  double step_s = 0, observe_s = 0;
  int64_t n = 0;
  for (auto _ : state) {
    // a frame's worth of steps, then a frame's worth of observations of the
    // state reached (the same per-sample work as observing each step: one
    // pass over the centres, and one frame closed)
    const double t0 = thread_cpu_s();
    for (int k = 0; k < kBatch; ++k) sim->step();
    const double t1 = thread_cpu_s();
    for (int k = 0; k < kBatch; ++k) {
      m.observe(*sim);
      m.clear_jam(*sim);
    }
    const double t2 = thread_cpu_s();
    step_s += t1 - t0;
    observe_s += t2 - t1;
    n += kBatch;
  }
  state.counters["step_us"] = 1e6 * step_s / static_cast<double>(n);
  state.counters["measure_us"] = 1e6 * observe_s / static_cast<double>(n);
  state.counters["overhead_fraction"] = observe_s / step_s;
  state.counters["grains"] = static_cast<double>(sim->in_hopper());
  state.counters["frames"] = static_cast<double>(m.frames());
}

void BM_ObservedSteps(benchmark::State& state) {
  // the settled 1500-grain hopper as `hopper run` steps it (every step
  // observed: Measurements::advance, batches up to each frame's close) and,
  // in turns a frame's worth of steps each, as `hopper bench` does (batches,
  // nothing observed), on 1 or 2 threads: the wall time of each, and the
  // observed steps' over the others'
  const int threads = static_cast<int>(state.range(0));
  auto observed = hopper::make_settled_hopper(1500, threads);
  auto plain = hopper::make_settled_hopper(1500, threads);
  hopper::Measurements m(observed->params());
  constexpr int64_t kFrame = 100;   // one density frame
  double observed_s = 0, plain_s = 0, grains_observed = 0, grains_plain = 0;
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = clock::now();
    for (int64_t k = 0; k < kFrame;) {
      const double in = static_cast<double>(observed->in_hopper());
      const int64_t done = m.advance(*observed, kFrame - k);
      m.clear_jam(*observed);
      grains_observed += in * static_cast<double>(done);
      k += done;
    }
    const auto t1 = clock::now();
    grains_plain += hopper::run_counting(*plain, kFrame);
    const auto t2 = clock::now();
    observed_s += std::chrono::duration<double>(t1 - t0).count();
    plain_s += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["observed_particle_steps_per_s"] = grains_observed / observed_s;
  state.counters["plain_particle_steps_per_s"] = grains_plain / plain_s;
  state.counters["observed_over_plain_time"] =
      (observed_s / grains_observed) / (plain_s / grains_plain);
  state.counters["frames"] = static_cast<double>(m.frames());
}

void BM_SpectrumOnDemand(benchmark::State& state) {
  // a probe series of 4 segments of 4096 frames, recomputed as a panel does
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  std::vector<double> x(4 * 4096);
  for (auto& v : x) v = g(rng);
  hopper::SpectrumAnalyzer a;
  for (auto _ : state) {
    hopper::Spectrum s = a.compute(x.data(), x.size(), 3.3e-4, {});
    benchmark::DoNotOptimize(s.fit.alpha);
  }
}

void BM_SummaryOnDemand(benchmark::State& state) {
  // every derived figure (spectrum, rate, contrast, stagnant zones) after
  // 0.1 s of flow
  auto sim = hopper::make_settled_hopper(1500, 1);
  hopper::Measurements m(sim->params());
  sim->add_observer([&m](const hopper::Simulation& s) { m.observe(s); });
  sim->run(30000);
  for (auto _ : state) {
    hopper::JsonWriter j;
    j.begin_object();
    m.write_summary(j);
    j.end_object();
    benchmark::DoNotOptimize(j.str().size());
  }
  state.counters["frames"] = static_cast<double>(m.frames());
}

}  // namespace

BENCHMARK(BM_MeasurementOverhead)->Iterations(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObservedSteps)->Arg(1)->Arg(2)->Iterations(200)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SpectrumOnDemand)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SummaryOnDemand)->Unit(benchmark::kMillisecond);
