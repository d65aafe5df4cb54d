// BigVector: the engine's large arrays on 2 MiB boundaries, marked for
// transparent huge pages; small ones on a cache line; either holds what a
// std::vector holds.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/big_vector.h"

namespace hopper {
namespace {

constexpr uintptr_t kHuge = BigAllocator<double>::kHuge;

// the VmFlags of the mapping of this process that holds address a ("" if none)
std::string vm_flags_at(const void* a) {
  std::ifstream in("/proc/self/smaps");
  const uintptr_t at = reinterpret_cast<uintptr_t>(a);
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    uintptr_t lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2 && line.find('-') < 17) {
      inside = lo <= at && at < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line;
    }
  }
  return "";
}

TEST(BigVector, LargeArraysStartOnAHugePageAndAreMarkedForHugePages) {
  BigVector<double> v(3 * kHuge / sizeof(double) + 5, 1.5);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(v.data()) % kHuge, 0u);
  for (size_t i = 0; i < v.size(); i += 4099) EXPECT_EQ(v[i], 1.5);
  if (std::filesystem::exists("/sys/kernel/mm/transparent_hugepage/enabled")) {
    const std::string flags = vm_flags_at(v.data());
    ASSERT_FALSE(flags.empty());
    EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
  }
}

// small arrays start on a cache line, whatever the allocations before them,
// so that the team's blocks of grains (256 of them, 2 KiB of doubles) share
// no line
TEST(BigVector, SmallArraysStartOnACacheLine) {
  std::vector<BigVector<double>> d;
  std::vector<BigVector<float>> f;
  std::vector<BigVector<uint32_t>> u;
  for (size_t n : {1u, 3u, 17u, 255u, 1500u, 4099u, 100000u}) {
    d.emplace_back(n, 2.5);
    f.emplace_back(n);
    u.emplace_back(n);
    for (const void* p : {static_cast<const void*>(d.back().data()),
                          static_cast<const void*>(f.back().data()),
                          static_cast<const void*>(u.back().data())})
      EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % 64, 0u) << n;
    EXPECT_EQ(d.back()[n - 1], 2.5);
  }
  static_assert(BigAllocator<double>::kLine == 64);
}

TEST(BigVector, HoldsWhatAVectorHoldsThroughGrowthCopiesAndSwaps) {
  BigVector<uint32_t> a;
  for (uint32_t i = 0; i < 1'000'000; ++i) a.push_back(i * 7u);   // grows across the threshold
  EXPECT_EQ(reinterpret_cast<uintptr_t>(a.data()) % kHuge, 0u);
  BigVector<uint32_t> b = a;
  BigVector<uint32_t> small(10, 3u);
  b.swap(small);
  ASSERT_EQ(small.size(), 1'000'000u);
  ASSERT_EQ(b.size(), 10u);
  for (uint32_t i = 0; i < 1'000'000; i += 997) EXPECT_EQ(small[i], i * 7u);
  EXPECT_EQ(b[9], 3u);
  small.resize(4);   // shrinking keeps the storage it has
  small.shrink_to_fit();
  EXPECT_EQ(small[3], 21u);
  BigVector<uint32_t> moved = std::move(a);
  EXPECT_EQ(moved[999'999], 999'999u * 7u);
}

}  // namespace
}  // namespace hopper
