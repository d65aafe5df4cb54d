#pragma once
// The standard speed scenarios, shared by `hopper bench` and the Google
// Benchmarks in tests/bench: a hopper of the fig1 preset at a given size,
// filled and settled behind a closed gate (with strong damping, to settle
// quickly), then set back to the preset's contact law and opened, so that
// what is timed is a dense, discharging hopper as in the paper's Fig. 1.
// Every timed run starts from the same settled state (a checkpoint kept in
// memory), so repeats and thread counts time the same steps.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/simulation.h"

namespace hopper {

// The settled, opened hopper of `particles` grains, on `threads` threads.
// The first call for a size settles it (takes a while for large N: about
// 0.3 s of simulated time); later calls restore the kept state.
// `sets` are KEY=VALUE overrides of the fig1 preset (as `hopper run --set`),
// applied before the settling: each set of overrides is settled once.
std::unique_ptr<Simulation> make_settled_hopper(int64_t particles, int threads,
                                                const std::vector<std::string>& sets = {});

// A freshly filled fig1 hopper of `particles` grains, open (the grains
// falling into the wedge and packing), on `threads` threads: the size
// curve's scenario (`hopper bench --curve`), which needs no settling and so
// reaches sizes where settling would take hours. `sets` as above.
std::unique_ptr<Simulation> make_fresh_hopper(int64_t particles, int threads,
                                              const std::vector<std::string>& sets = {});

// The fig1 preset at `particles` grains with `sets` applied and checked:
// what both scenarios start from (throws ParamError on a bad override or a
// size this machine cannot hold).
Params bench_params(int64_t particles, const std::vector<std::string>& sets);

// This process's resident memory now, bytes (0 where the system does not
// tell), after handing the allocator's free memory back to the system, so
// that a difference of two readings is what was allocated and touched in
// between.
double resident_bytes();

// The most resident memory this process has had since the last call of
// reset_peak_resident(), bytes (0 where the system does not tell, or cannot
// reset the peak: /proc/self/clear_refs).
void reset_peak_resident();
double peak_resident_bytes();

// Steps timed per run by default: the windows the LAMMPS peer is timed over
// (tests/bench/lammps): 30,000 steps up to 5,000 grains, 10,000 above.
int64_t default_window_steps(int64_t particles);

// Steps `sim` `steps` times (Simulation::run_batch, so that a team runs
// its steps in as few wakes as it may) and returns the grain-steps: the
// grains in the hopper at the start of each step, added up.
double run_counting(Simulation& sim, int64_t steps);

struct BenchResult {
  int64_t steps = 0;
  double wall_s = 0;
  double particle_steps_per_s = 0;   // grains in the hopper × steps / wall time
  double mean_grains = 0;
};

// Steps `sim` `steps` times (whole batches of 100, run_counting) and times it.
BenchResult time_steps(Simulation& sim, int64_t steps);

// What this machine gives `copies` threads at the moment, for this code:
// `copies` one-thread copies of the settled hopper stepped at once, each on
// a thread of its own and each its own hopper, until the first has done
// `steps` steps (whole batches of 100), against one copy alone for as many
// steps just before: the copies' particle-steps per second added up, over
// the one alone's. A team of that many threads on one hopper shares the
// same cores, caches and memory and cannot gain more over one thread; on a
// machine whose cores are shared with other work (a virtual machine's
// vCPUs on one physical core, busy neighbours), it is well below `copies`.
// 1 for copies = 1.
double concurrent_capacity(int64_t particles, int copies, int64_t steps,
                           const std::vector<std::string>& sets = {});

}  // namespace hopper
