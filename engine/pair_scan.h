// The force phase's scan of listed pairs for the touching ones.
//
// Most listed pairs do not touch. scan_touching() tests n consecutive
// entries k0, k0+1, ... of the pair list as the contact law tests "apart"
// (!(dx² + dy² >= R²), dx = x_j − x_i, dy = y_j − y_i, the same IEEE
// operations in the same order), appends the touching entries' indices to
// `sel` and their springs to `sel_ds` in entry order, and clears the springs
// of all n entries (an entry apart gets the law's result at once: no force,
// spring reset; the touching ones get theirs back from the law). On a
// processor with AVX-512, in a list of up to kScanVectorMaxGrains grains,
// the entries are tested eight at a time; elsewhere 64 are tested into the
// bits of a word before the touching ones are taken from its set bits (a
// loop that stores each entry as it tests it, at a place that waits on the
// tests before, ran at less than half the speed on an AVX2 processor,
// docs/performance.md). The result is the same bits on every path.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hopper {

// The vector path pays while the grains' arrays and the list stay in the
// caches; past some 100,000 grains, where they come from memory, the scalar
// loop was faster on the machine measured (docs/performance.md), and
// scan_touching() takes the words of 64 for lists of more grains than this.
constexpr size_t kScanVectorMaxGrains = 100000;

// Returns how many entries touch; `grains` is the number of grains of the
// list the entries belong to. `sel` and `sel_ds` have room for n (the
// vector path writes whole groups of eight, past the last entry it keeps
// but never past n).
size_t scan_touching(size_t grains, size_t k0, size_t n, const uint32_t* owner, const uint32_t* col,
                     const double* x, const double* y, const double* R, double* ds, uint32_t* sel,
                     double* sel_ds);

// the same, one entry at a time, each stored as it is tested (the
// reference the tests compare with)
size_t scan_touching_scalar(size_t k0, size_t n, const uint32_t* owner, const uint32_t* col,
                            const double* x, const double* y, const double* R, double* ds,
                            uint32_t* sel, double* sel_ds);

// whether scan_touching() takes the AVX-512 path on this processor (for
// lists of up to kScanVectorMaxGrains grains)
bool scan_touching_vectorised();

}  // namespace hopper
