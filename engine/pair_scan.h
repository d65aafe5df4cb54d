// The force phase's scan of listed pairs for the touching ones.
//
// Most listed pairs do not touch. scan_touching() tests n consecutive
// entries k0, k0+1, ... of the pair list as the contact law tests "apart"
// (!(dx² + dy² >= R²), dx = x_j − x_i, dy = y_j − y_i, the same IEEE
// operations in the same order), appends the touching entries' indices to
// `sel` and their springs to `sel_ds` in entry order, and leaves every entry
// apart with its spring cleared (an entry apart gets the law's result at
// once: no force, spring reset; the touching ones get theirs back from the
// law). `held` marks, a bit an entry (entry k: bit k % 64 of word k / 64),
// the springs that may be other than +0: a clear bit promises a spring of
// +0 (the entry was apart at its last scan). The three paths clear only
// the springs of the entries apart whose bit is set, then set the n bits
// to the entries that touch: so the springs of the many entries that stay
// apart are not written, step after step, and on the paths of 64 a word
// not even read (the AVX-512 path loads eight at a time and keeps those
// of the touching ones); a new list marks all its entries
// (NeighborList::held). The reference loop clears all n springs and sets
// all n bits. A word that holds
// entries beyond those the scanning thread alone scans (HeldBits) is
// changed atomically: on a team, the words at the cuts between the
// threads' entries. Three
// paths (ScanPath), the result the same bits on every one: on a processor
// with AVX-512, in a list of up to kScanVectorMaxGrains grains, the entries
// are tested eight at a time, the partners gathered, the touching ones
// taken from each eight's mask; elsewhere 64 entries are tested into the
// bits of a word before the touching ones are taken from its set bits,
// with AVX2 four at a time (the grains' coordinates
// loaded one by one into the vectors: AVX2's gathers were slower there),
// else one at a time (a loop that stores each entry as it tests it, at a
// place that waits on the tests before, ran at less than half the speed on
// an AVX2 processor, docs/performance.md).
#pragma once

#include <cstddef>
#include <cstdint>

namespace hopper {

// The vector path pays while the grains' arrays and the list stay in the
// caches; past some 100,000 grains, where they come from memory, the scalar
// loop was faster on the machines measured (docs/performance.md), and
// scan_touching() takes the words of 64 for lists of more grains than this.
constexpr size_t kScanVectorMaxGrains = 100000;

// the held bits of the list's entries (entry k: bit k % 64 of word k / 64,
// NeighborList::held), and the entries [own_first, own_last) that the
// scanning thread alone scans in this force phase: a word with entries
// beyond them may be another thread's too, and is changed atomically
struct HeldBits {
  uint64_t* words;
  size_t own_first = 0, own_last = SIZE_MAX;
};

// Returns how many entries touch; `grains` is the number of grains of the
// list the entries belong to. `sel` and `sel_ds` have room for n (the
// vector path writes whole groups of eight, past the last entry it keeps
// but never past n).
size_t scan_touching(size_t grains, size_t k0, size_t n, const uint32_t* owner, const uint32_t* col,
                     const double* x, const double* y, const double* R, double* ds,
                     const HeldBits& held, uint32_t* sel, double* sel_ds);

// the same, one entry at a time, each stored as it is tested, every
// scanned spring cleared and every bit set (the reference the tests
// compare with)
size_t scan_touching_scalar(size_t k0, size_t n, const uint32_t* owner, const uint32_t* col,
                            const double* x, const double* y, const double* R, double* ds,
                            const HeldBits& held, uint32_t* sel, double* sel_ds);

enum class ScanPath {
  kWords,    // 64 entries into a word, one at a time
  kAvx2,     // 64 entries into a word, four at a time
  kAvx512,   // eight at a time, partners gathered
};

// the path scan_touching() takes on this processor for a list of `grains`
// grains, and whether this processor (and build) can take `path` at all
ScanPath scan_touching_path(size_t grains);
bool scan_path_supported(ScanPath path);
const char* scan_path_name(ScanPath path);

// scan_touching() on a given path (supported: scan_path_supported), for the
// tests of each path and the benchmarks; refused with std::invalid_argument
// otherwise
size_t scan_touching_on(ScanPath path, size_t k0, size_t n, const uint32_t* owner,
                        const uint32_t* col, const double* x, const double* y, const double* R,
                        double* ds, const HeldBits& held, uint32_t* sel, double* sel_ds);

}  // namespace hopper
