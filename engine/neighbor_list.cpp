#include "engine/neighbor_list.h"

#include "engine/thread_pool.h"

#include <algorithm>
#include <cmath>

namespace hopper {

namespace {
// rows hold a handful of entries: insertion sort beats std::sort there
void insertion_sort(uint32_t* b, uint32_t* e) {
  if (e - b < 2) return;  // also an empty row, whose pointers may be null
  for (uint32_t* i = b + 1; i < e; ++i) {
    uint32_t v = *i;
    uint32_t* j = i;
    while (j > b && *(j - 1) > v) {
      *j = *(j - 1);
      --j;
    }
    *j = v;
  }
}
}  // namespace

void NeighborList::set_grid(double x_min, double x_max, double y_min, double y_max,
                            double cell_cm) {
  grid.x_min = x_min;
  grid.y_min = y_min;
  grid.cell = cell_cm;
  grid.nx = std::max(1, static_cast<int>(std::ceil((x_max - x_min) / cell_cm)));
  grid.ny = std::max(1, static_cast<int>(std::ceil((y_max - y_min) / cell_cm)));
}

int NeighborList::team_size(const ThreadPool* pool, size_t n) {
  return pool != nullptr && n >= 2 * kBlock ? pool->size() : 1;
}

void NeighborList::save_history(const Grains& g, const WallGrains& w) {
  saved_pairs.clear();
  saved_walls.clear();
  const size_t n = row.empty() ? 0 : row.size() - 1;
  if (n != g.size()) return;  // no list yet
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t k = row[i]; k < row[i + 1]; ++k) {
      if (ds[k] != 0.0) saved_pairs.push_back({g.id[i], g.id[col[k]], ds[k]});
    }
    for (uint32_t k = wrow[i]; k < wrow[i + 1]; ++k) {
      if (wds[k] != 0.0 && wcol[k] < w.size()) saved_walls.push_back({g.id[i], w.id[wcol[k]], wds[k]});
    }
  }
}

void NeighborList::bin(const Grains& g, ThreadPool* pool, bool with_order) {
  const size_t n = g.size();
  const size_t ncell = static_cast<size_t>(grid.nx) * grid.ny;
  cell_start.assign(ncell + 1, 0);
  auto& cell_of = s_cell_of;
  cell_of.resize(n);
  s_cx.resize(n);
  s_cy.resize(n);
  // each grain's cell (on a team, each thread those of its grains), then
  // the grains counted by cell
  const auto cells = [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      grid.cell_xy(g.x[i], g.y[i], s_cx[i], s_cy[i]);
      cell_of[i] = static_cast<uint32_t>(s_cy[i] * grid.nx + s_cx[i]);
    }
  };
  const int T = team_size(pool, n);
  if (T == 1) cells(0, n);
  else pool->run([&](int t) { cells(team_first(n, t, T), team_first(n, t + 1, T)); });
  for (size_t i = 0; i < n; ++i) ++cell_start[cell_of[i] + 1];
  for (size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
  cell_items.resize(n);
  s_fill.assign(cell_start.begin(), cell_start.end() - 1);
  for (size_t i = 0; i < n; ++i) cell_items[s_fill[cell_of[i]]++] = static_cast<uint32_t>(i);
  if (!with_order) return;
  order.resize(n);
  size_t out = 0;
  const int nx = grid.nx, ny = grid.ny;
  const int rows = tile_rows(n);
  for (int ty = 0; ty < ny; ty += rows)
    for (int tx = 0; tx < nx; tx += kTile)
      for (int cy = ty; cy < std::min(ny, ty + rows); ++cy) {
        const size_t c0 = static_cast<size_t>(cy) * static_cast<size_t>(nx);
        const uint32_t q1 = cell_start[c0 + static_cast<size_t>(std::min(nx, tx + kTile))];
        for (uint32_t q = cell_start[c0 + static_cast<size_t>(tx)]; q < q1; ++q)
          order[out++] = cell_items[q];
      }
}

void NeighborList::build(Grains& g, const WallGrains& w, double skin, uint32_t max_id,
                         bool springs_by_slot, ThreadPool* pool) {
  const size_t n = g.size();
  const int nx = grid.nx, ny = grid.ny;
  bin(g, pool, false);

  // wall grains by cell
  const size_t ncell = static_cast<size_t>(nx) * ny;
  wcell_start.assign(ncell + 1, 0);
  auto& wcell = s_cell_of;  // the grains' cells are no longer needed
  wcell.resize(w.size());
  for (size_t k = 0; k < w.size(); ++k) {
    wcell[k] = static_cast<uint32_t>(grid.cell_of(w.x[k], w.y[k]));
    ++wcell_start[wcell[k] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) wcell_start[c + 1] += wcell_start[c];
  wcell_items.resize(w.size());
  s_fill.assign(wcell_start.begin(), wcell_start.end() - 1);
  for (size_t k = 0; k < w.size(); ++k) wcell_items[s_fill[wcell[k]]++] = static_cast<uint32_t>(k);

  // saved springs staged by the new slot of the lower grain
  auto& slot_of_id = s_slot_of_id;
  auto stage = [&](const std::vector<Saved>& saved, bool walls, std::vector<uint32_t>& srow,
                   std::vector<Staged>& staged) {
    srow.assign(n + 1, 0);
    s_tmp.clear();
    for (const Saved& sv : saved) {
      uint32_t a = sv.a <= max_id ? slot_of_id[sv.a] : UINT32_MAX;
      if (a == UINT32_MAX) continue;  // the grain has left
      uint32_t other = sv.b;
      if (!walls) {
        uint32_t b = sv.b <= max_id ? slot_of_id[sv.b] : UINT32_MAX;
        if (b == UINT32_MAX) continue;
        if (a > b) std::swap(a, b);
        other = b;
      }
      s_tmp.push_back({a, {other, sv.ds}});
      ++srow[a + 1];
    }
    for (size_t i = 0; i < n; ++i) srow[i + 1] += srow[i];
    staged.resize(s_tmp.size());
    s_fill.assign(srow.begin(), srow.end() - 1);
    for (auto& t : s_tmp) staged[s_fill[t.first]++] = t.second;
  };
  // the list as it is: its springs, by slot, or (its slots no longer the
  // grains') the saved ones, by ids; the new list goes into the room of the
  // one before
  springs_by_slot = springs_by_slot && row.size() == n + 1 && wrow.size() == n + 1;
  row.swap(s_old_row);
  col.swap(s_old_col);
  ds.swap(s_old_ds);
  wrow.swap(s_old_wrow);
  wcol.swap(s_old_wcol);
  wds.swap(s_old_wds);
  // (by slot, nothing is staged: the staged ranges below are empty)
  if (springs_by_slot) {
    s_staged.clear();
    s_wstaged.clear();
  } else {
    slot_of_id.assign(static_cast<size_t>(max_id) + 1, UINT32_MAX);
    for (size_t i = 0; i < n; ++i) slot_of_id[g.id[i]] = static_cast<uint32_t>(i);
    stage(saved_pairs, false, s_stage_row, s_staged);
    stage(saved_walls, true, s_wstage_row, s_wstaged);
  }
  const auto& stage_row = s_stage_row;
  const auto& staged = s_staged;
  const auto& wstage_row = s_wstage_row;
  const auto& wstaged = s_wstaged;

  // cell of each slot, from the binning
  const auto& cx = s_cx;
  const auto& cy = s_cy;

  // the rows: each grain's partners in its own and the eight neighbouring
  // cells, rows of contiguous grains on each thread into its own part, the
  // parts then joined in grain order (the list is the same for any split)
  // (every row's count is written by the scan, and summed after it)
  row.resize(n + 1);
  wrow.resize(n + 1);
  row[0] = wrow[0] = 0;
  const int T = team_size(pool, n);
  // a row found: kept in slot order (the force sums then follow the memory
  // order), each entry's spring restored from the staged ones of its grain,
  // matched by the partner's stable id (key)
  // (by slot: the old row, in increasing partner order as every row, merged
  // with the new one; a spring of zero is restored as +0, as by ids, where
  // only the springs that are not zero are saved)
  auto sort_and_restore = [springs_by_slot](uint32_t* __restrict cols, double* __restrict dss,
                                            size_t count, uint32_t s0, uint32_t s1,
                                            const std::vector<Staged>& staged_of, auto key,
                                            const uint32_t* ocol, const double* ods, uint32_t o0,
                                            uint32_t o1) {
    insertion_sort(cols, cols + count);
    if (springs_by_slot) {
      uint32_t q = o0;
      for (size_t k = 0; k < count; ++k) {
        while (q < o1 && ocol[q] < cols[k]) ++q;
        const double sp = q < o1 && ocol[q] == cols[k] ? ods[q] : 0.0;
        dss[k] = sp + 0.0;   // (-0 + 0 is +0; any other value is itself)
      }
      return;
    }
    for (size_t k = 0; k < count; ++k) {
      double sp = 0;
      const uint32_t id = key(cols[k]);
      for (uint32_t q = s0; q < s1; ++q)
        if (staged_of[q].other == id) sp = staged_of[q].ds;
      dss[k] = sp;
    }
  };
  const uint32_t* orow = springs_by_slot ? s_old_row.data() : nullptr;
  const uint32_t* ocol = s_old_col.data();
  const double* ods = s_old_ds.data();
  const uint32_t* owrow = springs_by_slot ? s_old_wrow.data() : nullptr;
  const uint32_t* owcol = s_old_wcol.data();
  const double* owds = s_old_wds.data();
  // room for `need` entries: the part's arrays only grow (by at least an
  // eighth of what they hold, or to the room they already have), their
  // entries past the count unused
  const auto room = [](auto& v, size_t need) {
    if (need > v.size()) v.resize(std::max({need, v.size() + v.size() / 8, v.capacity()}));
  };
  auto scan = [&](size_t b, size_t e, RowPart& P) {
    size_t nc = 0, nw = 0;   // the part's entries
    // local pointers: the rows' appends cannot alias the grains read
    const double* __restrict gx = g.x.data();
    const double* __restrict gy = g.y.data();
    const double* __restrict gd = g.d.data();
    const double* __restrict wx = w.x.data();
    const double* __restrict wy = w.y.data();
    const double* __restrict wd = w.d.data();
    const uint32_t* __restrict cs = cell_start.data();
    const uint32_t* __restrict ci = cell_items.data();
    const uint32_t* __restrict wcs = wcell_start.data();
    const uint32_t* __restrict wci = wcell_items.data();
    const int* __restrict pcx = cx.data();
    const int* __restrict pcy = cy.data();
    const double sk = skin;
    for (size_t i = b; i < e; ++i) {
      const double xi = gx[i], yi = gy[i], ri = 0.5 * gd[i];
      const int x0 = std::max(pcx[i] - 1, 0), x1 = std::min(pcx[i] + 1, nx - 1);
      const int y0 = std::max(pcy[i] - 1, 0), y1 = std::min(pcy[i] + 1, ny - 1);
      // the candidates' count bounds the row: the row's entries are
      // written without a branch into room for all of them
      size_t cand = 0, wcand = 0;
      for (int yy = y0; yy <= y1; ++yy) {
        const size_t c0 = static_cast<size_t>(yy) * nx;
        cand += cs[c0 + x1 + 1] - cs[c0 + x0];
        wcand += wcs[c0 + x1 + 1] - wcs[c0 + x0];
      }
      room(P.col, nc + cand);
      uint32_t* __restrict out = P.col.data() + nc;
      size_t t = 0;
      // the cells x0..x1 of a row of cells are one range of cell_items:
      // every grain of the three ranges tested without a branch, those
      // above slot i and within reach taken. The cells at the start of a
      // row whose grains all have lower slots are passed over (a cell's
      // grains are in slot order, its last the highest): with the slots
      // sorted by cell, the row below and the cell to the left, whose
      // pairs with this grain are in their rows
      for (int yy = y0; yy <= y1; ++yy) {
        const size_t c0 = static_cast<size_t>(yy) * nx;
        const uint32_t q_end = cs[c0 + x1 + 1];
        uint32_t q_begin = cs[c0 + x0];
        for (size_t c = c0 + x0; c <= c0 + x1; ++c) {
          if (cs[c + 1] > cs[c] && ci[cs[c + 1] - 1] > i) break;
          q_begin = cs[c + 1];
        }
        while (q_begin < q_end && ci[q_begin] <= i) ++q_begin;
        for (uint32_t q = q_begin; q < q_end; ++q) {
          const uint32_t j = ci[q];
          const double dx = gx[j] - xi, dy = gy[j] - yi;
          const double cut = ri + 0.5 * gd[j] + sk;
          out[t] = j;
          t += (j > i) & (dx * dx + dy * dy < cut * cut);
        }
      }
      room(P.ds, nc + t);
      sort_and_restore(out, P.ds.data() + nc, t, orow ? 0 : stage_row[i],
                       orow ? 0 : stage_row[i + 1], staged, [](uint32_t j) { return j; }, ocol,
                       ods, orow ? orow[i] : 0, orow ? orow[i + 1] : 0);
      nc += t;
      row[i + 1] = static_cast<uint32_t>(t);

      size_t wt = 0;
      if (wcand > 0) {
        room(P.wcol, nw + wcand);
        uint32_t* __restrict wout = P.wcol.data() + nw;
        for (int yy = y0; yy <= y1; ++yy) {
          const size_t c0 = static_cast<size_t>(yy) * nx;
          for (uint32_t q = wcs[c0 + x0]; q < wcs[c0 + x1 + 1]; ++q) {
            const uint32_t k = wci[q];
            const double dx = wx[k] - xi, dy = wy[k] - yi;
            const double cut = ri + 0.5 * wd[k] + sk;
            wout[wt] = k;
            wt += dx * dx + dy * dy < cut * cut;
          }
        }
        room(P.wds, nw + wt);
        sort_and_restore(wout, P.wds.data() + nw, wt, owrow ? 0 : wstage_row[i],
                         owrow ? 0 : wstage_row[i + 1], wstaged,
                         [&](uint32_t k) { return w.id[k]; }, owcol, owds, owrow ? owrow[i] : 0,
                         owrow ? owrow[i + 1] : 0);
        nw += wt;
      }
      wrow[i + 1] = static_cast<uint32_t>(wt);
    }
    P.nc = nc;
    P.nw = nw;
  };
  if (T == 1) {
    // one part: the list's own arrays
    RowPart P{std::move(col), std::move(ds), std::move(wcol), std::move(wds)};
    scan(0, n, P);
    col = std::move(P.col);
    ds = std::move(P.ds);
    wcol = std::move(P.wcol);
    wds = std::move(P.wds);
    col.resize(P.nc);   // (shrinking: the room is kept for the next build)
    ds.resize(P.nc);
    wcol.resize(P.nw);
    wds.resize(P.nw);
    for (size_t i = 0; i < n; ++i) {
      row[i + 1] += row[i];
      wrow[i + 1] += wrow[i];
    }
  } else {
    // thread t finds the rows of an even share of the grains, then copies
    // them to their place in the list and sums their counts (the parts
    // follow each other in slot order, so the list is the same for any
    // split; one in whole blocks, as team_first's, leaves the lower thread
    // up to a block more than its share)
    const auto first = [n, T](int t) {
      return n * static_cast<size_t>(t) / static_cast<size_t>(T);
    };
    s_parts.resize(static_cast<size_t>(T));
    pool->run([&](int t) { scan(first(t), first(t + 1), s_parts[static_cast<size_t>(t)]); });
    size_t m = 0, wm_total = 0;
    for (const RowPart& P : s_parts) {
      m += P.nc;
      wm_total += P.nw;
    }
    // (resize fills only what an array grows by; every entry is copied below)
    col.resize(m);
    ds.resize(m);
    wcol.resize(wm_total);
    wds.resize(wm_total);
    pool->run([&](int t) {
      size_t off = 0, woff = 0;
      for (int u = 0; u < t; ++u) {
        off += s_parts[static_cast<size_t>(u)].nc;
        woff += s_parts[static_cast<size_t>(u)].nw;
      }
      const RowPart& P = s_parts[static_cast<size_t>(t)];
      std::copy_n(P.col.data(), P.nc, col.data() + off);
      std::copy_n(P.ds.data(), P.nc, ds.data() + off);
      std::copy_n(P.wcol.data(), P.nw, wcol.data() + woff);
      std::copy_n(P.wds.data(), P.nw, wds.data() + woff);
      uint32_t r = static_cast<uint32_t>(off), wr = static_cast<uint32_t>(woff);
      for (size_t i = first(t), e = first(t + 1); i < e; ++i) {
        row[i + 1] = r += row[i + 1];
        wrow[i + 1] = wr += wrow[i + 1];
      }
    });
  }
  index_entries(g, pool, &g);   // and x_ref, y_ref
  ++builds;
}

void NeighborList::remove_slots(const std::vector<uint32_t>& gone, size_t n_before,
                                const Grains& g, ThreadPool* pool) {
  // old slot -> new slot, UINT32_MAX for the grains that leave
  auto& map = s_map;
  map.assign(n_before, 0);
  for (uint32_t s : gone) map[s] = UINT32_MAX;
  uint32_t next = 0;
  for (size_t i = 0; i < n_before; ++i)
    if (map[i] != UINT32_MAX) map[i] = next++;
  const size_t n = next;
  // compact both lists in place: rows keep their order, entries to leaving
  // grains are dropped, partners renumbered (the order within a row is kept,
  // and renumbering preserves it)
  uint32_t out = 0, wout = 0;
  uint32_t r0 = row[0], w0 = wrow[0];
  for (size_t i = 0; i < n_before; ++i) {
    const uint32_t r1 = row[i + 1], w1 = wrow[i + 1];
    if (map[i] != UINT32_MAX) {
      const uint32_t ni = map[i];
      row[ni] = out;
      for (uint32_t k = r0; k < r1; ++k) {
        const uint32_t j = map[col[k]];
        if (j == UINT32_MAX) continue;
        col[out] = j;
        ds[out] = ds[k];
        ++out;
      }
      wrow[ni] = wout;
      for (uint32_t k = w0; k < w1; ++k) {
        wcol[wout] = wcol[k];
        wds[wout] = wds[k];
        ++wout;
      }
    }
    r0 = r1;
    w0 = w1;
  }
  row[n] = out;
  wrow[n] = wout;
  row.resize(n + 1);
  wrow.resize(n + 1);
  col.resize(out);
  ds.resize(out);
  wcol.resize(wout);
  wds.resize(wout);
  index_entries(g, pool);
}

}  // namespace hopper

namespace hopper {

void NeighborList::index_entries(const Grains& g, ThreadPool* pool, Grains* refs) {
  const size_t n = row.empty() ? 0 : row.size() - 1;
  const size_t m = col.size();
  // (resize fills only what the arrays grow by; every entry is set below)
  owner.resize(m);
  m_eff.resize(m);
  R.resize(m);
  held.assign((m + 63) / 64, ~uint64_t{0});
  tpos.resize(m);
  wowner.resize(wcol.size());
  wm.resize(wcol.size());
  trow.resize(n + 1);   // (each thread clears its grains' counts)
  trow[0] = 0;
  s_fill.resize(n);
  block_first_row.assign(blocks_of(n), UINT32_MAX);
  first_row.resize(n);
  // on a team, thread t takes the grains of an even split (whole blocks,
  // team_first, where the force phase's split starts): their rows, and
  // their columns in the transposed index, whose entries are those of its
  // own rows and the few of lower threads' rows that reach into its grains
  // (spilled by those threads, in entry order); each column's entries stay
  // in increasing entry order, so that the index is the same for any split
  const int T = team_size(pool, n);
  s_spill.resize(static_cast<size_t>(T));
  s_count.assign(static_cast<size_t>(T), 0);
  s_reach.assign(static_cast<size_t>(T), 0);
  const auto on_team = [&](auto&& part) {
    if (T == 1) part(0);
    else pool->run([&](int t) { part(t); });
  };
  const uint32_t* __restrict pcol = col.data();
  const double* __restrict inv_m = g.inv_m.data();
  const double* __restrict d = g.d.data();
  uint32_t* __restrict ptrow = trow.data();
  // the rows' entries, and the columns' counts
  on_team([&](int t) {
    const size_t b = team_first(n, t, T), e = team_first(n, t + 1, T);
    std::vector<uint32_t>& spill = s_spill[static_cast<size_t>(t)];
    spill.clear();
    // (only this thread counts into its columns until the next phase)
    std::fill(ptrow + b + 1, ptrow + e + 1, 0u);
    uint32_t far = 0;   // (a row's partners increase: its last is its farthest)
    for (size_t i = b; i < e; ++i) {
      const double im = inv_m[i], ri = 0.5 * d[i];
      if (row[i + 1] > row[i]) far = std::max(far, pcol[row[i + 1] - 1] - static_cast<uint32_t>(i));
      for (uint32_t k = row[i]; k < row[i + 1]; ++k) {
        const uint32_t c = pcol[k];
        owner[k] = static_cast<uint32_t>(i);
        m_eff[k] = 1.0 / (im + inv_m[c]);
        R[k] = ri + 0.5 * d[c];
        if (!same_block(static_cast<uint32_t>(i), c)) {
          if (c < e) ++ptrow[c + 1];
          else spill.push_back(k);
        }
      }
      for (uint32_t k = wrow[i]; k < wrow[i + 1]; ++k) {
        wowner[k] = static_cast<uint32_t>(i);
        wm[k] = 1.0 / im;
      }
    }
    s_reach[static_cast<size_t>(t)] = far;
    if (refs != nullptr) {
      std::copy(refs->x.begin() + b, refs->x.begin() + e, refs->x_ref.begin() + b);
      std::copy(refs->y.begin() + b, refs->y.begin() + e, refs->y_ref.begin() + b);
    }
  });
  // the lower threads' entries into these columns, and the counts summed
  // over the thread's columns
  on_team([&](int t) {
    const size_t b = team_first(n, t, T), e = team_first(n, t + 1, T);
    for (int u = 0; u < t; ++u)
      for (uint32_t k : s_spill[static_cast<size_t>(u)])
        if (pcol[k] >= b && pcol[k] < e) ++ptrow[pcol[k] + 1];
    uint32_t sum = 0;
    for (size_t i = b; i < e; ++i) ptrow[i + 1] = sum += ptrow[i + 1];
    s_count[static_cast<size_t>(t)] = sum;
  });
  reach = 0;
  for (uint32_t r : s_reach) reach = std::max(reach, r);
  uint32_t total = 0;
  for (uint32_t c : s_count) total += c;
  tk.resize(total);
  tf.resize(2 * static_cast<size_t>(total));
  tt.resize(total);
  // each thread's columns after those of the threads before it; the
  // entries of each column in increasing entry order: the lower threads'
  // first (their rows come first), then its own rows'
  on_team([&](int t) {
    const size_t b = team_first(n, t, T), e = team_first(n, t + 1, T);
    uint32_t offset = 0;
    for (int u = 0; u < t; ++u) offset += s_count[static_cast<size_t>(u)];
    for (size_t i = b; i < e; ++i) ptrow[i + 1] += offset;
    // (ptrow[b] is offset: the last of the thread before, or 0)
    uint32_t* __restrict fill = s_fill.data();
    for (size_t i = b; i < e; ++i) fill[i] = i == b ? offset : ptrow[i];
    uint32_t* __restrict ptk = tk.data();
    uint32_t* __restrict ptpos = tpos.data();
    const auto place = [&](uint32_t k) {
      const uint32_t q = fill[pcol[k]]++;
      ptk[q] = k;
      ptpos[k] = q;
    };
    for (int u = 0; u < t; ++u)
      for (uint32_t k : s_spill[static_cast<size_t>(u)])
        if (pcol[k] >= b && pcol[k] < e) place(k);
    for (uint32_t k = row[b]; k < row[e]; ++k)
      if (!same_block(owner[k], pcol[k]) && pcol[k] < e) place(k);
    // the forces by place of the thread's columns, cleared
    const size_t q0 = offset, q1 = offset + s_count[static_cast<size_t>(t)];
    std::fill(tf.begin() + static_cast<std::ptrdiff_t>(2 * q0),
              tf.begin() + static_cast<std::ptrdiff_t>(2 * q1), 0.0);
    std::fill(tt.begin() + static_cast<std::ptrdiff_t>(q0),
              tt.begin() + static_cast<std::ptrdiff_t>(q1), 0.0);
    for (size_t j = b; j < e; ++j) {
      const uint32_t first = j == b ? offset : ptrow[j];
      first_row[j] = first < ptrow[j + 1] ? owner[ptk[first]] : UINT32_MAX;
      uint32_t& f = block_first_row[j >> kBlockShift];
      f = std::min(f, first_row[j]);
    }
  });
}

}  // namespace hopper
