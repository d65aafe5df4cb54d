// The force phase's scan for touching pairs (pair_scan.h): on every path
// this processor can take, and on the one it does take, the same touching
// entries, springs, cleared springs and held bits as the law's own test of
// "apart", entry by entry.
#include <gtest/gtest.h>

#include <barrier>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "engine/pair_scan.h"

namespace hopper {
namespace {

struct Entries {
  std::vector<double> x, y;          // cm, per grain
  std::vector<uint32_t> owner, col;  // per entry, owner ascending
  std::vector<double> R, ds;         // cm, per entry
  std::vector<uint64_t> held;        // a bit an entry: clear only where ds is +0
};

bool bit(const std::vector<uint64_t>& held, size_t k) { return (held[k / 64] >> (k % 64)) & 1u; }
void set_bit(std::vector<uint64_t>& held, size_t k, bool on) {
  held.resize(std::max(held.size(), k / 64 + 1), 0);
  if (on) held[k / 64] |= uint64_t{1} << (k % 64);
  else held[k / 64] &= ~(uint64_t{1} << (k % 64));
}

// n grains on a jittered line with rows of 0..max_row partners each, some
// near (the next few grains), some far (up to `reach` grains on); about one
// pair in 16 with its sum of radii set to its distance (the test then
// decides by the rounding of r² against dx² + dy²), one with a NaN sum
Entries make_entries(std::mt19937_64& rng, size_t n, int max_row, uint32_t reach) {
  Entries E;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (size_t i = 0; i < n; ++i) {
    E.x.push_back(0.1 * static_cast<double>(i % 40) + 0.02 * u(rng));
    E.y.push_back(0.1 * static_cast<double>(i / 40) + 0.02 * u(rng));
  }
  std::uniform_int_distribution<int> row_len(0, max_row);
  for (uint32_t i = 0; i + 1 < n; ++i) {
    const int m = row_len(rng);
    for (int q = 0; q < m; ++q) {
      const uint32_t span = std::min<uint32_t>(reach, static_cast<uint32_t>(n - 1 - i));
      const uint32_t j = i + 1 + static_cast<uint32_t>(rng() % span);
      const double dx = E.x[j] - E.x[i], dy = E.y[j] - E.y[i];
      const double r = std::sqrt(dx * dx + dy * dy);
      double R = r * (0.7 + 0.6 * u(rng));  // about half touch
      if (rng() % 16 == 0) R = r;           // at the edge of contact
      E.owner.push_back(i);
      E.col.push_back(j);
      E.R.push_back(R);
      // a spring (its bit set), or +0 with its bit set or clear
      const uint64_t kind = rng() % 3;
      E.ds.push_back(kind == 0 ? u(rng) - 0.5 : 0.0);
      set_bit(E.held, E.ds.size() - 1, kind != 2);
    }
  }
  if (E.owner.size() > 3) E.R[3] = std::numeric_limits<double>::quiet_NaN();
  return E;
}

// the law's test of each entry, one at a time
std::vector<uint32_t> touching_by_definition(const Entries& E, size_t k0, size_t n) {
  std::vector<uint32_t> t;
  for (size_t k = k0; k < k0 + n; ++k) {
    const double dx = E.x[E.col[k]] - E.x[E.owner[k]], dy = E.y[E.col[k]] - E.y[E.owner[k]];
    if (!(dx * dx + dy * dy >= E.R[k] * E.R[k])) t.push_back(static_cast<uint32_t>(k));
  }
  return t;
}

// How a test scans: the reference loop, scan_touching (the path the
// processor takes), or one path by name
struct Scan {
  enum Kind { kScalar, kChosen, kPath } kind;
  ScanPath path = ScanPath::kWords;
};

// the scans to check: the reference, the chosen path, every supported path
std::vector<Scan> all_scans() {
  std::vector<Scan> v = {{Scan::kScalar}, {Scan::kChosen}};
  for (ScanPath p : {ScanPath::kWords, ScanPath::kAvx2, ScanPath::kAvx512})
    if (scan_path_supported(p)) v.push_back({Scan::kPath, p});
  return v;
}

// the reference loop sets every bit it scans; the paths, those of the
// entries that touch
bool marks_all(Scan how) { return how.kind == Scan::kScalar; }

void expect_scan_matches(const Entries& E, size_t k0, size_t n, Scan how, size_t grains = 0,
                         bool shared = false) {
  if (grains == 0) grains = E.x.size();
  std::vector<double> ds = E.ds;
  std::vector<uint64_t> held = E.held;
  // (shared: the scan's own entries are k0 .. k0 + n - 1 alone, and the
  // words at its ends changed atomically)
  const HeldBits heldbits =
      shared ? HeldBits{held.data(), k0, k0 + n} : HeldBits{held.data()};
  std::vector<uint32_t> sel(n + 8, 0xDEADBEEF);
  std::vector<double> sel_ds(n + 8, -99.0);
  const size_t t =
      how.kind == Scan::kScalar
          ? scan_touching_scalar(k0, n, E.owner.data(), E.col.data(), E.x.data(), E.y.data(),
                                 E.R.data(), ds.data(), heldbits, sel.data(),
                                 sel_ds.data())
      : how.kind == Scan::kChosen
          ? scan_touching(grains, k0, n, E.owner.data(), E.col.data(), E.x.data(), E.y.data(),
                          E.R.data(), ds.data(), heldbits, sel.data(), sel_ds.data())
          : scan_touching_on(how.path, k0, n, E.owner.data(), E.col.data(), E.x.data(),
                             E.y.data(), E.R.data(), ds.data(), heldbits, sel.data(),
                             sel_ds.data());
  SCOPED_TRACE(how.kind == Scan::kScalar   ? "the reference loop"
               : how.kind == Scan::kChosen ? "scan_touching"
                                           : scan_path_name(how.path));
  const std::vector<uint32_t> want = touching_by_definition(E, k0, n);
  ASSERT_EQ(t, want.size()) << "entries " << k0 << ".." << k0 + n;
  for (size_t q = 0; q < t; ++q) {
    EXPECT_EQ(sel[q], want[q]) << "touching entry " << q;
    EXPECT_EQ(sel_ds[q], E.ds[want[q]]) << "spring of entry " << want[q];
  }
  // scanned: the entries apart hold +0, their bits clear (the reference
  // loop's: set); those touching keep their springs or hold +0 (the
  // law writes them next), their bits set; outside the scan nothing changes
  std::vector<bool> touches(ds.size(), false);
  for (uint32_t k : want) touches[k] = true;
  const bool all = marks_all(how);
  for (size_t k = 0; k < ds.size(); ++k) {
    if (k >= k0 && k < k0 + n && !touches[k]) {
      EXPECT_EQ(ds[k], 0.0) << "spring of scanned entry " << k << " apart not cleared";
      EXPECT_FALSE(std::signbit(ds[k])) << "spring of entry " << k << " cleared to -0";
      EXPECT_EQ(bit(held, k), all) << "bit of entry " << k << " apart";
    } else if (k >= k0 && k < k0 + n) {
      EXPECT_TRUE(ds[k] == E.ds[k] || (ds[k] == 0.0 && !std::signbit(ds[k])))
          << "spring of touching entry " << k;
      EXPECT_TRUE(bit(held, k)) << "bit of touching entry " << k;
    } else {
      EXPECT_EQ(ds[k], E.ds[k]) << "spring of entry " << k << " outside the scan changed";
      EXPECT_EQ(bit(held, k), bit(E.held, k)) << "bit of entry " << k << " outside the scan";
    }
  }
}

TEST(PairScan, FindsTheTouchingPairsAsTheLawTestsThem) {
  std::mt19937_64 rng(12345);
  // short rows and near partners (runs of row grains, the common case),
  // long rows, and partners far away
  const struct {
    int max_row;
    uint32_t reach;
  } shapes[] = {{4, 3}, {4, 60}, {12, 200}, {1, 2}};
  for (const auto& sh : shapes) {
    const Entries E = make_entries(rng, 900, sh.max_row, sh.reach);
    ASSERT_GT(E.owner.size(), 300u);
    for (const Scan how : all_scans()) {
      // chunks of every length mod 8 (0 to 17, and a force phase's 256),
      // about the words of 64 entries (63 to 65, 129), from every offset
      // mod 8
      for (size_t k0 = 0; k0 < 8; ++k0) {
        for (size_t n = 0; n <= 17; ++n)
          if (k0 + n <= E.owner.size()) expect_scan_matches(E, k0, n, how);
        for (size_t n : {63, 64, 65, 129, 256}) expect_scan_matches(E, k0, n, how);
      }
      // from within a word to within another, the ends' words changed
      // atomically
      for (size_t k0 : {5, 63, 64, 100})
        for (size_t n : {1, 58, 59, 60, 200}) expect_scan_matches(E, k0, n, how, 0, true);
      expect_scan_matches(E, 0, E.owner.size(), how);
    }
    expect_scan_matches(E, 0, E.owner.size(), {Scan::kChosen}, kScanVectorMaxGrains + 1);
  }
  RecordProperty("path", scan_path_name(scan_touching_path(900)));
}

TEST(PairScan, TheWordsLeaveASpringTheirBitSaysIsZero) {
  // the paths never write the spring of an entry apart whose bit is
  // clear (it is +0 by that bit's promise; here, against it, 7, to see it
  // untouched), and clear those whose bit is set
  std::mt19937_64 rng(99);
  Entries E = make_entries(rng, 400, 4, 3);
  const std::vector<uint32_t> touching = touching_by_definition(E, 0, E.owner.size());
  std::vector<bool> touches(E.owner.size(), false);
  for (uint32_t k : touching) touches[k] = true;
  size_t kept = 0, cleared = 0;
  for (ScanPath p : {ScanPath::kWords, ScanPath::kAvx2, ScanPath::kAvx512}) {
    if (!scan_path_supported(p)) continue;
    SCOPED_TRACE(scan_path_name(p));
    std::vector<double> ds(E.owner.size());
    std::vector<uint64_t> held;
    for (size_t k = 0; k < ds.size(); ++k) {
      set_bit(held, k, k % 3 != 0);
      ds[k] = k % 3 == 0 ? 7.0 : 3.0;
    }
    std::vector<uint32_t> sel(E.owner.size() + 8);
    std::vector<double> sel_ds(E.owner.size() + 8);
    scan_touching_on(p, 0, E.owner.size(), E.owner.data(), E.col.data(), E.x.data(), E.y.data(),
                     E.R.data(), ds.data(), {held.data()}, sel.data(), sel_ds.data());
    for (size_t k = 0; k < ds.size(); ++k) {
      if (touches[k]) continue;
      if (k % 3 == 0) {
        EXPECT_EQ(ds[k], 7.0) << "entry " << k;
        ++kept;
      } else {
        EXPECT_EQ(ds[k], 0.0) << "entry " << k;
        ++cleared;
      }
    }
  }
  EXPECT_GT(kept, 50u);
  EXPECT_GT(cleared, 100u);
}

TEST(PairScan, PathsAsTheProcessorAllows) {
  // the path of 64 a word runs anywhere; the path taken is one this
  // processor supports, the AVX-512 one only up to kScanVectorMaxGrains
  EXPECT_TRUE(scan_path_supported(ScanPath::kWords));
  EXPECT_TRUE(scan_path_supported(scan_touching_path(1500)));
  EXPECT_NE(scan_touching_path(kScanVectorMaxGrains + 1), ScanPath::kAvx512);
  if (scan_path_supported(ScanPath::kAvx512)) {
    EXPECT_EQ(scan_touching_path(1500), ScanPath::kAvx512);
  } else if (scan_path_supported(ScanPath::kAvx2)) {
    EXPECT_EQ(scan_touching_path(1500), ScanPath::kAvx2);
  }
  // a path the processor lacks is refused, not run
  for (ScanPath p : {ScanPath::kAvx2, ScanPath::kAvx512}) {
    if (!scan_path_supported(p)) {
      std::vector<uint32_t> owner = {0}, col = {1}, sel(1);
      std::vector<double> x = {0, 1}, y = {0, 0}, R = {2}, ds = {0}, sel_ds(1);
      std::vector<uint64_t> held = {1};
      EXPECT_THROW(scan_touching_on(p, 0, 1, owner.data(), col.data(), x.data(), y.data(),
                                    R.data(), ds.data(), {held.data()}, sel.data(),
                                    sel_ds.data()),
                   std::invalid_argument);
    }
  }
}

TEST(PairScan, RowsUpToTheLastGrain) {
  // rows up to the very end of the grain arrays (the vector path loads
  // runs of row grains, up to the last row grain of eight entries)
  std::mt19937_64 rng(7);
  const Entries E = make_entries(rng, 20, 6, 3);
  const size_t n = E.owner.size();
  ASSERT_GT(n, 16u);
  for (const Scan how : all_scans()) {
    expect_scan_matches(E, 0, n, how);
    expect_scan_matches(E, n - 9, 9, how);
  }
}

TEST(PairScan, TwoThreadsScanningOneWordKeepEachOthersBits) {
  // two threads scan the entries before and after a cut within one word,
  // as a team's threads do at the cut between their grains, at the same
  // moment, again and again: each its own entries, neither loses the
  // other's bits (a word written back whole would, now and then)
  std::mt19937_64 rng(5);
  const Entries E = make_entries(rng, 400, 4, 3);
  const size_t a0 = 64 * 3 + 3, cut = 64 * 3 + 29, b1 = 64 * 3 + 61;
  ASSERT_GT(E.owner.size(), b1);
  const std::vector<uint32_t> want = touching_by_definition(E, 0, E.owner.size());
  std::vector<bool> touches(E.owner.size(), false);
  for (uint32_t k : want) touches[k] = true;
  for (ScanPath p : {ScanPath::kWords, ScanPath::kAvx2, ScanPath::kAvx512}) {
    if (!scan_path_supported(p)) continue;
    SCOPED_TRACE(scan_path_name(p));
    std::vector<double> ds(E.owner.size(), 0.0);
    std::vector<uint64_t> held((E.owner.size() + 63) / 64);
    std::vector<uint32_t> sel_a(64), sel_b(64);
    std::vector<double> sel_ds_a(64), sel_ds_b(64);
    constexpr int kRounds = 20000;
    std::barrier sync(2);
    const auto scan = [&](size_t k0, size_t k1, uint32_t* sel, double* sel_ds) {
      scan_touching_on(p, k0, k1 - k0, E.owner.data(), E.col.data(), E.x.data(), E.y.data(),
                       E.R.data(), ds.data(), {held.data(), k0, k1}, sel, sel_ds);
    };
    std::thread a([&] {
      for (int round = 0; round < kRounds; ++round) {
        sync.arrive_and_wait();   // the word set up
        scan(a0, cut, sel_a.data(), sel_ds_a.data());
        sync.arrive_and_wait();   // both done
      }
    });
    int lost = 0;
    for (int round = 0; round < kRounds; ++round) {
      // every bit the opposite of what the scans leave, so that each
      // scan changes its part of the word
      held[3] = 0;
      for (size_t k = a0; k < b1; ++k)
        if (!touches[k]) held[3] ^= uint64_t{1} << (k % 64);
      sync.arrive_and_wait();
      scan(cut, b1, sel_b.data(), sel_ds_b.data());
      sync.arrive_and_wait();
      for (size_t k = a0; k < b1; ++k)
        lost += bit(held, k) != touches[k];
    }
    a.join();
    EXPECT_EQ(lost, 0) << "bits lost in " << kRounds << " rounds";
  }
}

}  // namespace
}  // namespace hopper
