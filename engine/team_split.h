// The team's split of the grains: contiguous ranges of whole units, one a
// thread, moved by the threads' measured times so that a thread on a slower
// core (a virtual machine's vCPUs are not always alike) takes fewer units.
// The units are blocks of grains for step()'s team, runs of 8 grains for a
// team's batch (Simulation::batch_cross_cuts); "blocks" below. Results do
// not depend on the split: every sum of the step is over fixed blocks in a
// fixed order whichever thread computes it.
#pragma once

#include <cstddef>
#include <vector>

namespace hopper {

// Even cuts: T + 1 block indices, 0 first and `blocks` last, thread t
// taking blocks [cuts[t], cuts[t + 1]).
std::vector<size_t> even_cuts(size_t blocks, int threads);

// The cuts for `blocks` blocks kept in proportion to `cuts`, made for
// `cuts.back()` blocks (the grains' count changed).
std::vector<size_t> rescale_cuts(const std::vector<size_t>& cuts, size_t blocks);

// New cuts from the threads' busy times over the same steps (s, any unit),
// each thread's time a block taken as its blocks' mean: half-way from
// `cuts` to the split that would give every thread the same time, rounded
// to whole blocks; `cuts` itself unless that split's longest time, so
// predicted, is shorter than the longest now by more than `gain` (a
// fraction), or where a thread has no blocks or no time measured. Every
// thread keeps a block at least (`cuts` where there are fewer blocks than
// threads).
std::vector<size_t> balance_cuts(const std::vector<size_t>& cuts, const std::vector<double>& busy,
                                 double gain = 0.02);

}  // namespace hopper
