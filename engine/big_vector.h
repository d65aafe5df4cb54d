// BigVector: a std::vector for the engine's per-grain and per-entry arrays.
//
// An array of 2 MiB or more is placed on 2 MiB boundaries and marked for
// transparent huge pages (madvise MADV_HUGEPAGE, which a kernel set to
// "madvise" honours) before its pages are first touched: a large hopper's
// step streams a dozen such arrays and looks up its neighbours' entries in
// them, and with 4 KiB pages it spends part of that on page-table walks.
// Smaller arrays start on a cache line (64 bytes): a thread of the team
// owns whole blocks of 256 grains, so that with the array on a line no
// line holds two threads' grains, which both would write every step.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

namespace hopper {

template <class T>
struct BigAllocator {
  using value_type = T;
  static constexpr size_t kHuge = size_t{2} << 20;   // bytes, one huge page
  static constexpr size_t kLine = 64;                 // bytes, a cache line

  BigAllocator() = default;
  template <class U>
  BigAllocator(const BigAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    if (n > (static_cast<size_t>(PTRDIFF_MAX) - kHuge) / sizeof(T))
      throw std::bad_array_new_length();
    const size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return static_cast<T*>(::operator new(bytes, std::align_val_t{kLine}));
    const size_t whole = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = std::aligned_alloc(kHuge, whole);
    if (p == nullptr) throw std::bad_alloc();
    ::madvise(p, whole, MADV_HUGEPAGE);   // a hint: without it, ordinary pages
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) noexcept {
    if (n * sizeof(T) < kHuge) ::operator delete(p, std::align_val_t{kLine});
    else std::free(p);
  }
  template <class U>
  bool operator==(const BigAllocator<U>&) const noexcept { return true; }
};

template <class T>
using BigVector = std::vector<T, BigAllocator<T>>;

}  // namespace hopper
