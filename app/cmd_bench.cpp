// hopper bench: particle-steps per second of the standard scenarios on this machine.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "app/bench.h"
#include "app/command.h"
#include "app/preset_io.h"

namespace hopper {
namespace {

// the machine's capacity is measured for copies of at most this many grains in all
constexpr int64_t kCapacityGrains = 4000000;

struct BenchArgs {
  std::vector<int> threads;
  std::vector<int64_t> particles;
  int64_t steps = 0;   // 0: default_window_steps
  std::vector<std::string> sets;
  int repeats = 3;
};

int bench_command(BenchArgs a) {
  if (a.threads.empty()) a.threads = {1, 2};
  if (a.particles.empty()) a.particles = {1500, 50000};
  for (int t : a.threads)
    if (t < 1 || t > 256) throw UsageError("--threads " + std::to_string(t) + ": allowed 1..256");
  for (int64_t n : a.particles)
    if (n < 10 || n > 5000000)
      throw UsageError("--particles " + std::to_string(n) + ": allowed 10..5000000");
  if (a.steps < 0 || a.steps > 100000000 || a.steps % 100 != 0)
    throw UsageError("--steps " + std::to_string(a.steps) +
                     ": allowed a multiple of 100 in 100..100000000 (0: the default windows)");
  if (a.repeats < 1 || a.repeats > 100) throw UsageError("--repeats: allowed 1..100");
  {
    // bad overrides are refused before any work
    Params p = load_preset("fig1");
    for (const auto& s : a.sets) apply_override(p, s);
    validate(p);
  }
  std::printf("hopper bench: fig1 hopper settled behind the gate, then discharging;\n"
              "every run starts from the same settled state, median of %d runs; the thread\n"
              "counts take turns, a run each a round, and 'vs first' is the median over the\n"
              "rounds of a run's speed over the same round's run of the first thread count;\n"
              "'machine' is the most that many threads can gain here over one: as many\n"
              "one-thread runs at once, each its own hopper, against one alone, for a\n"
              "quarter of the steps, each round (median; - where not measured: more\n"
              "threads than cores, or over %lld grains in all)\n",
              a.repeats, static_cast<long long>(kCapacityGrains));
  std::printf("%10s %8s %8s %14s %18s %10s %10s %9s %8s\n", "particles", "threads", "steps",
              "median p-st/s", "min..max", "steps/s", "grains", "vs first", "machine");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int64_t n : a.particles) {
    const int64_t steps = a.steps > 0 ? a.steps : default_window_steps(n);
    // rounds of one run per thread count, so that a machine whose speed
    // drifts meets every thread count alike
    std::vector<std::vector<BenchResult>> runs(a.threads.size());
    // the machine's capacity for each thread count (empty: not measured)
    std::vector<std::vector<double>> capacity(a.threads.size());
    const auto measured = [&](int t) {
      return t >= 2 && t <= cores && static_cast<double>(t) * static_cast<double>(n) <=
                                         static_cast<double>(kCapacityGrains);
    };
    const int64_t capacity_steps = std::max<int64_t>(100, steps / 4 / 100 * 100);
    for (int r = 0; r < a.repeats; ++r) {
      for (size_t k = 0; k < a.threads.size(); ++k) {
        auto sim = make_settled_hopper(n, a.threads[k], a.sets);
        runs[k].push_back(time_steps(*sim, steps));
      }
      for (size_t k = 0; k < a.threads.size(); ++k)
        if (measured(a.threads[k]))
          capacity[k].push_back(concurrent_capacity(n, a.threads[k], capacity_steps, a.sets));
    }
    for (size_t k = 0; k < a.threads.size(); ++k) {
      std::vector<double> ratio;
      for (int r = 0; r < a.repeats; ++r)
        ratio.push_back(runs[k][static_cast<size_t>(r)].particle_steps_per_s /
                        runs[0][static_cast<size_t>(r)].particle_steps_per_s);
      std::sort(ratio.begin(), ratio.end());
      std::vector<BenchResult> sorted = runs[k];
      std::sort(sorted.begin(), sorted.end(), [](const BenchResult& x, const BenchResult& y) {
        return x.particle_steps_per_s < y.particle_steps_per_s;
      });
      const BenchResult& med = sorted[sorted.size() / 2];
      char machine[32] = "-";
      if (a.threads[k] == 1) {
        std::snprintf(machine, sizeof machine, "%.2f", 1.0);
      } else if (!capacity[k].empty()) {
        std::sort(capacity[k].begin(), capacity[k].end());
        std::snprintf(machine, sizeof machine, "%.2f", capacity[k][capacity[k].size() / 2]);
      }
      std::printf("%10lld %8d %8lld %14.3g %8.3g..%-8.3g %10.0f %10.0f %9.2f %8s\n",
                  static_cast<long long>(n), a.threads[k], static_cast<long long>(steps),
                  med.particle_steps_per_s, sorted.front().particle_steps_per_s,
                  sorted.back().particle_steps_per_s, static_cast<double>(med.steps) / med.wall_s,
                  med.mean_grains, ratio[ratio.size() / 2], machine);
    }
    std::fflush(stdout);
  }
  return kExitOk;
}

CommandRegistrar reg(60, [](CLI::App& root) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* c = root.add_subcommand("bench", "Measure particle-steps per second of the standard scenarios");
  c->add_option("--threads", args->threads, "Thread counts to measure (default 1 2)");
  c->add_option("--particles", args->particles, "Hopper sizes to measure (default 1500 50000)");
  c->add_option("--steps", args->steps,
                "Steps timed per run (default: 30000 up to 5000 grains, 10000 above, as the "
                "LAMMPS peer in tests/bench/lammps)");
  c->add_option("--set", args->sets,
                "KEY=VALUE: change the fig1 preset before settling (as hopper run --set), "
                "e.g. run.skin_d0=0.4");
  c->add_option("--repeats", args->repeats,
                "Rounds: each thread count runs once a round; medians are reported (default 3)");
  c->callback([args] { selected_action() = [args] { return bench_command(*args); }; });
});

}  // namespace
}  // namespace hopper
