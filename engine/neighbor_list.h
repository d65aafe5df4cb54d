// NeighborList: the Verlet list of grain pairs and grain-wall pairs, with the
// tangential spring of each contact stored beside its pair.
//
// Pairs closer than (d_i + d_j)/2 + skin at the build are listed once, in the
// row of the lower slot (a half list in CSR form); the list stays valid until
// some grain has moved half the skin (or a wall grain, together with a grain,
// the whole skin). The grains are taken in blocks of kBlock consecutive
// slots, and a thread of the force phase owns whole blocks: the force of a
// touching pair whose grains share a block is added to both grains at once,
// in entry order; a pair across blocks adds its force to the row grain and
// subtracts it from the partner's column sum (a sum of its own, from +0 in
// entry order, added to the grain's in the gather phase), except where the
// partner's block takes column entries from another thread's rows: there it
// leaves the force in the entry, and the partner's gather sums its column
// (the transposed index holds only the entries across blocks) from +0 in
// entry order, then clears the entries. So no two threads write the same
// memory and every sum has the same order however the blocks are split.
//
// The spring δs of a contact is the same number seen from either grain (both
// the tangent and the relative velocity change sign when i and j swap), so a
// rebuild carries it over by the grains' stable ids alone.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/big_vector.h"
#include "engine/hopper_walls.h"
#include "engine/state.h"

namespace hopper {

class ThreadPool;

struct CellGrid {
  double x_min = 0, y_min = 0, cell = 1;  // cm
  int nx = 1, ny = 1;
  // the cell's column and row
  void cell_xy(double x, double y, int& cx, int& cy) const {
    cx = static_cast<int>((x - x_min) / cell);
    cy = static_cast<int>((y - y_min) / cell);
    cx = cx < 0 ? 0 : (cx >= nx ? nx - 1 : cx);
    cy = cy < 0 ? 0 : (cy >= ny ? ny - 1 : cy);
  }
  int cell_of(double x, double y) const {
    int cx, cy;
    cell_xy(x, y, cx, cy);
    return cy * nx + cx;
  }
};

struct NeighborList {
  // blocks of grains: slots i and j share a block when i >> kBlockShift ==
  // j >> kBlockShift
  static constexpr unsigned kBlockShift = 8;
  static constexpr size_t kBlock = size_t{1} << kBlockShift;
  static bool same_block(uint32_t i, uint32_t j) { return ((i ^ j) >> kBlockShift) == 0; }
  // the blocks of n grains (the last one may be short)
  static size_t blocks_of(size_t n) { return (n + kBlock - 1) / kBlock; }
  // the threads that share the list's work over n grains: the pool's, where
  // there is one and every thread can have a block (the results are the
  // same either way), else 1
  static int team_size(const ThreadPool* pool, size_t n);
  // the first slot of thread t of a team of T over n grains: whole blocks,
  // split as evenly as they go (the list's index; the force phase starts
  // from the same split and moves it by the threads' times, team_split.h)
  static size_t team_first(size_t n, int t, int T) {
    const size_t blocks = blocks_of(n);
    return std::min(n, blocks * static_cast<size_t>(t) / static_cast<size_t>(T) * kBlock);
  }

  // grain-grain pairs, CSR by the lower slot
  BigVector<uint32_t> row;       // n+1
  BigVector<uint32_t> col;       // partner slot (> row owner)
  BigVector<uint32_t> owner;     // the row's grain of each entry (the force phase runs over entries)
  BigVector<double> m_eff;       // g, m_i m_j/(m_i + m_j) of each entry, as 1/(1/m_i + 1/m_j)
  BigVector<double> R;           // cm, d_i/2 + d_j/2 of each entry
  BigVector<double> ds;          // cm, tangential spring
  // a bit an entry (entry k: bit k % 64 of word k / 64): clear where its
  // spring is +0 for sure (apart at the force phase's last scan), set
  // where it may hold one (touching then, or a new list's entry): the scan
  // reads and clears only the springs that may (pair_scan.h);
  // index_entries marks every entry
  BigVector<uint64_t> held;
  BigVector<uint32_t> trow;      // n+1: transposed index, entries across blocks where a grain is partner
  BigVector<uint32_t> tk;        // pair entry index
  BigVector<uint32_t> tpos;      // of each entry across blocks: its place in tk (others: unset)
  // g cm/s², by place in the transposed index, so that a grain's column is
  // one run of memory: the force on the row grain of a touching pair across
  // blocks (the partner gets minus), x and y side by side, where the
  // partner's column takes entries from another thread's rows (first_row),
  // from the force phase to the partner's gather, which clears it: zero
  // between steps (the other pairs' forces go to the partner's column sum)
  BigVector<double> tf;          // 2 a place: x, y
  BigVector<double> tt;          // g cm/s² (times cm below): F_t of such a pair, for torques
  // per block of grains: the lowest row among its grains' column entries
  // (UINT32_MAX: none), so that a thread can gather first the blocks whose
  // columns come from its own rows only
  BigVector<uint32_t> block_first_row;
  // whether the block of `slot` takes column entries only from rows at or
  // after slot b: on a team, from its own thread's rows (b, that thread's
  // first slot) and no other's. Such a block's grains gather their column
  // sums at once; the others wait for the threads before
  bool columns_from_rows_after(size_t slot, size_t b) const {
    return block_first_row[slot >> kBlockShift] >= b;
  }
  // per grain: the lowest row among its column entries across blocks
  // (UINT32_MAX: none). A grain whose column takes entries from another
  // thread's rows (a row before its thread's first slot) has the forces of
  // all its column's pairs left at their places in the transposed index
  // (tf, tt), and sums them there; the others take their column sums
  BigVector<uint32_t> first_row;
  // the largest col - owner of an entry (0: none): no pair reaches further
  // up the slots (index_entries)
  uint32_t reach = 0;
  // grain-wall pairs, CSR by grain slot
  BigVector<uint32_t> wrow;      // n+1
  BigVector<uint32_t> wcol;      // wall grain index
  BigVector<uint32_t> wowner;    // the grain of each entry
  BigVector<double> wm;          // g, the grain's mass m_i = 1/(1/m_i) (the wall grain's is infinite)
  BigVector<double> wds;         // cm, tangential spring

  CellGrid grid;
  std::vector<uint32_t> cell_start, cell_items;   // grains by cell (scratch)
  std::vector<uint32_t> wcell_start, wcell_items; // wall grains by cell
  std::vector<uint32_t> order;                    // slots in tile order (bin)
  int64_t builds = 0;

  // saved contacts, by stable ids
  struct Saved { uint32_t a, b; double ds; };
  std::vector<Saved> saved_pairs, saved_walls;

  // Drops the grains in `gone` (sorted slots) from the list and renumbers
  // the rest as a compaction of the grain arrays would, keeping every
  // remaining pair and spring: removing grains needs no rebuild.
  // `g` is the grains after their compaction. With a pool, the index is
  // made on its threads (the same index).
  void remove_slots(const std::vector<uint32_t>& gone, size_t n_before, const Grains& g,
                    ThreadPool* pool = nullptr);

  // scratch of build() and remove_slots(), kept to avoid allocating
  struct Staged { uint32_t other; double ds; };
  std::vector<uint32_t> s_cell_of, s_fill, s_slot_of_id, s_stage_row, s_wstage_row, s_map;
  std::vector<std::pair<uint32_t, Staged>> s_tmp;
  std::vector<Staged> s_staged, s_wstaged;
  std::vector<int> s_cx, s_cy;   // bin(): the cell column and row of each slot
  struct RowPart {   // the first nc entries of col and ds, nw of wcol and wds
    BigVector<uint32_t> col;
    BigVector<double> ds;
    BigVector<uint32_t> wcol;
    BigVector<double> wds;
    size_t nc = 0, nw = 0;
  };
  std::vector<RowPart> s_parts;   // the rows found by each thread
  std::vector<std::vector<uint32_t>> s_spill;   // index_entries: entries into a later thread's columns
  std::vector<uint32_t> s_count, s_reach;
  // the list before a build (its springs carried over by slot), and the
  // arrays of the one before it, whose room the build reuses
  BigVector<uint32_t> s_old_row, s_old_col, s_old_wrow, s_old_wcol;
  BigVector<double> s_old_ds, s_old_wds;

  // Stores the springs of the current contacts by grain id and wall id.
  void save_history(const Grains& g, const WallGrains& w);
  // Sets up the grid over the region that grains and walls occupy.
  void set_grid(double x_min, double x_max, double y_min, double y_max, double cell_cm);
  // Sorts grains into cells and fills `order`: the slots by tiles of
  // kTile cells across and tile_rows() up, the tiles row by row, the cells
  // of a tile row by row, the grains of a cell in slot order. A hopper at
  // most kTile cells wide is in plain row order; in a wider one, a grain's
  // neighbours in the row of cells above are a tile's width of slots away
  // rather than the hopper's, and fewer pairs cross blocks; the pairs
  // reach furthest between a tile's top row and the bottom row of the
  // tile above it, a row of tiles away (the list's reach: tile_rows() rows
  // of cells across the hopper, which the column ring and a wave's lag
  // follow, Simulation). The tiles are square below kShortTilesFrom
  // grains, kShortTileRows rows up from there, where a wave's steps
  // (Simulation::set_wave_steps) lag each other by the reach: the short
  // tiles were 3-6% slower at 10,000 and 100,000 grains, and the waves
  // over them 1.4 times as fast at 1,000,000 (docs/performance.md).
  static constexpr int kTile = 64, kShortTileRows = 8;
  static constexpr size_t kShortTilesFrom = 250000;
  static int tile_rows(size_t grains) { return grains >= kShortTilesFrom ? kShortTileRows : kTile; }
  // With a pool, the grains' cells are found on its threads; without
  // with_order, `order` is left as it was (a build needs only the cells).
  void bin(const Grains& g, ThreadPool* pool = nullptr, bool with_order = true);
  // Builds both lists for the grains in their current slots, restoring the
  // springs: with springs_by_slot, those of the list itself (still in the
  // grains' slots and the walls' indices, as it was built or compacted), by
  // merging each new row with the old one; otherwise the saved ones, by ids.
  // Records x_ref, y_ref.
  // With a pool, the rows are found on its threads (the same list).
  void build(Grains& g, const WallGrains& w, double skin_cm, uint32_t max_id, bool springs_by_slot,
             ThreadPool* pool = nullptr);
  // owner, m_eff, R, wowner and wm from the rows and the grains in their
  // slots, every entry's spring marked held, the transposed index (trow,
  // tk) from the rows, and the entries' forces cleared (build and
  // remove_slots call it; a list read from a checkpoint needs it); with a
  // pool, on its threads (the same index); with refs, also sets its x_ref,
  // y_ref to x, y
  void index_entries(const Grains& g, ThreadPool* pool = nullptr, Grains* refs = nullptr);
};

}  // namespace hopper
