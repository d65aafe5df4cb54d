// Engine speed: particle-steps per second of a settled, discharging hopper
// (the fig1 preset) at 1500 and 50,000 grains, on one and two threads, every
// run from the same settled state (app/bench.h).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "app/bench.h"
#include "engine/big_vector.h"
#include "engine/neighbor_list.h"
#include "engine/pair_scan.h"
#include "engine/simulation.h"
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

// A list build (NeighborList::build) of the settled hopper, alone and on a
// team of two: the rows found again at the grains' positions, the springs
// carried over by slot and the entries indexed, as a step's rebuild between
// sorts does (the settled state of BM_HopperStep, a build untimed first).
void BM_ListBuild(benchmark::State& state) {
  auto s = hopper::make_settled_hopper(state.range(0), 1);
  hopper::Grains g = s->grains();
  const hopper::WallGrains& w = s->walls();
  hopper::NeighborList list = s->neighbors();
  const uint32_t max_id = *std::max_element(g.id.begin(), g.id.end());
  const int threads = static_cast<int>(state.range(1));
  std::unique_ptr<hopper::ThreadPool> pool;
  if (threads > 1) pool = std::make_unique<hopper::ThreadPool>(threads);
  // a second state: every grain moved by up to a quarter of the skin
  // (a fixed pattern), so that the builds take turns between two
  // different lists, as a run's builds find rows that changed
  hopper::Grains moved = g;
  uint64_t h = 88172645463325252ull;
  const auto rnd = [&h] {   // xorshift64, [-1, 1)
    h ^= h << 13;
    h ^= h >> 7;
    h ^= h << 17;
    return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
  };
  for (size_t i = 0; i < moved.size(); ++i) {
    moved.x[i] += 0.25 * s->skin_cm() * rnd();
    moved.y[i] += 0.25 * s->skin_cm() * rnd();
  }
  list.build(g, w, s->skin_cm(), max_id, true, pool.get());
  bool second = false;
  for (auto _ : state) {
    list.build(second ? moved : g, w, s->skin_cm(), max_id, true, pool.get());
    second = !second;
  }
  state.counters["grains"] = static_cast<double>(g.size());
  state.counters["entries_a_grain"] =
      static_cast<double>(list.col.size()) / static_cast<double>(g.size());
}

}  // namespace

BENCHMARK(BM_ListBuild)->Args({1500, 1})->Args({1500, 2})->Args({50000, 1})->Args({50000, 2})
    ->Unit(benchmark::kMicrosecond)->UseRealTime();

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

// The least memory traffic of a one-thread step, streamed in the step's own
// order: range by range of Simulation::kFuseGrains grains, the entries of
// the range's rows (partner and owner slots, sum of radii: 16 bytes an
// entry, read), then the grains' 1/m (read) and x, y, vx, vy (read and
// written back: 72 bytes a grain), with an operation or two an element and
// no contact law. The arrays are the fresh hopper's own (BM_SizeCurve's
// state, the list as its last build left it); the state is a copy, so the
// hopper is not changed. Each iteration times 100 such passes and then,
// as the step's time to set beside them, 100 steps of the same hopper
// (run_counting, as BM_SizeCurve): `step_over_floor` is how many times
// the floor's time a step takes. The step streams more than the floor
// (the springs and effective masses of the touching pairs, the held bits,
// the walls): the floor's bytes are a lower bound of the step's.
void BM_MemoryFloor(benchmark::State& state) {
  auto s = hopper::make_fresh_hopper(state.range(0), 1);
  auto& sim = *s;
  hopper::time_steps(sim, 100);
  double floor_s = 0, step_s = 0, floor_bytes = 0, grain_passes = 0, step_grains = 0;
  for (auto _ : state) {
    const hopper::Grains& g = sim.grains();
    const hopper::NeighborList& L = sim.neighbors();
    const size_t n = g.size();
    hopper::BigVector<double> x(g.x), y(g.y), vx(g.vx), vy(g.vy);
    const double* inv_m = g.inv_m.data();
    const uint32_t* row = L.row.data();
    const uint32_t* col = L.col.data();
    const uint32_t* owner = L.owner.data();
    const double* R = L.R.data();
    const double dt = 1e-9;
    uint64_t acc = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int pass = 0; pass < kStepsAnIteration; ++pass) {
      for (size_t b = 0; b < n; b += hopper::Simulation::kFuseGrains) {
        const size_t e = std::min(n, b + hopper::Simulation::kFuseGrains);
        for (size_t k = row[b]; k < row[e]; ++k)
          acc += (owner[k] ^ col[k]) + std::bit_cast<uint64_t>(R[k]);
        for (size_t i = b; i < e; ++i) {
          vx[i] += dt * inv_m[i];
          vy[i] -= dt * inv_m[i];
          x[i] += dt * vx[i];
          y[i] += dt * vy[i];
        }
      }
      benchmark::DoNotOptimize(acc);
      benchmark::ClobberMemory();
    }
    const auto t1 = std::chrono::steady_clock::now();
    floor_s += std::chrono::duration<double>(t1 - t0).count();
    floor_bytes += static_cast<double>(kStepsAnIteration) *
                   (16.0 * static_cast<double>(row[n]) + 72.0 * static_cast<double>(n));
    grain_passes += static_cast<double>(kStepsAnIteration) * static_cast<double>(n);
    const auto t2 = std::chrono::steady_clock::now();
    step_grains += hopper::run_counting(sim, kStepsAnIteration);
    step_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  }
  state.counters["floor_ns_a_grain"] = 1e9 * floor_s / grain_passes;
  state.counters["step_ns_a_grain"] = 1e9 * step_s / step_grains;
  state.counters["step_over_floor"] = (step_s / step_grains) / (floor_s / grain_passes);
  state.counters["floor_bytes_a_grain"] = floor_bytes / grain_passes;
  state.counters["floor_GB_per_s"] = floor_bytes / floor_s / 1e9;
}

}  // namespace

BENCHMARK(BM_MemoryFloor)->Arg(1000)->Arg(100000)->Arg(1000000)->Iterations(10)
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

namespace {

// What a barrier costs a team of two between steps of work: each thread
// does the same few microseconds of its own arithmetic on its own array
// (a step's half at 1500 grains is some 7 µs), 1000 steps a run, and with
// arg 1 meets the other at a barrier after each step (as a batch's steps
// do), with arg 0 never. The time of a run in ms is a step's in µs; the
// difference of the two is the barrier's cost with work between (a line's
// transfer each way, and the two threads' work ending at different times).
void BM_TeamBarrierBetweenSteps(benchmark::State& state) {
  hopper::ThreadPool pool(2);
  const bool meet = state.range(0) != 0;
  constexpr int kSteps = 1000;
  std::vector<double> a(2 * 1024, 1.0);   // each thread's 700 values on lines of their own
  double out[2] = {0, 0};
  for (auto _ : state) {
    pool.run([&](int t) {
      double* v = a.data() + 1024 * t;
      double sum = 0;
      for (int k = 0; k < kSteps; ++k) {
        for (int r = 0; r < 2; ++r)
          for (int i = 0; i < 700; ++i) {
            v[i] = v[i] * 0.999 + 0.001 * sum;
            sum += v[i];
          }
        if (meet) pool.barrier(t);
      }
      out[t] = sum;
    });
    benchmark::DoNotOptimize(out);
  }
}

}  // namespace

BENCHMARK(BM_TeamBarrierBetweenSteps)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

namespace {

// The force phase's scan of the listed pairs for the touching ones
// (engine/pair_scan.h), the scalar loop (arg 0) against the path the
// processor takes (arg 1) and each path by name (args 2-4, below): 1500
// grains packed in rows of 40, slightly apart or pressed together at
// random, each row grain's partners within 1.15 diameters listed in slot
// order, as a settled pile's list; the list scanned in chunks of 256
// entries, as the force phase does.
void BM_PairScan(benchmark::State& state) {
  // 0: the reference loop; 1: the path scan_touching takes; 2, 3, 4: the
  // paths of 64 a word, 64 a word with AVX2, AVX-512 (where supported)
  const bool scalar = state.range(0) == 0;
  const bool chosen = state.range(0) == 1;
  const hopper::ScanPath path = state.range(0) == 3   ? hopper::ScanPath::kAvx2
                                : state.range(0) == 4 ? hopper::ScanPath::kAvx512
                                                      : hopper::ScanPath::kWords;
  if (!scalar && !chosen && !hopper::scan_path_supported(path)) {
    state.SkipWithError("not supported by this processor");
    return;
  }
  constexpr size_t kGrains = 1500, kWide = 40;
  constexpr double kD = 0.1;   // cm
  std::vector<double> x(kGrains), y(kGrains), R, ds;
  std::vector<uint32_t> owner, col;
  uint64_t h = 88172645463325252ull;
  const auto rnd = [&h] {   // xorshift64, [0, 1)
    h ^= h << 13;
    h ^= h >> 7;
    h ^= h << 17;
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  };
  for (size_t i = 0; i < kGrains; ++i) {
    const size_t r = i / kWide, c = i % kWide;
    x[i] = kD * (static_cast<double>(c) + 0.5 * static_cast<double>(r % 2)) + 0.01 * kD * rnd();
    y[i] = kD * 0.866 * static_cast<double>(r) + 0.01 * kD * rnd();
  }
  for (uint32_t i = 0; i < kGrains; ++i)
    for (uint32_t j = i + 1; j < kGrains && j <= i + kWide + 1; ++j) {
      const double dx = x[j] - x[i], dy = y[j] - y[i];
      if (dx * dx + dy * dy > 1.15 * 1.15 * kD * kD) continue;
      owner.push_back(i);
      col.push_back(j);
      R.push_back(kD * (0.99 + 0.02 * rnd()));   // about half touch
      ds.push_back(0.0);
    }
  const size_t n = owner.size();
  std::vector<uint64_t> held((n + 63) / 64, ~uint64_t{0});
  std::vector<uint32_t> sel(256);
  std::vector<double> sel_ds(256);
  size_t touching = 0;
  for (auto _ : state) {
    for (size_t k0 = 0; k0 < n; k0 += 256) {
      const size_t m = std::min<size_t>(256, n - k0);
      touching += scalar ? hopper::scan_touching_scalar(k0, m, owner.data(), col.data(), x.data(),
                                                         y.data(), R.data(), ds.data(),
                                                         {held.data()}, sel.data(), sel_ds.data())
                         : chosen ? hopper::scan_touching(kGrains, k0, m, owner.data(), col.data(),
                                                          x.data(), y.data(), R.data(), ds.data(),
                                                          {held.data()}, sel.data(), sel_ds.data())
                                  : hopper::scan_touching_on(path, k0, m, owner.data(), col.data(),
                                                             x.data(), y.data(), R.data(),
                                                             ds.data(), {held.data()}, sel.data(),
                                                             sel_ds.data());
    }
    benchmark::DoNotOptimize(touching);
  }
  state.counters["entries_per_s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["entries_a_grain"] = static_cast<double>(n) / kGrains;
  state.counters["touching"] =
      static_cast<double>(touching) / static_cast<double>(n * state.iterations());
  state.SetLabel(scalar   ? "scalar"
                 : chosen ? std::string("chosen: ") +
                                hopper::scan_path_name(hopper::scan_touching_path(kGrains))
                          : std::string(hopper::scan_path_name(path)));
}

}  // namespace

BENCHMARK(BM_PairScan)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);
