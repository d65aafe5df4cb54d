// NeighborList: the list holds every pair within reach in any order of the
// slots; a rebuild carries every spring over, whether by slot (the list
// still in the grains' slots) or by the saved ids, to the same bits; with a
// team the rows are the same; removing grains keeps the rest as a build
// would; bin() orders the slots by tiles of cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <string>
#include <vector>

#include "engine/fill.h"
#include "engine/hopper_walls.h"
#include "engine/neighbor_list.h"
#include "engine/rng.h"
#include "engine/state.h"
#include "engine/thread_pool.h"

namespace hopper {
namespace {

constexpr double kSkin = 0.04;   // cm
constexpr size_t kSide = 24;     // grains a side of the square pile

// a square pile of grains 0.1 cm across, a little jostled, in random slots,
// above a floor of wall grains
void pile(Grains& g, WallGrains& w, uint64_t seed) {
  resize_grains(g, kSide * kSide);
  Rng rng(seed, 1);
  for (size_t i = 0; i < g.size(); ++i) {
    const double d = 0.1 * rng.uniform(0.9, 1.1);
    g.x[i] = 0.1 * static_cast<double>(i % kSide) + rng.uniform(-0.01, 0.01);
    g.y[i] = 0.1 + 0.1 * static_cast<double>(i / kSide) + rng.uniform(-0.01, 0.01);
    g.d[i] = d;
    g.m[i] = 2.0 * d * d * d;
    g.inv_m[i] = 1.0 / g.m[i];
    g.id[i] = static_cast<uint32_t>(i);
  }
  w.clear();
  for (size_t k = 0; k < 2 * kSide; ++k) {
    w.x.push_back(0.05 * static_cast<double>(k));
    w.y.push_back(0.02);
    w.d.push_back(0.05);
    w.id.push_back(static_cast<uint32_t>(k));
  }
}

NeighborList fresh_list() {
  NeighborList L;
  L.set_grid(-0.2, 0.1 * kSide + 0.2, -0.2, 0.1 * kSide + 0.4, 0.11 + kSkin);
  return L;
}

// the list of the grains in their slots, built alone with no springs
NeighborList built(Grains& g, const WallGrains& w) {
  NeighborList L = fresh_list();
  L.build(g, w, kSkin, static_cast<uint32_t>(g.size() - 1), false, nullptr);
  return L;
}

// every spring of both lists given a value: some not zero, some +0, some -0
void give_springs(NeighborList& L, uint64_t seed) {
  Rng rng(seed, 2);
  for (double& s : L.ds) {
    const double u = rng.uniform(0.0, 1.0);
    s = u < 0.2 ? 0.0 : u < 0.3 ? -0.0 : rng.uniform(-1e-3, 1e-3);
  }
  for (double& s : L.wds) {
    const double u = rng.uniform(0.0, 1.0);
    s = u < 0.2 ? 0.0 : u < 0.3 ? -0.0 : rng.uniform(-1e-3, 1e-3);
  }
}

template <class T>
void expect_same_bits(const BigVector<T>& a, const BigVector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t k = 0; k < a.size(); ++k) {
    if constexpr (std::is_floating_point_v<T>) {
      ASSERT_EQ(std::signbit(a[k]), std::signbit(b[k])) << what << " " << k;
    }
    ASSERT_EQ(a[k], b[k]) << what << " " << k;
  }
}

// the rows, their springs and the entries' index, bit for bit
void expect_same_list(const NeighborList& a, const NeighborList& b) {
  expect_same_bits(a.row, b.row, "row");
  expect_same_bits(a.col, b.col, "col");
  expect_same_bits(a.ds, b.ds, "ds");
  expect_same_bits(a.wrow, b.wrow, "wrow");
  expect_same_bits(a.wcol, b.wcol, "wcol");
  expect_same_bits(a.wds, b.wds, "wds");
  expect_same_bits(a.owner, b.owner, "owner");
  expect_same_bits(a.m_eff, b.m_eff, "m_eff");
  expect_same_bits(a.R, b.R, "R");
  expect_same_bits(a.trow, b.trow, "trow");
  expect_same_bits(a.tk, b.tk, "tk");
  expect_same_bits(a.block_first_row, b.block_first_row, "block_first_row");
  expect_same_bits(a.first_row, b.first_row, "first_row");
  expect_same_bits(a.wowner, b.wowner, "wowner");
  expect_same_bits(a.wm, b.wm, "wm");
  EXPECT_EQ(a.reach, b.reach) << "reach";
}

TEST(NeighborList, SpringsCarriedBySlotAreThoseCarriedByIds) {
  Grains g;
  WallGrains w;
  pile(g, w, 7);
  const uint32_t max_id = static_cast<uint32_t>(g.size() - 1);
  NeighborList L = built(g, w);
  ASSERT_GT(L.col.size(), g.size());       // a pile: every grain has partners
  ASSERT_GT(L.wcol.size(), kSide / 2);     // the bottom row touches the floor
  give_springs(L, 11);
  size_t carried = 0;
  for (double s : L.ds) carried += s != 0.0;
  ASSERT_GT(carried, L.ds.size() / 2);

  // the grains move by up to a skin, so that pairs leave and join the list
  Rng rng(13, 3);
  for (size_t i = 0; i < g.size(); ++i) {
    g.x[i] += rng.uniform(-kSkin, kSkin);
    g.y[i] += rng.uniform(-kSkin, kSkin);
  }
  NeighborList by_ids = L;
  by_ids.save_history(g, w);
  by_ids.build(g, w, kSkin, max_id, false, nullptr);
  NeighborList by_slot = L;
  by_slot.build(g, w, kSkin, max_id, true, nullptr);
  ThreadPool pool(2);
  NeighborList by_slot_team = L;
  by_slot_team.build(g, w, kSkin, max_id, true, &pool);

  for (const NeighborList* M : {&by_slot, &by_slot_team}) {
    expect_same_list(*M, by_ids);
  }
  // the move kept most pairs, and their springs came over
  size_t kept = 0;
  for (double s : by_slot.ds) kept += s != 0.0;
  EXPECT_GT(kept, carried / 2);
  EXPECT_LT(kept, carried);   // some pairs left the list

  // a second build by slot from a list built by slot, and an empty old list
  // (no list before: nothing to carry) are handled too
  NeighborList again = by_slot;
  again.build(g, w, kSkin, max_id, true, nullptr);
  expect_same_bits(again.ds, by_slot.ds, "ds, built again");
  NeighborList none = fresh_list();
  none.build(g, w, kSkin, max_id, true, nullptr);
  for (double s : none.ds) ASSERT_EQ(s, 0.0);
  expect_same_bits(none.col, by_slot.col, "col, no list before");
}

// The entries' index (owner, m_eff, R, the transposed index of the pairs
// across blocks, each block's first row, the references) found on a team,
// each thread over the grains the force phase gives it, is the index found
// alone, bit for bit: the grains in random slots, so that many pairs reach
// from one thread's rows into a later thread's columns.
TEST(NeighborList, TheIndexOnATeamIsTheIndexAlone) {
  Grains g;
  WallGrains w;
  pile(g, w, 5);
  const uint32_t max_id = static_cast<uint32_t>(g.size() - 1);
  NeighborList alone = built(g, w);
  const BigVector<double> x_ref = g.x_ref, y_ref = g.y_ref;
  for (int T : {2, 3}) {
    // the references are set again, from positions they do not hold now
    for (size_t i = 0; i < g.size(); ++i) g.x_ref[i] = g.y_ref[i] = -1.0;
    ThreadPool pool(T);
    NeighborList team = fresh_list();
    team.build(g, w, kSkin, max_id, false, &pool);
    const size_t n = g.size();
    // pairs from a lower thread's rows into a higher thread's grains
    size_t reach = 0;
    for (int t = 1; t < T; ++t) {
      const size_t b = NeighborList::team_first(n, t, T);
      ASSERT_GT(b, 0u);
      ASSERT_LT(b, n);
      for (size_t k = 0; k < team.col.size(); ++k)
        reach += team.owner[k] < b && team.col[k] >= b;
    }
    EXPECT_GT(reach, 10u) << T;
    ASSERT_GT(alone.tk.size(), 0u);
    expect_same_list(team, alone);
    expect_same_bits(g.x_ref, x_ref, "x_ref");
    expect_same_bits(g.y_ref, y_ref, "y_ref");
    ASSERT_EQ(team.tf.size(), 2 * team.tk.size());
    ASSERT_EQ(team.tt.size(), team.tk.size());
    for (const BigVector<double>* f : {&team.tf, &team.tt})
      for (double v : *f) ASSERT_EQ(v, 0.0);
    // each entry across blocks knows its place in the transposed index
    ASSERT_EQ(team.tpos.size(), team.col.size());
    for (size_t q = 0; q < team.tk.size(); ++q) ASSERT_EQ(team.tpos[team.tk[q]], q);
  }
  // each column's entries in increasing entry order, all across blocks
  for (size_t j = 0; j < g.size(); ++j)
    for (uint32_t q = alone.trow[j]; q < alone.trow[j + 1]; ++q) {
      ASSERT_EQ(alone.col[alone.tk[q]], j);
      ASSERT_FALSE(NeighborList::same_block(alone.owner[alone.tk[q]], static_cast<uint32_t>(j)));
      if (q > alone.trow[j]) {
        ASSERT_LT(alone.tk[q - 1], alone.tk[q]);
      }
    }
  // each grain's first row: the lowest row of a pair across blocks that
  // has the grain as partner (none: UINT32_MAX), from the entries
  // themselves; each block's, the lowest of its grains'
  std::vector<uint32_t> lowest(g.size(), UINT32_MAX);
  for (size_t k = 0; k < alone.col.size(); ++k)
    if (!NeighborList::same_block(alone.owner[k], alone.col[k]))
      lowest[alone.col[k]] = std::min(lowest[alone.col[k]], alone.owner[k]);
  ASSERT_EQ(alone.first_row.size(), g.size());
  size_t with_rows = 0;
  for (size_t j = 0; j < g.size(); ++j) {
    ASSERT_EQ(alone.first_row[j], lowest[j]) << "grain " << j;
    ASSERT_LE(alone.block_first_row[j >> NeighborList::kBlockShift], lowest[j]);
    with_rows += lowest[j] != UINT32_MAX;
  }
  EXPECT_GT(with_rows, 10u);
  EXPECT_LT(with_rows, g.size());
  // the list's reach: the farthest any entry's partner is up the slots
  uint32_t farthest = 0;
  for (size_t k = 0; k < alone.col.size(); ++k)
    farthest = std::max(farthest, alone.col[k] - alone.owner[k]);
  EXPECT_GT(farthest, 1u);
  EXPECT_EQ(alone.reach, farthest);
}

// grains one to a cell, in random slots, on a grid of nx x ny cells of 1 cm;
// the order bin() gives, as (cx, cy) of each slot in turn
std::vector<std::pair<int, int>> binned_cells(int nx, int ny, uint64_t seed) {
  Grains g;
  resize_grains(g, static_cast<size_t>(nx) * static_cast<size_t>(ny));
  std::vector<uint32_t> cell(g.size());
  for (size_t c = 0; c < cell.size(); ++c) cell[c] = static_cast<uint32_t>(c);
  Rng rng(seed, 3);
  for (size_t c = cell.size(); c > 1; --c)
    std::swap(cell[c - 1], cell[static_cast<size_t>(rng.uniform(0.0, static_cast<double>(c))) % c]);
  for (size_t i = 0; i < g.size(); ++i) {
    g.x[i] = 0.5 + static_cast<double>(cell[i] % static_cast<uint32_t>(nx));
    g.y[i] = 0.5 + static_cast<double>(cell[i] / static_cast<uint32_t>(nx));
  }
  NeighborList L;
  L.set_grid(0.0, nx, 0.0, ny, 1.0);
  EXPECT_EQ(L.grid.nx, nx);
  EXPECT_EQ(L.grid.ny, ny);
  L.bin(g);
  // the same on a team (the grains' cells found on its threads)
  ThreadPool pool(2);
  NeighborList M;
  M.set_grid(0.0, nx, 0.0, ny, 1.0);
  M.bin(g, &pool);
  EXPECT_EQ(M.order, L.order);
  EXPECT_EQ(M.cell_start, L.cell_start);
  EXPECT_EQ(M.cell_items, L.cell_items);
  std::vector<std::pair<int, int>> out;
  for (uint32_t s : L.order)
    out.emplace_back(static_cast<int>(g.x[s]), static_cast<int>(g.y[s]));
  return out;
}

// the grains of `g` in the slots of `order` (order[k]: the slot that goes to k)
Grains reordered(const Grains& g, const std::vector<uint32_t>& order) {
  Grains c;
  resize_grains(c, order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const uint32_t i = order[k];
    c.x[k] = g.x[i];
    c.y[k] = g.y[i];
    c.d[k] = g.d[i];
    c.m[k] = g.m[i];
    c.inv_m[k] = g.inv_m[i];
    c.id[k] = g.id[i];
  }
  return c;
}

// every pair closer than its reach plus the skin, once, in the row of its
// lower slot, and every grain-wall pair, against all pairs tested
void expect_every_pair_within_reach(const NeighborList& L, const Grains& g, const WallGrains& w,
                                    const char* what) {
  const size_t n = g.size();
  ASSERT_EQ(L.row.size(), n + 1) << what;
  size_t pairs = 0, wpairs = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<uint32_t> want, wwant;
    for (size_t j = i + 1; j < n; ++j) {
      const double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
      const double cut = 0.5 * g.d[i] + 0.5 * g.d[j] + kSkin;
      if (dx * dx + dy * dy < cut * cut) want.push_back(static_cast<uint32_t>(j));
    }
    for (size_t k = 0; k < w.size(); ++k) {
      const double dx = w.x[k] - g.x[i], dy = w.y[k] - g.y[i];
      const double cut = 0.5 * g.d[i] + 0.5 * w.d[k] + kSkin;
      if (dx * dx + dy * dy < cut * cut) wwant.push_back(static_cast<uint32_t>(k));
    }
    const std::vector<uint32_t> got(L.col.begin() + L.row[i], L.col.begin() + L.row[i + 1]);
    const std::vector<uint32_t> wgot(L.wcol.begin() + L.wrow[i], L.wcol.begin() + L.wrow[i + 1]);
    ASSERT_EQ(got, want) << what << ", the row of slot " << i;
    ASSERT_EQ(wgot, wwant) << what << ", the wall row of slot " << i;
    pairs += want.size();
    wpairs += wwant.size();
  }
  EXPECT_GT(pairs, 2 * n) << what;
  EXPECT_GT(wpairs, kSide / 2) << what;
}

// The list holds every pair within reach, whatever the order of the slots:
// random, sorted by cell (where a build passes over the cells whose grains
// all have lower slots), and sorted, then moved (the slots' order no longer
// the cells'), alone and on a team.
TEST(NeighborList, ListsEveryPairWithinReachInAnyOrderOfSlots) {
  Grains random;
  WallGrains w;
  pile(random, w, 23);
  const uint32_t max_id = static_cast<uint32_t>(random.size() - 1);
  NeighborList sorter = fresh_list();
  sorter.bin(random);
  Grains sorted = reordered(random, sorter.order);
  Grains moved = sorted;
  Rng rng(29, 4);
  for (size_t i = 0; i < moved.size(); ++i) {
    moved.x[i] += rng.uniform(-0.06, 0.06);
    moved.y[i] += rng.uniform(-0.06, 0.06);
  }
  ThreadPool pool(2);
  for (Grains* g : {&random, &sorted, &moved}) {
    const char* what = g == &random ? "random slots" : g == &sorted ? "sorted slots" : "moved";
    NeighborList alone = fresh_list();
    alone.build(*g, w, kSkin, max_id, false, nullptr);
    expect_every_pair_within_reach(alone, *g, w, what);
    NeighborList team = fresh_list();
    team.build(*g, w, kSkin, max_id, false, &pool);
    expect_every_pair_within_reach(team, *g, w, what);
  }
}

// the grains of `g` but those in `gone` (sorted slots), in slot order, as
// the simulation compacts its arrays
Grains compacted(const Grains& g, const std::vector<uint32_t>& gone) {
  std::vector<uint32_t> keep;
  for (uint32_t i = 0, q = 0; i < g.size(); ++i) {
    if (q < gone.size() && gone[q] == i) ++q;
    else keep.push_back(i);
  }
  return reordered(g, keep);
}

// Removing grains from a list keeps every other pair and its spring: the
// list is the one a build by ids gives at the same positions, its index
// too, and the same on a team as alone.
TEST(NeighborList, RemovingGrainsKeepsTheRestAsABuildWould) {
  Grains g;
  WallGrains w;
  pile(g, w, 17);
  const uint32_t max_id = static_cast<uint32_t>(g.size() - 1);
  NeighborList L = built(g, w);
  give_springs(L, 19);
  for (double& s : L.ds) s += 0.0;   // (a build by ids restores a -0 spring as +0)
  for (double& s : L.wds) s += 0.0;
  // every twentieth grain, and a run of grains across a block's edge
  std::vector<uint32_t> gone;
  for (uint32_t i = 0; i < g.size(); ++i)
    if (i % 20 == 3 || (i >= 250 && i < 262)) gone.push_back(i);
  Grains c = compacted(g, gone);
  ASSERT_GE(c.size(), 2 * NeighborList::kBlock);   // a team of two takes a block each

  NeighborList by_ids = L;
  by_ids.save_history(g, w);
  by_ids.build(c, w, kSkin, max_id, false, nullptr);
  NeighborList alone = L;
  alone.remove_slots(gone, g.size(), c);
  ThreadPool pool(2);
  NeighborList team = L;
  team.remove_slots(gone, g.size(), c, &pool);
  size_t springs = 0;
  for (double s : alone.ds) springs += s != 0.0;
  EXPECT_GT(springs, alone.ds.size() / 2);
  for (const NeighborList* M : {&alone, &team}) {
    expect_same_list(*M, by_ids);
  }
}

TEST(NeighborList, BinOrdersNarrowGridsByRowsAndWideOnesByTiles) {
  constexpr int T = NeighborList::kTile;
  // at most a tile wide: row by row of cells
  {
    const auto cells = binned_cells(T, 5, 1);
    ASSERT_EQ(cells.size(), static_cast<size_t>(T) * 5);
    for (size_t k = 0; k < cells.size(); ++k) {
      EXPECT_EQ(cells[k].first, static_cast<int>(k) % T) << k;
      EXPECT_EQ(cells[k].second, static_cast<int>(k) / T) << k;
    }
  }
  // wider and taller than a tile, with partial tiles at the right and the
  // top: square tiles, and from kShortTilesFrom grains (one a cell here)
  // tiles kShortTileRows rows up
  EXPECT_EQ(NeighborList::tile_rows(NeighborList::kShortTilesFrom - 1), T);
  EXPECT_EQ(NeighborList::tile_rows(NeighborList::kShortTilesFrom), NeighborList::kShortTileRows);
  const int nx = 2 * T + 7;
  for (const int ny : {T + 3, static_cast<int>(NeighborList::kShortTilesFrom / nx) + 3}) {
    const int H = NeighborList::tile_rows(static_cast<size_t>(nx) * static_cast<size_t>(ny));
    SCOPED_TRACE("tiles " + std::to_string(T) + " x " + std::to_string(H));
    const auto cells = binned_cells(nx, ny, 2);
    ASSERT_EQ(cells.size(), static_cast<size_t>(nx) * ny);
    std::vector<std::pair<int, int>> expected;
    for (int ty = 0; ty < ny; ty += H)
      for (int tx = 0; tx < nx; tx += T)
        for (int cy = ty; cy < std::min(ny, ty + H); ++cy)
          for (int cx = tx; cx < std::min(nx, tx + T); ++cx) expected.emplace_back(cx, cy);
    EXPECT_EQ(cells, expected);
    // the first tile's rows, then the second tile's: the grain after the
    // first tile's first row is the first of its second row; the second
    // tile begins at the bottom row, a tile to the right; the second row
    // of tiles H rows up, at the left
    EXPECT_EQ(cells[static_cast<size_t>(T)], std::make_pair(0, 1));
    EXPECT_EQ(cells[static_cast<size_t>(T) * H], std::make_pair(T, 0));
    EXPECT_EQ(cells[static_cast<size_t>(nx) * H], std::make_pair(0, H));
  }
}

}  // namespace
}  // namespace hopper
