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
// --curve: steps timed per run by default, and steps before them untimed
constexpr int64_t kCurveSteps = 1000;
constexpr int kCurveWarmup = 100;

struct BenchArgs {
  std::vector<int> threads;
  std::vector<int64_t> particles;
  int64_t steps = 0;   // 0: default_window_steps
  std::vector<std::string> sets;
  int repeats = 3;
  bool curve = false;
  bool phases = false;
};

// --phases: where the timed runs' time went, every round of a size and
// thread count added up (Simulation::PhaseTimes)
struct PhaseSum {
  double wall_s = 0;
  int64_t steps = 0;
  Simulation::PhaseTimes t;
  void add(const BenchResult& r, const Simulation::PhaseTimes& p) {
    wall_s += r.wall_s;
    steps += r.steps;
    t += p;
  }
};

void print_phases_header() {
  std::printf("\nwhere the time went (--phases), every round added up: shares of the timed\n"
              "wall time in batches of steps on the team and alone (the force phase,\n"
              "kicks and drift), list builds, the step whose drift expired the list,\n"
              "the outflow after each batch, steps taken one at a time, and the rest;\n"
              "'team busy' is each team thread's work apart from its waits, against the\n"
              "team's batches (timed every eighth step; - where not timed)\n");
  std::printf("%10s %8s %7s %7s %7s %7s %7s %7s %7s %8s %9s %11s  %s\n", "particles", "threads",
              "team", "alone", "builds", "b.step", "outflow", "single", "rest", "builds",
              "us/build", "steps/build", "team busy");
}

void print_phases(int64_t n, int threads, const PhaseSum& s) {
  const Simulation::PhaseTimes& t = s.t;
  const double w = s.wall_s > 0 ? s.wall_s : 1.0;
  const double rest = s.wall_s - t.team_batches_s - t.alone_batches_s - t.builds_s -
                      t.build_step_s - t.outflow_s - t.single_s;
  std::string busy = "-";
  if (!t.busy_s.empty() && t.busy_timed > 0 && t.team_batches_s > 0) {
    busy.clear();
    const double scale = static_cast<double>(t.busy_steps) / static_cast<double>(t.busy_timed);
    for (size_t u = 0; u < t.busy_s.size(); ++u) {
      char b[32];
      std::snprintf(b, sizeof b, "%s%.1f%%", u == 0 ? "" : " ",
                    100.0 * t.busy_s[u] * scale / t.team_batches_s);
      busy += b;
    }
  }
  char per_build[32] = "-", steps_per_build[32] = "-";
  if (t.builds > 0) {
    std::snprintf(per_build, sizeof per_build, "%.1f", 1e6 * t.builds_s / static_cast<double>(t.builds));
    std::snprintf(steps_per_build, sizeof steps_per_build, "%.1f",
                  static_cast<double>(s.steps) / static_cast<double>(t.builds));
  }
  const auto pc = [w](double x) { return 100.0 * x / w; };
  std::printf("%10lld %8d %6.1f%% %6.1f%% %6.1f%% %6.1f%% %6.1f%% %6.1f%% %6.1f%% %8lld %9s %11s  %s\n",
              static_cast<long long>(n), threads, pc(t.team_batches_s), pc(t.alone_batches_s),
              pc(t.builds_s), pc(t.build_step_s), pc(t.outflow_s), pc(t.single_s), pc(rest),
              static_cast<long long>(t.builds), per_build, steps_per_build, busy.c_str());
}

// the median of `v` (not empty)
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// --curve: particle-steps per second against N on a fresh fill, the cost of
// a grain-step against the first size's, and the resident memory a grain
int curve_command(const BenchArgs& a) {
  const int64_t steps = a.steps > 0 ? a.steps : kCurveSteps;
  std::printf("hopper bench --curve: fig1 hopper freshly filled (loose grains falling into\n"
              "the wedge), open, steps only (no measurements), %lld steps timed after %d;\n"
              "the sizes take turns, a run each a round, median of %d runs; 'cost vs first'\n"
              "is the median over the rounds of the time a grain-step takes against the same\n"
              "round's first size (1.00 everywhere: cost linear in N); 'bytes/grain' is the\n"
              "process's resident memory grown from before the hopper is made to after its\n"
              "steps, and 'peak/grain' the most it grew to on the way (the fill and the\n"
              "list builds), over the grains (first round; - where the system does not tell)\n",
              static_cast<long long>(steps), kCurveWarmup, a.repeats);
  std::printf("%10s %8s %8s %14s %18s %14s %14s %12s %11s\n", "particles", "threads", "steps",
              "median p-st/s", "min..max", "ns/grain-step", "cost vs first", "bytes/grain",
              "peak/grain");
  for (int t : a.threads) {
    std::vector<std::vector<BenchResult>> runs(a.particles.size());
    std::vector<double> bytes(a.particles.size(), 0.0), peak(a.particles.size(), 0.0);
    std::vector<PhaseSum> phases(a.particles.size());
    for (int r = 0; r < a.repeats; ++r) {
      for (size_t k = 0; k < a.particles.size(); ++k) {
        const double n = static_cast<double>(a.particles[k]);
        reset_peak_resident();
        const double before = resident_bytes();
        auto sim = make_fresh_hopper(a.particles[k], t, a.sets);
        time_steps(*sim, kCurveWarmup);
        sim->set_phase_timing(a.phases);
        runs[k].push_back(time_steps(*sim, steps));
        phases[k].add(runs[k].back(), sim->phase_times());
        if (r == 0 && before > 0) {
          bytes[k] = (resident_bytes() - before) / n;
          const double top = peak_resident_bytes();
          peak[k] = top > 0 ? (top - before) / n : 0;
        }
      }
    }
    for (size_t k = 0; k < a.particles.size(); ++k) {
      std::vector<double> speed, cost;
      for (int r = 0; r < a.repeats; ++r) {
        speed.push_back(runs[k][static_cast<size_t>(r)].particle_steps_per_s);
        cost.push_back(runs[0][static_cast<size_t>(r)].particle_steps_per_s /
                       runs[k][static_cast<size_t>(r)].particle_steps_per_s);
      }
      const double med = median(speed);
      char mem[32] = "-", top[32] = "-";
      if (bytes[k] > 0) std::snprintf(mem, sizeof mem, "%.0f", bytes[k]);
      if (peak[k] > 0) std::snprintf(top, sizeof top, "%.0f", peak[k]);
      std::printf("%10lld %8d %8lld %14.3g %8.3g..%-8.3g %14.2f %14.2f %12s %11s\n",
                  static_cast<long long>(a.particles[k]), t, static_cast<long long>(steps), med,
                  *std::min_element(speed.begin(), speed.end()),
                  *std::max_element(speed.begin(), speed.end()), 1e9 / med, median(cost), mem, top);
    }
    if (a.phases) {
      print_phases_header();
      for (size_t k = 0; k < a.particles.size(); ++k) print_phases(a.particles[k], t, phases[k]);
      std::printf("\n");
    }
    std::fflush(stdout);
  }
  return kExitOk;
}

int bench_command(BenchArgs a) {
  if (a.threads.empty()) a.threads = a.curve ? std::vector<int>{1} : std::vector<int>{1, 2};
  if (a.particles.empty())
    a.particles = a.curve ? std::vector<int64_t>{1000, 10000, 100000, 1000000}
                          : std::vector<int64_t>{1500, 50000};
  for (int t : a.threads)
    if (t < 1 || t > 256) throw UsageError("--threads " + std::to_string(t) + ": allowed 1..256");
  for (int64_t n : a.particles)
    if (n < 10 || n > 5000000)
      throw UsageError("--particles " + std::to_string(n) + ": allowed 10..5000000");
  if (a.steps < 0 || a.steps > 100000000 || a.steps % 100 != 0)
    throw UsageError("--steps " + std::to_string(a.steps) +
                     ": allowed a multiple of 100 in 100..100000000 (0: the default windows)");
  if (a.repeats < 1 || a.repeats > 100) throw UsageError("--repeats: allowed 1..100");
  // bad overrides, and sizes the machine cannot hold, are refused before any work
  for (int64_t n : a.particles) bench_params(n, a.sets);
  if (a.curve) return curve_command(a);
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
    std::vector<PhaseSum> phases(a.threads.size());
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
        sim->set_phase_timing(a.phases);
        runs[k].push_back(time_steps(*sim, steps));
        phases[k].add(runs[k].back(), sim->phase_times());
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
      std::vector<BenchResult> sorted = runs[k];
      std::sort(sorted.begin(), sorted.end(), [](const BenchResult& x, const BenchResult& y) {
        return x.particle_steps_per_s < y.particle_steps_per_s;
      });
      const BenchResult& med = sorted[sorted.size() / 2];
      char machine[32] = "-";
      if (a.threads[k] == 1) {
        std::snprintf(machine, sizeof machine, "%.2f", 1.0);
      } else if (!capacity[k].empty()) {
        std::snprintf(machine, sizeof machine, "%.2f", median(capacity[k]));
      }
      std::printf("%10lld %8d %8lld %14.3g %8.3g..%-8.3g %10.0f %10.0f %9.2f %8s\n",
                  static_cast<long long>(n), a.threads[k], static_cast<long long>(steps),
                  med.particle_steps_per_s, sorted.front().particle_steps_per_s,
                  sorted.back().particle_steps_per_s, static_cast<double>(med.steps) / med.wall_s,
                  med.mean_grains, median(ratio), machine);
    }
    if (a.phases) {
      print_phases_header();
      for (size_t k = 0; k < a.threads.size(); ++k) print_phases(n, a.threads[k], phases[k]);
      std::printf("\n");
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
  c->add_flag("--curve", args->curve,
              "The size curve instead: a fresh fill at each --particles (default 1000 10000 "
              "100000 1000000), --threads (default 1), steps only (default 1000 steps a run); "
              "particle-steps/s, the cost of a grain-step against the first size, and "
              "resident memory a grain");
  c->add_flag("--phases", args->phases,
              "Also print where the time went: batches of steps on the team and alone, list "
              "builds, the step after a build, the outflow, single steps, and each team "
              "thread's work against the team's batches (docs/performance.md)");
  c->callback([args] { selected_action() = [args] { return bench_command(*args); }; });
});

}  // namespace
}  // namespace hopper
