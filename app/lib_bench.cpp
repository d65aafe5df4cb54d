#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "app/bench.h"
#include "app/preset_io.h"
#include "engine/checkpoint.h"
#include "engine/memory_estimate.h"

namespace hopper {
namespace {

std::string settle(int64_t particles, const std::vector<std::string>& sets) {
  Params p = bench_params(particles, sets);
  // the settling is not timed: as many threads as the machine has (the
  // state reached does not depend on it)
  p.run.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  p.hopper.gate_closed = true;
  // a lower loose fill and strong normal damping settle the pile quickly;
  // the preset's damping is restored before the timed part
  p.particles.fill_factor = 2.0;
  const double gamma = p.contact.gamma_hz;
  p.contact.gamma_hz = 5000;
  Simulation sim(p);
  // settle: until the rms speed is below 1 cm/s, or 1 s of simulated time
  const int64_t max_steps = static_cast<int64_t>(1.0 / p.run.dt_s);
  for (int64_t s = 0; s < max_steps; s += 1000) {
    sim.run(1000);
    double ke = sim.kinetic_energy_erg(), m = 0;
    for (double mi : sim.grains().m) m += mi;
    if (sim.time_s() > 0.05 && std::sqrt(2 * ke / m) < 1.0) break;
  }
  sim.set("contact.gamma_hz", gamma);
  sim.set_gate(false);
  return checkpoint_bytes(sim, "bench: settled fig1 hopper");
}

}  // namespace

Params bench_params(int64_t particles, const std::vector<std::string>& sets) {
  Params p = load_preset("fig1");
  p.particles.count = particles;
  for (const auto& s : sets) apply_override(p, s);
  validate(p);
  check_memory_fits(p, 0);
  return p;
}

std::unique_ptr<Simulation> make_fresh_hopper(int64_t particles, int threads,
                                              const std::vector<std::string>& sets) {
  Params p = bench_params(particles, sets);
  p.run.threads = threads;
  return std::make_unique<Simulation>(p);
}

namespace {

// a "Name:   123 kB" line of /proc/self/status, bytes (0: not there)
double status_bytes(const char* name) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0;
  const size_t len = std::strlen(name);
  char line[256];
  double out = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, name, len) == 0 && line[len] == ':') {
      out = std::strtod(line + len + 1, nullptr) * 1024.0;   // the kernel writes kB
      break;
    }
  }
  std::fclose(f);
  return out;
}

bool peak_reset = false;   // whether the last reset_peak_resident() took

}  // namespace

double resident_bytes() {
  ::malloc_trim(0);
  return status_bytes("VmRSS");
}

void reset_peak_resident() {
  ::malloc_trim(0);
  // "5" resets the peak resident size (Linux 4.0 and later)
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  peak_reset = f != nullptr && std::fputs("5", f) >= 0;
  if (f != nullptr && std::fclose(f) != 0) peak_reset = false;
}

double peak_resident_bytes() { return peak_reset ? status_bytes("VmHWM") : 0; }

std::unique_ptr<Simulation> make_settled_hopper(int64_t particles, int threads,
                                                const std::vector<std::string>& sets) {
  static std::mutex mu;
  static std::map<std::pair<int64_t, std::vector<std::string>>, std::string> kept;
  std::string* bytes;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto& b = kept[{particles, sets}];
    if (b.empty()) b = settle(particles, sets);
    bytes = &b;
  }
  return restore_checkpoint(*bytes, "the settled bench hopper", threads).sim;
}

double run_counting(Simulation& sim, int64_t steps) {
  double grains = 0;
  // (the grains in the hopper are the same at the start of each step of
  // one run_batch)
  for (int64_t k = 0; k < steps;) {
    const auto in = static_cast<double>(sim.in_hopper());
    const int64_t done = sim.run_batch(steps - k);
    grains += in * static_cast<double>(done);
    k += done;
  }
  return grains;
}

int64_t default_window_steps(int64_t particles) { return particles <= 5000 ? 30000 : 10000; }

namespace {

// Steps `sim` in batches of 100 until it has done `steps` steps or, with a
// stop flag, until the flag is set (and sets it when its own steps are done).
BenchResult time_until(Simulation& sim, int64_t steps, std::atomic<bool>* stop) {
  BenchResult r;
  double grains = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (stop != nullptr ? !stop->load(std::memory_order_relaxed) : r.steps < steps) {
    grains += run_counting(sim, 100);
    r.steps += 100;
    if (stop != nullptr && r.steps >= steps) stop->store(true, std::memory_order_relaxed);
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.particle_steps_per_s = grains / r.wall_s;
  r.mean_grains = grains / static_cast<double>(r.steps);
  return r;
}

}  // namespace

BenchResult time_steps(Simulation& sim, int64_t steps) { return time_until(sim, steps, nullptr); }

double concurrent_capacity(int64_t particles, int copies, int64_t steps,
                           const std::vector<std::string>& sets) {
  if (copies <= 1) return 1.0;
  const double alone = time_steps(*make_settled_hopper(particles, 1, sets), steps).particle_steps_per_s;
  std::vector<std::unique_ptr<Simulation>> sims;
  for (int c = 0; c < copies; ++c) sims.push_back(make_settled_hopper(particles, 1, sets));
  // every copy starts once all have started, and all stop when the first
  // has done its steps, so that each copy's rate is timed while all run
  std::atomic<int> started{0};
  std::atomic<bool> stop{false};
  std::vector<double> rate(static_cast<size_t>(copies), 0.0);
  std::vector<std::thread> team;
  for (int c = 0; c < copies; ++c)
    team.emplace_back([&, c] {
      started.fetch_add(1);
      while (started.load() < copies) std::this_thread::yield();
      rate[static_cast<size_t>(c)] =
          time_until(*sims[static_cast<size_t>(c)], steps, &stop).particle_steps_per_s;
    });
  for (auto& t : team) t.join();
  double sum = 0;
  for (double r : rate) sum += r;
  return sum / alone;
}

}  // namespace hopper
