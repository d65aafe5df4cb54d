#include "engine/simulation.h"

#include "engine/contact_batch.h"
#include "engine/integrate.h"
#include "engine/team_split.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "engine/contact_law.h"
#include "engine/fill.h"
#include "engine/pair_scan.h"
#include "engine/param_table.h"
#include "engine/rng.h"

namespace hopper {

namespace {
constexpr double kPi = 3.14159265358979323846;
// a re-sort of the grains by cell every this many list builds keeps
// neighbours close in memory
constexpr int64_t kSortEvery = 8;

ContactCoeffs coeffs_of(const Params& p) {
  ContactCoeffs c;
  c.Y = p.contact.Y_g_s2;
  c.gamma = p.contact.gamma_hz;
  c.gamma_s = p.contact.gamma_s_hz;
  c.k_s = p.contact.k_s_g_s2;
  c.mu = p.contact.mu;
  c.dt = p.run.dt_s;
  c.clamp = p.contact.clamp_normal;
  return c;
}

template <class V>
void apply_order(V& v, const std::vector<uint32_t>& order, V& tmp) {
  tmp.resize(order.size());
  for (size_t i = 0; i < order.size(); ++i) tmp[i] = v[order[i]];
  v.swap(tmp);
}

void hash_bytes(uint64_t& h, const void* data, size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
}
}  // namespace

double collision_time_s(const ContactParams& c, double m_eff) {
  double w2 = c.Y_g_s2 / m_eff - 0.25 * c.gamma_hz * c.gamma_hz;
  if (w2 <= 0) return std::numeric_limits<double>::quiet_NaN();
  return kPi / std::sqrt(w2);
}

TimeStepCheck check_time_step(const Params& p, double m_min) {
  TimeStepCheck r{};
  r.dt_s = p.run.dt_s;
  // the shortest collision is between the two lightest grains
  const double m_eff = 0.5 * m_min;
  r.t_c_s = collision_time_s(p.contact, m_eff);
  double tc = r.t_c_s;
  if (std::isnan(tc)) tc = kPi / std::sqrt(p.contact.Y_g_s2 / m_eff);  // overdamped: 1/ω0 scale
  // the tangential spring, when stiff, oscillates too
  if (p.contact.k_s_g_s2 > 0) tc = std::min(tc, kPi / std::sqrt(p.contact.k_s_g_s2 / m_eff));
  r.t_c_s = tc;
  r.warn = r.dt_s > tc / 20.0;
  r.refuse = r.dt_s > tc / 5.0;
  std::ostringstream m;
  m << "run.dt_s = " << r.dt_s << " s against the collision time t_c = " << tc
    << " s of the lightest grains (m_eff = " << m_eff << " g, contact.Y_g_s2 = "
    << p.contact.Y_g_s2 << ", contact.gamma_hz = " << p.contact.gamma_hz << "): ";
  if (r.refuse)
    m << "above t_c/5 = " << tc / 5 << " s, unstable; allowed: dt_s <= " << tc / 5 << " s";
  else if (r.warn)
    m << "above t_c/20 = " << tc / 20 << " s; results may be inaccurate";
  else
    m << "fine (t_c/dt = " << tc / r.dt_s << ")";
  r.message = m.str();
  return r;
}

Simulation::Simulation(const Params& p) : p_(effective_params(p)) {
  validate(p);
  hopper_ = HopperWalls(p_);
  shape_ = target_ = hopper_.shape_from(p_);
  hopper_.layout(shape_, w_);
  random_fill(p_, hopper_, shape_, w_, g_);
  gx_ = 0;
  gy_ = -p_.run.gravity_cm_s2;
  y_remove_ = -p_.run.remove_below_d0 * p_.d0_cm();
  hopper_scene_ = true;
  outflow_enabled_ = true;
  init_common();
}

Simulation::Simulation(const Params& p, const Scene& scene) : p_(effective_params(p)) {
  validate(p);
  resize_grains(g_, scene.grains.size());
  for (size_t i = 0; i < scene.grains.size(); ++i) {
    const auto& s = scene.grains[i];
    g_.x[i] = s.x;
    g_.y[i] = s.y;
    g_.vx[i] = s.vx;
    g_.vy[i] = s.vy;
    g_.d[i] = s.d;
    g_.omega[i] = s.omega;
    g_.layer[i] = static_cast<float>(s.y);
  }
  set_mass_properties(p_, g_);
  for (size_t k = 0; k < scene.walls.size(); ++k) {
    w_.x.push_back(scene.walls[k].x);
    w_.y.push_back(scene.walls[k].y);
    w_.d.push_back(scene.walls[k].d);
    w_.id.push_back(static_cast<uint32_t>(k));
  }
  gx_ = scene.gravity_x;
  gy_ = scene.gravity_y;
  outflow_enabled_ = scene.outflow;
  y_remove_ = scene.y_remove_cm;
  hopper_scene_ = false;
  init_common();
}

Simulation::~Simulation() = default;

void Simulation::init_common() {
  total_ = static_cast<int64_t>(g_.size());
  double m_min = std::numeric_limits<double>::infinity(), d_max = 0, dw_max = 0;
  for (size_t i = 0; i < g_.size(); ++i) {
    m_min = std::min(m_min, g_.m[i]);
    d_max = std::max(d_max, g_.d[i]);
  }
  for (double d : w_.d) dw_max = std::max(dw_max, d);
  if (g_.size() == 0) m_min = p_.particles.density_g_cm3 * kPi / 6.0 * std::pow(p_.d0_cm(), 3);
  dt_check_ = check_time_step(p_, m_min);
  if (dt_check_.refuse) throw ParamError(dt_check_.message);

  wvx_.assign(w_.size(), 0.0);
  wvy_.assign(w_.size(), 0.0);
  skin_ = p_.run.skin_d0 * p_.d0_cm();
  // gate grains can grow to the wall size, and changing r grows wall grains
  dw_max = std::max(dw_max, p_.hopper.wall_d0 * p_.d0_cm());
  const double cell = std::max(d_max, 0.5 * (d_max + dw_max)) + skin_;
  double x_lo = -1, x_hi = 1, y_lo = -1, y_hi = 1;
  if (hopper_scene_) {
    double W = hopper_.width_cm(), H = hopper_.height_cm();
    x_lo = -0.5 * W - 2 * dw_max;
    x_hi = 0.5 * W + 2 * dw_max;
    y_lo = y_remove_ - d_max;
    y_hi = H + 2 * d_max;
  } else {
    bool first = true;
    auto take = [&](double x, double y) {
      if (first) {
        x_lo = x_hi = x;
        y_lo = y_hi = y;
        first = false;
      }
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    };
    for (size_t i = 0; i < g_.size(); ++i) take(g_.x[i], g_.y[i]);
    for (size_t k = 0; k < w_.size(); ++k) take(w_.x[k], w_.y[k]);
    x_lo -= cell;
    x_hi += cell;
    y_lo -= cell;
    y_hi += cell;
  }
  nl_.set_grid(x_lo, x_hi, y_lo, y_hi, cell);
  pool_ = std::make_unique<ThreadPool>(static_cast<int>(p_.run.threads));
  drift_.assign(static_cast<size_t>(pool_->size()), DriftSlot{});
  need_rebuild_ = true;
  // the first build sorts the grains by cell: a fill places them in random
  // order, and a large hopper in random order misses the caches at every
  // neighbour
  rebuilds_since_sort_ = kSortEvery - 1;
  rebuild();
  // accelerations of the initial state, so that the first half kick has them
  const size_t n = g_.size();
  row_tq_.resize(n);
  col_fx_.resize(n);
  col_fy_.resize(n);
  col_tq_.resize(n);
  forces_and_kick(0.0);
}

// ---------------------------------------------------------------------------
// live changes

void Simulation::set(std::string_view key, double value) {
  wave_figures_fresh_ = false;
  const FieldSpec* f = find_field(key);
  if (!f) {
    throw ParamError("unknown parameter '" + std::string(key) + "'; did you mean '" +
                     closest_key(key) + "'?");
  }
  if (!f->live) {
    throw ParamError(std::string(f->key) +
                     " cannot change while the simulation runs (set it in the preset)");
  }
  if (std::string_view(f->key) == "hopper.gate_closed") {
    set_gate(value != 0);
    return;
  }
  // under the fast classroom mode the engine runs on softened contacts: a
  // live value given in the model's units is softened the same way
  const std::string_view key_name = f->key;
  const double scale = p_.run.stiffness_scale;
  if (scale != 1.0) {
    if (key_name == "contact.gamma_hz" || key_name == "contact.gamma_s_hz") value *= std::sqrt(scale);
    if (key_name == "contact.k_s_g_s2") value *= scale;
  }
  Params before = p_;
  set_field_real(p_, *f, value);
  try {
    if (hopper_scene_) {
      double W = hopper_.width_cm() / p_.d0_cm();
      if (p_.hopper.outlet_d0 + 2 * p_.hopper.wall_d0 > W) {
        std::ostringstream m;
        m << "hopper.outlet_d0 = " << p_.hopper.outlet_d0
          << " d0 does not fit the container; allowed: [1, " << W - 2 * p_.hopper.wall_d0
          << "] d0";
        throw ParamError(m.str());
      }
    }
    double m_min = std::numeric_limits<double>::infinity();
    for (double m : g_.m) m_min = std::min(m_min, m);
    if (g_.size() > 0) {
      TimeStepCheck c = check_time_step(p_, m_min);
      if (c.refuse) throw ParamError(c.message);
      dt_check_ = c;
    }
  } catch (...) {
    p_ = before;
    throw;
  }
  const std::string_view k = f->key;
  if (k.substr(0, 7) == "hopper.") {
    double gate = target_.gate;
    target_ = hopper_.shape_from(p_);
    target_.gate = gate;
    walls_moving_ = true;
  } else if (k == "run.gravity_cm_s2") {
    if (hopper_scene_) gy_ = -p_.run.gravity_cm_s2;
  }
}

void Simulation::set(std::string_view key, std::string_view text) {
  wave_figures_fresh_ = false;
  const FieldSpec* f = find_field(key);
  if (!f) {
    throw ParamError("unknown parameter '" + std::string(key) + "'; did you mean '" +
                     closest_key(key) + "'?");
  }
  Params tmp = p_;
  set_field(tmp, *f, text);
  set(key, field_value(tmp, *f));
}

void Simulation::set_gate(bool closed) {
  p_.hopper.gate_closed = closed;
  if (!hopper_scene_) return;
  if (closed) {
    if (target_.gate == 1.0) return;
    target_.gate = 1.0;
    if (shape_.gate == 0.0) {
      // the gate grains appear at once beneath the walls, outside the
      // hopper, and slide in from there at the wall speed
      invalidate();
      shape_.gate = 1e-9;
      hopper_.layout(shape_, w_);
      wvx_.assign(w_.size(), 0.0);
      wvy_.assign(w_.size(), 0.0);
    }
    walls_moving_ = true;
  } else {
    if (shape_.gate == 0.0 && target_.gate == 0.0) return;
    target_.gate = 0.0;
    shape_.gate = 0.0;
    walls_moving_ = true;
  }
}

// ---------------------------------------------------------------------------
// walls

void Simulation::advance_walls() {
  if (!walls_moving_) return;
  static thread_local WallGrains target_layout, next;
  hopper_.layout(target_, target_layout);
  // the largest wall-grain move (position plus radius change) between two
  // layouts; grains new in `b` (the gate's, beneath the walls, and those at
  // the top of a lengthening wall) appear away from the material
  auto largest_move = [](const WallGrains& a, const WallGrains& b) {
    double m = 0;
    size_t i = 0, j = 0;
    while (j < b.size()) {
      if (i < a.size() && a.id[i] == b.id[j]) {
        double dx = b.x[j] - a.x[i], dy = b.y[j] - a.y[i];
        m = std::max(m, std::sqrt(dx * dx + dy * dy) + 0.5 * std::fabs(b.d[j] - a.d[i]));
        ++i;
        ++j;
      } else if (i < a.size() && a.id[i] < b.id[j]) {
        ++i;
      } else {
        ++j;
      }
    }
    return m;
  };
  const double dt = p_.run.dt_s;
  const double limit = p_.run.wall_speed_cm_s * dt;
  const double full = largest_move(w_, target_layout);
  WallShape s;
  if (full <= limit) {
    s = target_;
    walls_moving_ = false;
  } else {
    const double lam = limit / full;
    s.theta_deg = shape_.theta_deg + lam * (target_.theta_deg - shape_.theta_deg);
    s.outlet_cm = shape_.outlet_cm + lam * (target_.outlet_cm - shape_.outlet_cm);
    s.roughness = shape_.roughness + lam * (target_.roughness - shape_.roughness);
    s.gate = shape_.gate + lam * (target_.gate - shape_.gate);
  }
  hopper_.layout(s, next);
  // velocities of the grains that stay; new grains appear at rest
  bool same_ids = next.id == w_.id;
  std::vector<double> vx(next.size(), 0.0), vy(next.size(), 0.0);
  {
    size_t i = 0, j = 0;
    while (i < w_.size() && j < next.size()) {
      if (w_.id[i] == next.id[j]) {
        vx[j] = (next.x[j] - w_.x[i]) / dt;
        vy[j] = (next.y[j] - w_.y[i]) / dt;
        ++i;
        ++j;
      } else if (w_.id[i] < next.id[j]) {
        ++i;
      } else {
        ++j;
      }
    }
  }
  const double moved = largest_move(w_, next);
  if (!same_ids) invalidate();  // wall indices change: keep the springs by wall id
  shape_ = s;
  std::swap(w_, next);
  wvx_.swap(vx);
  wvy_.swap(vy);
  wall_disp_ += moved;
}

// ---------------------------------------------------------------------------
// the list

void Simulation::permute(const std::vector<uint32_t>& order) {
  wave_figures_fresh_ = false;
  // the arrays are reordered one by one; on a team, each thread takes every
  // T-th of them
  BigVector<double>* const dv[] = {&g_.x,  &g_.y,     &g_.vx,    &g_.vy,    &g_.ax,
                                   &g_.ay, &g_.omega, &g_.alpha, &g_.d,     &g_.m,
                                   &g_.inv_m, &g_.inv_I, &g_.x_ref, &g_.y_ref};
  constexpr size_t kArrays = std::size(dv) + 2;   // and layer, id
  const int T = NeighborList::team_size(team_now_ ? pool_.get() : nullptr, order.size());
  const auto part = [&](int t) {
    BigVector<double> tmp;
    for (size_t a = static_cast<size_t>(t); a < kArrays; a += static_cast<size_t>(T)) {
      if (a < std::size(dv)) {
        apply_order(*dv[a], order, tmp);
      } else if (a == std::size(dv)) {
        BigVector<float> tf;
        apply_order(g_.layer, order, tf);
      } else {
        BigVector<uint32_t> tu;
        apply_order(g_.id, order, tu);
      }
    }
  };
  if (T == 1) part(0);
  else pool_->run(part);
}

void Simulation::invalidate() {
  // the springs are saved by grain and wall ids before the slots or the wall
  // indices change, and restored by the next build
  if (!history_saved_) {
    nl_.save_history(g_, w_);
    history_saved_ = true;
  }
  need_rebuild_ = true;
}

void Simulation::rebuild() {
  wave_figures_fresh_ = false;
  // the springs go over by slot while the list is in the grains' slots and
  // the walls' indices (nothing was invalidated, no sort now), else by ids
  const bool sort = ++rebuilds_since_sort_ >= kSortEvery;
  const bool by_slot = !history_saved_ && !sort;
  if (!history_saved_ && sort) nl_.save_history(g_, w_);   // a sort moves the slots
  if (sort) {
    rebuilds_since_sort_ = 0;
    nl_.bin(g_, team_now_ ? pool_.get() : nullptr);
    permute(nl_.order);
  }
  nl_.build(g_, w_, skin_, static_cast<uint32_t>(std::max<int64_t>(total_, 1) - 1), by_slot,
            team_now_ ? pool_.get() : nullptr);
  wall_disp_ = 0;
  need_rebuild_ = false;
  history_saved_ = false;
}

// ---------------------------------------------------------------------------
// forces

void Simulation::compute_forces(size_t begin, size_t end) {
  compute_forces_then(begin, end, nullptr, nullptr, [](size_t, size_t) {});
}

template <class After>
void Simulation::compute_forces_then(size_t begin, size_t end, double* sums_x, double* sums_y,
                                     After&& after) {
  const StateView s = state_view();
  if (sums_x != nullptr) {
    if (p_.contact.rotation) {
      compute_forces_impl<true, true, false>(begin, end, sums_x, sums_y, s, after, nullptr);
    } else {
      compute_forces_impl<false, true, false>(begin, end, sums_x, sums_y, s, after, nullptr);
    }
  } else if (p_.contact.rotation) {
    compute_forces_impl<true, false, false>(begin, end, nullptr, nullptr, s, after, nullptr);
  } else {
    compute_forces_impl<false, false, false>(begin, end, nullptr, nullptr, s, after, nullptr);
  }
}

void Simulation::compute_forces_cross(int t, size_t b, size_t e, const StateView& s) {
  const auto none = [](size_t, size_t) {};
  CrossEntries& cr = cross_[static_cast<size_t>(t)];
  if (p_.contact.rotation) {
    cross_forces<true, false>(cr, s);
    compute_forces_impl<true, false, true>(b, e, nullptr, nullptr, s, none, &cr);
  } else {
    cross_forces<false, false>(cr, s);
    compute_forces_impl<false, false, true>(b, e, nullptr, nullptr, s, none, &cr);
  }
}

void Simulation::find_cross(int t, size_t b, size_t e) {
  CrossEntries& c = cross_[static_cast<size_t>(t)];
  for (auto* v : {&c.k, &c.same_k}) v->clear();
  for (auto* v : {&c.ds, &c.same_ds}) v->clear();
  if (b >= e) return;
  const NeighborList& L = nl_;
  const uint32_t* owner = L.owner.data();
  const uint32_t* col = L.col.data();
  const uint32_t* trow = L.trow.data();
  const uint32_t* tk = L.tk.data();
  const uint32_t* first_row = L.first_row.data();
  const double* ds = L.ds.data();
  constexpr size_t kB = NeighborList::kBlock;
  // across blocks: the columns of [b, e) whose first entries are of rows
  // before b, in the blocks that have such columns (a column's entries in
  // the transposed index are in entry order, those of rows before b
  // first): each partner's entries in entry order, as the force phase
  // adds them
  for (size_t blk = b / kB; blk * kB < e; ++blk) {
    if (L.block_first_row[blk] >= b) continue;
    for (size_t j = std::max(b, blk * kB), j_end = std::min(e, (blk + 1) * kB); j < j_end; ++j) {
      if (first_row[j] >= b) continue;
      for (uint32_t q = trow[j]; q < trow[j + 1] && owner[tk[q]] < b; ++q) {
        c.k.push_back(tk[q]);
        c.ds.push_back(ds[tk[q]]);
      }
    }
  }
  // within the cut's block: the rows of its grains before b
  const size_t b0 = b / kB * kB;
  for (uint32_t k = L.row[b0], k_end = L.row[b]; k < k_end; ++k)
    if (col[k] >= b && col[k] < e && NeighborList::same_block(owner[k], col[k])) {
      c.same_k.push_back(k);
      c.same_ds.push_back(ds[k]);
    }
}

template <bool kRotation, bool kSame>
void Simulation::cross_forces(CrossEntries& cr, const StateView& s) {
  const ContactCoeffs c = coeffs_of(p_).with_inverses();
  const NeighborList& L = nl_;
  const double* __restrict x = s.x;
  const double* __restrict y = s.y;
  const double* __restrict vx = s.vx;
  const double* __restrict vy = s.vy;
  const double* __restrict om = s.omega;
  const double* __restrict d = g_.d.data();
  // the partner's sums as the rows' thread adds to them: of the same block,
  // the grain's own (with its wall forces and row), else its column sums
  double* __restrict sx = kSame ? g_.ax.data() : col_fx_.data();
  double* __restrict sy = kSame ? g_.ay.data() : col_fy_.data();
  double* __restrict stq = kSame ? row_tq_.data() : col_tq_.data();
  const std::vector<uint32_t>& ks = kSame ? cr.same_k : cr.k;
  std::vector<double>& dss = kSame ? cr.same_ds : cr.ds;
  for (size_t q = 0; q < ks.size(); ++q) {
    const uint32_t k = ks[q], i = L.owner[k], j = L.col[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], R = L.R[k];
    // the scan's test (pair_scan.h): apart, no force and the spring reset
    if (dx * dx + dy * dy >= R * R) {
      dss[q] = 0.0;
      continue;
    }
    const double spin = kRotation ? om[i] * (0.5 * d[i]) + om[j] * (0.5 * d[j]) : 0.0;
    double fx, fy, ft;
    contact_force(dx, dy, vx[i] - vx[j], vy[i] - vy[j], R, L.m_eff[k], spin, c, dss[q], fx, fy,
                  ft);
    sx[j] -= fx;
    sy[j] -= fy;
    if (kRotation) stq[j] += ft;
  }
}

template <bool kRotation, bool kSums, bool kCross, class After>
void Simulation::compute_forces_impl(size_t begin, size_t end, double* sums_x, double* sums_y,
                                     const StateView& st, After&& after, CrossEntries* cross) {
  const ContactCoeffs c = coeffs_of(p_).with_inverses();
  NeighborList& L = nl_;
  // local restrict pointers: the pair outputs never alias the grain inputs
  const double* __restrict x = st.x;
  const double* __restrict y = st.y;
  const double* __restrict vx = st.vx;
  const double* __restrict vy = st.vy;
  const double* __restrict d = g_.d.data();
  const double* __restrict om = st.omega;
  const uint32_t* __restrict owner = L.owner.data();
  const double* __restrict pm = L.m_eff.data();
  const double* __restrict pR = L.R.data();
  const double* __restrict wm = L.wm.data();
  const uint32_t* __restrict col = L.col.data();
  const uint32_t* __restrict first_row = L.first_row.data();
  const uint32_t* __restrict wowner = L.wowner.data();
  const uint32_t* __restrict wcol = L.wcol.data();
  const double* __restrict wx = w_.x.data();
  const double* __restrict wy = w_.y.data();
  const double* __restrict wd = w_.d.data();
  const double* __restrict wvx = wvx_.data();
  const double* __restrict wvy = wvy_.data();
  // the force sums: grain i's at ax[i], ay[i], or with kSums at
  // sums_x[i - group], sums_y[i - group] (group: the first grain of the
  // grains after() takes next)
  double* __restrict ax = kSums ? sums_x : g_.ax.data();
  double* __restrict ay = kSums ? sums_y : g_.ay.data();
  size_t group = begin;
  const auto at = [&group](size_t i) { return kSums ? i - group : i; };
  double* __restrict alpha = g_.alpha.data();
  double* __restrict pds = L.ds.data();
  // (in a wave, every row is the thread's, as in its one-pass batch)
  const size_t rows_b = wave_pass_ ? 0 : begin, rows_e = wave_pass_ ? g_.size() : end;
  const HeldBits held{L.held.data(), L.row[rows_b], L.row[rows_e]};
  const uint32_t* __restrict tpos = L.tpos.data();
  double* __restrict tf = L.tf.data();
  double* __restrict tt = L.tt.data();
  double* __restrict wds = L.wds.data();
  double* __restrict rtq = row_tq_.data();
  // (with the scratch sums of one thread's batch, the column sums may be
  // in the ring: grain j's at j & cmask)
  const bool ring = kSums && col_ring_mask_ != 0;
  double* __restrict cfx = ring ? ring_fx_.data() : col_fx_.data();
  double* __restrict cfy = ring ? ring_fy_.data() : col_fy_.data();
  const size_t cmask = ring ? col_ring_mask_ : ~size_t{0};
  double* __restrict ctq = col_tq_.data();

  // Most listed pairs do not touch (the list holds every pair within the
  // skin, and these stiff grains touch briefly). So the entries are scanned
  // in chunks for the touching pairs, tested as the law tests "apart" (the
  // same operations: a pair taken is one the law sees touching; the grain
  // pairs eight at a time where the processor can, pair_scan.h); an entry
  // apart gets the law's result for it at once (no force, spring reset),
  // and the touching ones are collected, in entry order and with their
  // springs, into batches of kContactBatch for the law (contact_batch.h).
  constexpr size_t kChunk = 256;
  ContactBatch b;
  alignas(64) double fx[kContactBatch], fy[kContactBatch], ft[kContactBatch];
  alignas(64) double bR[kContactBatch], bm[kContactBatch];
  uint32_t sel[kContactBatch + kChunk];            // touching entries waiting for a batch
  alignas(64) double sds[kContactBatch + kChunk];  // and their springs
  size_t waiting = 0;
  // after a chunk's scan has appended its n touching entries (and their
  // springs) to the waiting ones: the full batches go to `batch`, the rest
  // waits for the next chunk
  const auto collect = [&](size_t n, auto&& batch) {
    waiting += n;
    size_t done = 0;
    for (; waiting - done >= kContactBatch; done += kContactBatch) batch(done, kContactBatch);
    for (size_t q = done; q < waiting; ++q) {
      sel[q - done] = sel[q];
      sds[q - done] = sds[q];
    }
    waiting -= done;
  };

  // Block by block (a block's sums start at +0 and take only its own
  // grains' walls and pairs: zeroed as they are reached, they are still in
  // the cache when the forces come in), the wall contacts first: the wall
  // grain has infinite mass, m_eff = m_i;
  // their forces go straight to the grain, summed in entry order (ax, ay
  // hold the grain's force, alpha its wall torque, rtq the F_t of its row,
  // until the gather phase adds the column and turns them into
  // accelerations; the pairs apart add nothing: each sum begins at +0.0,
  // which adding ±0.0 leaves as it is)
  const auto wall_batch = [&](size_t from, size_t m) {
    const uint32_t* e = sel + from;
    double* s = sds + from;
    for (size_t q = 0; q < m; ++q) {
      const uint32_t i = wowner[e[q]], w = wcol[e[q]];
      const double ri = 0.5 * d[i];
      b.dx[q] = wx[w] - x[i];
      b.dy[q] = wy[w] - y[i];
      b.dvx[q] = vx[i] - wvx[w];
      b.dvy[q] = vy[i] - wvy[w];
      if (kRotation) b.spin[q] = om[i] * ri;
      bR[q] = ri + 0.5 * wd[w];
      bm[q] = wm[e[q]];
    }
    contact_forces_batch(b, bR, bm, m, kRotation, c, s, fx, fy, ft);
    for (size_t q = 0; q < m; ++q) {
      const uint32_t i = wowner[e[q]];
      wds[e[q]] = s[q];
      ax[at(i)] += fx[q];
      ay[at(i)] += fy[q];
      if (kRotation) alpha[i] += ft[q];
    }
  };
  // then the grain pairs of the block's rows: each touching pair's force
  // added to the row grain's sums, after its wall forces, in entry order,
  // and subtracted from the partner's there too when it is of the same
  // block; across blocks, subtracted from the partner's column sums (a
  // sum apart from ax, ay, in entry order), or, where the partner's column
  // takes entries from another thread's rows, left at the entry's place in
  // the transposed index for the partner's gather, which sums its column's
  // places in entry order: the same sum either way, for any split of the
  // blocks
  const auto pair_batch = [&](size_t from, size_t m) {
    const uint32_t* e = sel + from;
    double* s = sds + from;
    for (size_t q = 0; q < m; ++q) {
      const uint32_t i = owner[e[q]], j = col[e[q]];
      b.dx[q] = x[j] - x[i];
      b.dy[q] = y[j] - y[i];
      b.dvx[q] = vx[i] - vx[j];
      b.dvy[q] = vy[i] - vy[j];
      if (kRotation) b.spin[q] = om[i] * (0.5 * d[i]) + om[j] * (0.5 * d[j]);
      bR[q] = pR[e[q]];
      bm[q] = pm[e[q]];
    }
    contact_forces_batch(b, bR, bm, m, kRotation, c, s, fx, fy, ft);
    // (without a branch: what a pair does not write goes to a sink)
    double sink_x = 0, sink_y = 0, sink_t = 0, sink_f[2] = {0, 0};
    for (size_t q = 0; q < m; ++q) {
      const uint32_t k = e[q], i = owner[k], j = col[k];
      const bool same = NeighborList::same_block(i, j);
      // (kCross: a partner of a later thread takes the pair itself)
      const bool away = kCross ? j >= end : !same && (j >= rows_e || first_row[j] < rows_b);
      pds[k] = s[q];
      ax[at(i)] += fx[q];
      ay[at(i)] += fy[q];
      if (kRotation) rtq[i] += ft[q];
      *(away ? &sink_x : same ? ax + at(j) : cfx + (j & cmask)) -= fx[q];
      *(away ? &sink_y : same ? ay + at(j) : cfy + (j & cmask)) -= fy[q];
      if (kRotation) *(away ? &sink_t : same ? rtq + j : ctq + j) += ft[q];
      if (!kCross) {
        double* const f = away ? tf + 2 * static_cast<size_t>(tpos[k]) : sink_f;
        f[0] = fx[q];
        f[1] = fy[q];
        if (kRotation) *(away ? tt + tpos[k] : &sink_t) = ft[q];
      }
    }
  };
  // (a team's batch may cut within a block: the thread's first and last
  // blocks are then parts of blocks)
  const size_t n_all = g_.size();
  for (size_t bb = begin; bb < end;) {
    const size_t be = std::min(end, (bb | (NeighborList::kBlock - 1)) + 1);
    // (a large hopper's one-thread batch, where the ring is: the positions
    // of the block's grains one range of kFuseGrains further on fetched
    // now, a line at a time, so that the scan of that range, which loads
    // its rows' and partners' positions out of slot order where the
    // processor's prefetchers see no stream, finds them in the cache)
    if (ring && be + kFuseGrains <= n_all)
      for (size_t i = bb + kFuseGrains; i < be + kFuseGrains; i += 8) {
        __builtin_prefetch(x + i);
        __builtin_prefetch(y + i);
      }
    for (size_t i = bb; i < be; ++i) ax[at(i)] = ay[at(i)] = 0.0;
    if (kRotation)
      for (size_t i = bb; i < be; ++i) alpha[i] = rtq[i] = 0.0;
    const size_t w_end = L.wrow[be];
    for (size_t k0 = L.wrow[bb]; k0 < w_end; k0 += kChunk) {
      const size_t n = std::min(kChunk, w_end - k0);
      uint32_t* __restrict e = sel + waiting;
      double* __restrict es = sds + waiting;
      size_t t = 0;
      for (size_t q = 0; q < n; ++q) {
        const uint32_t k = static_cast<uint32_t>(k0 + q), i = wowner[k], w = wcol[k];
        const double dx = wx[w] - x[i], dy = wy[w] - y[i], R = 0.5 * d[i] + 0.5 * wd[w];
        e[t] = k;
        es[t] = wds[k];
        t += !(dx * dx + dy * dy >= R * R);
      }
      for (size_t q = 0; q < n; ++q) wds[k0 + q] = 0.0;
      collect(t, wall_batch);
    }
    if (waiting > 0) wall_batch(0, waiting);
    waiting = 0;
    if (kRotation)
      for (size_t i = bb; i < be; ++i) alpha[i] = 0.5 * d[i] * alpha[i];
    // the pairs of the block's rows before the cut, another thread's, with
    // the grains after it: first, as those rows come first
    if (kCross && bb == begin) cross_forces<kRotation, true>(*cross, st);

    // (in chunks that end at multiples of 64 entries but the block's last,
    // so that only a block's first and last words of held bits are the
    // scan's in part; the thread alone scans its rows' entries)
    const size_t k_end = L.row[be];
    for (size_t k0 = L.row[bb]; k0 < k_end;) {
      const size_t k1 = std::min(k_end, (k0 & ~size_t{63}) + kChunk);
      collect(scan_touching(g_.size(), k0, k1 - k0, owner, col, x, y, pR, pds, held, sel + waiting,
                            sds + waiting),
              pair_batch);
      k0 = k1;
    }
    if (waiting > 0) pair_batch(0, waiting);
    waiting = 0;
    if (be == end || be - group == kFuseGrains) {
      after(group, be);
      group = be;
    }
    bb = be;
  }
}

double Simulation::gather_kick_to(size_t b, size_t e, double half, const StateView& s,
                                  const StateView& d, int64_t* drift_below,
                                  double* drift_max_abs) {
  double* cfx = col_fx_.data();
  double* cfy = col_fy_.data();
  double* ax = g_.ax.data();
  double* ay = g_.ay.data();
  const double* inv_m = g_.inv_m.data();
  const double dt = p_.run.dt_s;
  double mx = 0.0;
  if (drift_below == nullptr) {
    gather_kick_to_range(b, e, half, gx_, gy_, ax, ay, cfx, cfy, inv_m, s.vx, s.vy, s.x, s.y, d.vx,
                         d.vy, d.x, d.y);
  } else if (drift_max_abs != nullptr) {
    mx = gather_kick_drift_speed_to_range(b, e, dt, gx_, gy_, ax, ay, cfx, cfy, inv_m, s.vx, s.vy,
                                          s.x, s.y, d.vx, d.vy, d.x, d.y, y_remove_, drift_below,
                                          drift_max_abs);
  } else {
    mx = gather_kick_drift_to_range(b, e, dt, gx_, gy_, ax, ay, cfx, cfy, inv_m, s.vx, s.vy, s.x,
                                    s.y, d.vx, d.vy, d.x, d.y, g_.x_ref.data(), g_.y_ref.data(),
                                    y_remove_, drift_below);
  }
  if (p_.contact.rotation) {
    spin_kick_to_range(b, e, half, row_tq_.data(), col_tq_.data(), g_.d.data(), g_.inv_I.data(),
                       g_.alpha.data(), s.omega, d.omega, drift_below != nullptr);
  }
  return mx;
}

void Simulation::forces_and_kick(double half) {
  compute_forces_then(0, g_.size(), nullptr, nullptr,
                      [&](size_t b, size_t e) { gather_and_kick(b, e, half, 0); });
}

double Simulation::kick_drift(size_t b, size_t e, int64_t* below) {
  const double mx = kick_drift_range(b, e, p_.run.dt_s, g_.x.data(), g_.y.data(), g_.vx.data(),
                                     g_.vy.data(), g_.ax.data(), g_.ay.data(), g_.x_ref.data(),
                                     g_.y_ref.data(), y_remove_, below);
  if (p_.contact.rotation) {
    const double half = 0.5 * p_.run.dt_s;
    for (size_t i = b; i < e; ++i) g_.omega[i] += half * g_.alpha[i];
  }
  return mx;
}

double Simulation::gather_and_kick(size_t b, size_t e, double half, size_t rows_from,
                                   int64_t* drift_below, double* drift_max_abs,
                                   const double* sums_x, const double* sums_y) {
  NeighborList& L = nl_;
  const bool rot = p_.contact.rotation;
  const uint32_t* __restrict trow = L.trow.data();
  const uint32_t* __restrict first_row = L.first_row.data();
  double* __restrict tf = L.tf.data();
  double* __restrict tt = L.tt.data();
  double* __restrict cfx = col_fx_.data();
  double* __restrict cfy = col_fy_.data();
  double* __restrict ctq = col_tq_.data();
  double* __restrict ax = g_.ax.data();
  double* __restrict ay = g_.ay.data();
  double* __restrict vx = g_.vx.data();
  double* __restrict vy = g_.vy.data();
  const double* __restrict inv_m = g_.inv_m.data();
  const double gx = gx_, gy = gy_;
  // the wall forces and the pair forces of the grain's block are in ax, ay;
  // the pairs across blocks in its column sums, or, for a grain whose
  // column takes entries from rows before rows_from (another thread's), at
  // its column's places in the transposed index (summed here, from +0 in
  // entry order, as the force phase sums the column sums); both cleared
  // for the next step
  if (rows_from > 0) {
    for (size_t i = b; i < e; ++i) {
      if (first_row[i] >= rows_from) continue;
      double cx = 0.0, cy = 0.0, ct = 0.0;
      for (uint32_t q = trow[i], q_end = trow[i + 1]; q < q_end; ++q) {
        cx -= tf[2 * static_cast<size_t>(q)];
        cy -= tf[2 * static_cast<size_t>(q) + 1];
        tf[2 * static_cast<size_t>(q)] = tf[2 * static_cast<size_t>(q) + 1] = 0.0;
        if (rot) {
          ct += tt[q];
          tt[q] = 0.0;
        }
      }
      cfx[i] = cx;
      cfy[i] = cy;
      if (rot) ctq[i] = ct;
    }
  }
  if (drift_below == nullptr) {
    gather_kick_range(b, e, half, gx, gy, ax, ay, cfx, cfy, inv_m, vx, vy);
    if (rot) {
      spin_kick_range(b, e, half, row_tq_.data(), ctq, g_.d.data(), g_.inv_I.data(),
                      g_.alpha.data(), g_.omega.data());
    }
    return 0.0;
  }
  // and the next step's half kick and drift (kick_drift), or the same
  // with its speeds for a MoveBound; with the force sums given, the
  // range's arrays from its first grain on
  const size_t o = sums_x != nullptr ? b : 0;
  const size_t ob = b - o, oe = e - o;
  const double* fsx = sums_x != nullptr ? sums_x : ax;
  const double* fsy = sums_y != nullptr ? sums_y : ay;
  // (with the scratch sums, the column sums in the ring where there is
  // one: [b, e) is within a kFuseGrains range of its own, which the ring's
  // size is a multiple of, so that it does not wrap)
  const bool ring = sums_x != nullptr && col_ring_mask_ != 0;
  double* const csx = ring ? ring_fx_.data() + (b & col_ring_mask_) : cfx + o;
  double* const csy = ring ? ring_fy_.data() + (b & col_ring_mask_) : cfy + o;
  const double mx =
      drift_max_abs != nullptr
          ? gather_kick_drift_speed_range(ob, oe, p_.run.dt_s, gx, gy, fsx, fsy, csx, csy,
                                          inv_m + o, vx + o, vy + o, g_.x.data() + o,
                                          g_.y.data() + o, y_remove_, drift_below, drift_max_abs)
          : gather_kick_drift_range(ob, oe, p_.run.dt_s, gx, gy, fsx, fsy, csx, csy,
                                    inv_m + o, vx + o, vy + o, g_.x.data() + o, g_.y.data() + o,
                                    g_.x_ref.data() + o, g_.y_ref.data() + o, y_remove_,
                                    drift_below);
  if (rot) {
    spin_kick_range(b, e, half, row_tq_.data(), ctq, g_.d.data(), g_.inv_I.data(),
                    g_.alpha.data(), g_.omega.data());
    for (size_t i = b; i < e; ++i) g_.omega[i] += half * g_.alpha[i];
  }
  return mx;
}

double Simulation::pair_normal_force(size_t k) const {
  const NeighborList& L = nl_;
  const uint32_t i = L.owner[k], j = L.col[k];
  const double dx = g_.x[j] - g_.x[i], dy = g_.y[j] - g_.y[i];
  const double spin = p_.contact.rotation
                          ? g_.omega[i] * (0.5 * g_.d[i]) + g_.omega[j] * (0.5 * g_.d[j])
                          : 0.0;
  double ds = L.ds[k], fx, fy, ft;
  contact_force(dx, dy, g_.vx[i] - g_.vx[j], g_.vy[i] - g_.vy[j], L.R[k], L.m_eff[k], spin,
                coeffs_of(p_).with_inverses(), ds, fx, fy, ft);
  const double r = std::sqrt(dx * dx + dy * dy);
  return r > 0.0 ? -(fx * dx + fy * dy) / r : 0.0;
}

// ---------------------------------------------------------------------------
// one step

bool Simulation::list_expired(double max_d2) const {
  const double max_disp = std::sqrt(max_d2);
  return need_rebuild_ || 2.0 * max_disp > skin_ || max_disp + wall_disp_ > skin_;
}

void Simulation::fit_team_cuts(size_t n, int threads) {
  const size_t blocks = NeighborList::blocks_of(n);
  if (team_cuts_.size() != static_cast<size_t>(threads) + 1)
    team_cuts_ = even_cuts(blocks, threads);
  else if (team_cuts_.back() != blocks)
    team_cuts_ = rescale_cuts(team_cuts_, blocks);
}

void Simulation::set_team_cuts(const std::vector<size_t>& cuts) {
  const int T = pool_->size();
  const size_t blocks = NeighborList::blocks_of(g_.size());
  bool ok = cuts.size() == static_cast<size_t>(T) + 1 && cuts.front() == 0 && cuts.back() == blocks;
  for (size_t t = 0; ok && t + 1 < cuts.size(); ++t) ok = cuts[t] <= cuts[t + 1];
  if (!ok)
    throw std::invalid_argument("team cuts: " + std::to_string(T + 1) +
                                " block indices expected, from 0 up to the " +
                                std::to_string(blocks) + " blocks of " +
                                std::to_string(g_.size()) + " grains, never decreasing");
  team_cuts_ = cuts;
}

std::vector<size_t> Simulation::batch_cross_cuts() const {
  std::vector<size_t> out;
  for (size_t t = 0; t < cross_cuts_.size(); ++t)
    out.push_back(cross_range_begin(static_cast<int>(t), g_.size()));
  return out;
}

void Simulation::set_batch_cross_cuts(const std::vector<size_t>& cuts) {
  const int T = pool_->size();
  const size_t n = g_.size(), units = (n + kCrossUnit - 1) / kCrossUnit;
  bool ok = cuts.size() == static_cast<size_t>(T) + 1 && cuts.front() == 0 && cuts.back() == n;
  for (size_t t = 0; ok && t + 1 < cuts.size(); ++t)
    ok = cuts[t] <= cuts[t + 1] && (t == 0 || cuts[t] % kCrossUnit == 0);
  if (!ok)
    throw std::invalid_argument("batch cuts: " + std::to_string(T + 1) +
                                " grain indices expected, from 0 up to the " + std::to_string(n) +
                                " grains, never decreasing, those between multiples of " +
                                std::to_string(kCrossUnit));
  cross_cuts_.assign(cuts.size(), 0);
  for (size_t t = 0; t + 1 < cuts.size(); ++t) cross_cuts_[t] = cuts[t] / kCrossUnit;
  cross_cuts_.back() = units;
}

double Simulation::drift_max_d2() const {
  double m = 0;
  for (const DriftSlot& d : drift_) m = std::max(m, d.max_d2);
  return m;
}

// the team's jobs hold `this`: a simulation stays where it was made
static_assert(!std::is_move_constructible_v<Simulation> && !std::is_copy_constructible_v<Simulation>);

void Simulation::team_jobs() {
  if (team_jobs_made_) return;
  team_jobs_made_ = true;
  // thread t's grains on the team: whole blocks (NeighborList), the same
  // range in every phase, so that each thread's grains stay in its core's
  // caches from phase to phase
  // forces from the half-step velocities, then each grain's pair forces
  // across blocks gathered in a fixed order and the second half kick; on a
  // team, a grain gathers only once the threads whose rows hold its column
  // entries have written them (a thread's gather needs the forces of the
  // threads before it only for the blocks whose columns hold their rows: it
  // gathers the others first)
  team_forces_ = [this](int t) {
    using clock = std::chrono::steady_clock;
    const size_t n = g_.size();
    const size_t b = team_range_begin(t, n), e = team_range_begin(t + 1, n);
    const double half = 0.5 * p_.run.dt_s;
    const bool timed = team_timing_;
    DriftSlot& mine = drift_[static_cast<size_t>(t)];
    const auto c0 = timed ? clock::now() : clock::time_point{};
    compute_forces(b, e);
    const uint32_t forces_done = pool_->arrive(t);
    const auto gather_blocks = [&](bool own_rows_only) {
      for (size_t i = b; i < e; i += NeighborList::kBlock) {
        const bool own = nl_.columns_from_rows_after(i, b);
        if (own == own_rows_only)
          gather_and_kick(i, std::min(e, i + NeighborList::kBlock), half, own ? 0 : b);
      }
    };
    gather_blocks(true);
    const auto c1 = timed ? clock::now() : clock::time_point{};
    for (int u = 0; u < t; ++u) pool_->wait_for(u, forces_done);
    const auto c2 = timed ? clock::now() : clock::time_point{};
    gather_blocks(false);
    if (timed)
      mine.busy_s += std::chrono::duration<double>(c1 - c0 + (clock::now() - c2)).count();
  };
  // one wake of the team for the step: drift, a barrier, and unless the
  // list has to be rebuilt first (by the caller, the team helping), the
  // forces and the kick. Every thread reads the same drift results, so all
  // take the same branch.
  team_drift_forces_ = [this](int t) {
    using clock = std::chrono::steady_clock;
    const size_t n = g_.size();
    DriftSlot& mine = drift_[static_cast<size_t>(t)];
    const bool timed = team_timing_;
    const auto c0 = timed ? clock::now() : clock::time_point{};
    mine.max_d2 = kick_drift(team_range_begin(t, n), team_range_begin(t + 1, n), &mine.below);
    if (timed) mine.busy_s += std::chrono::duration<double>(clock::now() - c0).count();
    pool_->barrier(t);
    if (!list_expired(drift_max_d2())) team_forces_(t);
  };
  team_batch_ = [this](int t) { batch_steps(t, pool_->size()); };
}

// run_batch's steps, by thread t of T (alone: 0 of 1): until the list
// expires at a drift (that step's forces left to the caller, who rebuilds
// first), grains go below the outlet (the caller removes them after that
// step), or batch_max_ steps are done. Every thread reads the same drift
// results after the barrier, so all stop at the same step. Between two
// steps there is no step boundary: each grain's gather goes on at once into
// the next step's half kick and drift (the same operations), and on a team
// no caller's join and wake. A thread drifts a grain for the next step only
// after its gather, and the grains that the threads before it read (their
// rows' columns) only after those threads' forces; every thread's forces
// wait for the barrier after every drift. A thread reads the others' drift
// results of a step while the first to finish it may already publish the
// next: by the step's parity, in two pairs of the words a thread hands
// over with its arrival at the barrier (ThreadPool::put), which the same
// line carries.
void Simulation::batch_steps(int t, int T) {
  const size_t n = g_.size();
  // (with cross, on a team: the force phase reads the state's copy of the
  // step's parity and the gather writes the other, and the thread takes
  // the pairs of the earlier threads' rows with its grains itself: its
  // grains gather at once, and the only wait is the barrier after every
  // drift; the cuts are of grains, cross_cuts_)
  const bool cross = T > 1 && batch_cross_;
  const size_t b = cross ? cross_range_begin(t, n) : T > 1 ? team_range_begin(t, n) : 0;
  const size_t e = cross ? cross_range_begin(t + 1, n) : T > 1 ? team_range_begin(t + 1, n) : n;
  const double half = 0.5 * p_.run.dt_s;
  const int64_t max = batch_max_;
  const StateView st[2] = {
      state_view(), cross ? StateView{alt_x_.data(), alt_y_.data(), alt_vx_.data(),
                                      alt_vy_.data(), alt_omega_.data()}
                          : state_view()};
  if (cross && t > 0) find_cross(t, b, e);
  // without cross, the thread's grains [b, lead) take column entries from
  // the rows of the threads before (first_row): those threads' forces read
  // them, so these gather, and drift for the next step, only once those
  // forces are done; the others right after the thread's own forces
  size_t lead = b;
  if (t > 0 && !cross)
    for (size_t i = e; i > b; --i)
      if (nl_.first_row[i - 1] < b) {
        lead = i;
        break;
      }
  // The thread's grains' largest move since the build, for the step's
  // decision whether the list outlives it: computed from their positions
  // then (x_ref, y_ref), or, while a bound of it from the drifts' speeds
  // (MoveBound) shows it short of that, the bound: a decision the same
  // either way, for a pass that does not read x_ref, y_ref. Where the
  // bound falls short, the moves are computed after all, and from then on
  // with the drift, until they are less than half what would expire the
  // list. (The threads' results of a step may mix the two: every bound is
  // at least the computed move it stands for.)
  MoveBound bound;
  bool by_speed = false;   // the step's drift keeps the bound
  double m = 0, max_abs = 0;
  // the last drift's largest squared speed and |x|, |y| (a wave's
  // start), where its bound was taken from them and held
  bool speeds_known = false;
  double last_u2 = 0, last_abs = 0;
  int64_t below = 0, bounded = 0, bounded_short = 0;
  const auto publish = [&](int64_t s) {
    speeds_known = false;
    if (by_speed) {
      ++bounded;
      last_u2 = m;
      last_abs = max_abs;
      speeds_known = true;
      bound.add_drift(p_.run.dt_s, m, max_abs);
      if (list_expired(bound.cm * bound.cm)) {
        speeds_known = false;
        ++bounded_short;
        m = max_moved_range(b, e, st[s & 1].x, st[s & 1].y, g_.x_ref.data(), g_.y_ref.data());
        bound.set_computed(m);
        by_speed = false;
      } else {
        m = bound.cm * bound.cm;
      }
    } else {
      bound.set_computed(m);
    }
    if (!by_speed) by_speed = !list_expired(4.0 * bound.cm * bound.cm);
    // (handed over with the barrier's arrival, in its line)
    uint64_t m_bits;
    std::memcpy(&m_bits, &m, sizeof m_bits);
    pool_->put(t, 2 * static_cast<int>(s & 1), m_bits);
    pool_->put(t, 2 * static_cast<int>(s & 1) + 1, static_cast<uint64_t>(below));
    m = 0;
    max_abs = 0;
    below = 0;
  };
  // the second half kick of [i, i_end), and, at every step but the
  // batch's last, at once the next step's half kick and drift
  // (the drift's results added to to_m, to_abs, to_below: a wave keeps
  // each of its steps' apart)
  const auto gather_into = [&](size_t i, size_t i_end, size_t rows_from, const double* sums_x,
                               const double* sums_y, double& to_m, double& to_abs,
                               int64_t& to_below) {
    int64_t k = 0;
    double a = 0;
    to_m = std::max(to_m, gather_and_kick(i, i_end, half, rows_from, &k, by_speed ? &a : nullptr,
                                          sums_x, sums_y));
    to_abs = std::max(to_abs, a);
    to_below += k;
  };
  const auto gather = [&](size_t i, size_t i_end, size_t rows_from, bool last,
                          const double* sums_x = nullptr, const double* sums_y = nullptr) {
    if (last) {
      gather_and_kick(i, i_end, half, rows_from);
      return;
    }
    gather_into(i, i_end, rows_from, sums_x, sums_y, m, max_abs, below);
  };
  // the same from the state's copy `from` into `to`
  const auto gather_to = [&](bool last, const StateView& from, const StateView& to) {
    if (last) {
      gather_kick_to(b, e, half, from, to, nullptr, nullptr);
      return;
    }
    int64_t k = 0;
    double a = 0;
    m = std::max(m, gather_kick_to(b, e, half, from, to, &k, by_speed ? &a : nullptr));
    max_abs = std::max(max_abs, a);
    below += k;
  };
  m = kick_drift(b, e, &below);
  publish(0);
  double busy = 0;   // s
  int64_t s = 0, all_below = 0;
  bool expired = false;
  for (; s < max; ++s) {
    if (T > 1) pool_->barrier(t);
    double all_m = 0;
    all_below = 0;
    for (int u = 0; u < T; ++u) {
      double d_m2;
      const uint64_t m_bits = pool_->take(u, 2 * static_cast<int>(s & 1));
      std::memcpy(&d_m2, &m_bits, sizeof d_m2);
      all_m = std::max(all_m, d_m2);
      all_below += static_cast<int64_t>(pool_->take(u, 2 * static_cast<int>(s & 1) + 1));
    }
    if (list_expired(all_m)) {
      expired = true;
      break;
    }
    // the last step of the batch: grains below the outlet (the caller
    // removes them after it) or the batch's steps done
    const bool last = (outflow_enabled_ && all_below > 0) || s + 1 == max;
    // (the centres after the step: its drift is done, and no grain leaves
    // before its last; the last is sampled after the outflow, by run_batch)
    if (batch_sampler_ && !last) (*batch_sampler_)(t, st[s & 1].x + b, st[s & 1].y + b, e - b);
    if (T == 1) {
      // one thread: the gather, kick and drift of each kFuseGrains grains
      // right after their forces, while their arrays are still in the
      // cache, their force sums in a scratch where there is more than one
      // range (but at the batch's last step, whose gather leaves the
      // accelerations in ax, ay)
      const bool scratch = !last && e - b > kFuseGrains;
      double* sx = scratch ? block_sums_.data() : nullptr;
      double* sy = scratch ? block_sums_.data() + kFuseGrains : nullptr;
      const int wave = scratch && col_ring_mask_ != 0 && wave_steps_ > 1 && by_speed &&
                               e - b >= wave_min_grains_ &&
                               speeds_known && batch_sampler_ == nullptr
                           ? wave_room(static_cast<int>(std::min<int64_t>(wave_steps_, max - s - 1)),
                                       bound.cm, last_u2, last_abs)
                           : 1;
      if (wave > 1) {
        // the wave's steps s, s+1, ...: pass p on the grains of range h
        // once pass p-1 has moved those of the ranges up to h + lag, which
        // hold every partner of range h's rows (the list's reach: a pair's
        // partner is at most reach slots above its row's grain), and
        // pass p-1 reads no grain below range h + lag then; each pass's
        // drift results kept apart, published in turn after
        const size_t ranges = (e - b + kFuseGrains - 1) / kFuseGrains;
        const size_t lag = std::max<size_t>(
            1, (static_cast<size_t>(nl_.reach) + kFuseGrains - 1) / kFuseGrains);
        if (wave_rx_.size() < static_cast<size_t>(wave)) {
          wave_rx_.resize(static_cast<size_t>(wave));
          wave_ry_.resize(static_cast<size_t>(wave));
        }
        for (int p = 1; p < wave; ++p)
          if (wave_rx_[p].size() != ring_fx_.size()) {   // (+0, as a ring between steps)
            wave_rx_[p].assign(ring_fx_.size(), 0.0);
            wave_ry_[p].assign(ring_fx_.size(), 0.0);
          }
        std::array<double, kWaveSteps> pm{}, pa{};
        std::array<int64_t, kWaveSteps> pb{};
        wave_pass_ = true;
        for (size_t tau = 0; tau < ranges + static_cast<size_t>(wave - 1) * lag; ++tau)
          for (int p = 0; p < wave && tau >= static_cast<size_t>(p) * lag; ++p) {
            const size_t h = tau - static_cast<size_t>(p) * lag;
            if (h >= ranges) continue;
            const size_t rb = b + h * kFuseGrains, re = std::min(e, rb + kFuseGrains);
            if (p > 0) {
              std::swap(ring_fx_, wave_rx_[p]);
              std::swap(ring_fy_, wave_ry_[p]);
            }
            compute_forces_then(rb, re, sx, sy, [&](size_t bb, size_t be) {
              gather_into(bb, be, 0, sx, sy, pm[p], pa[p], pb[p]);
            });
            if (p > 0) {
              std::swap(ring_fx_, wave_rx_[p]);
              std::swap(ring_fy_, wave_ry_[p]);
            }
          }
        wave_pass_ = false;
        wave_steps_run_ += wave;
        // the drifts of the steps before the last, as the steps one at a
        // time publish and then read them (the bound held: wave_room)
        for (int p = 0; p + 1 < wave; ++p) {
          m = pm[p];
          max_abs = pa[p];
          below = pb[p];
          publish(s + 1);
          ++s;
          if (!by_speed || list_expired(bound.cm * bound.cm) || (outflow_enabled_ && pb[p] > 0))
            throw std::logic_error("a wave's step outran the bound it was taken on");
        }
        m = pm[wave - 1];
        max_abs = pa[wave - 1];
        below = pb[wave - 1];
      } else {
        compute_forces_then(b, e, sx, sy,
                            [&](size_t bb, size_t be) { gather(bb, be, 0, last, sx, sy); });
      }
    } else if (cross) {
      // (every kCrossTimed-th step timed, for the cuts: the thread's work
      // apart from the wait)
      using clock = std::chrono::steady_clock;
      const bool timed = s % kCrossTimed == 0;
      const auto c0 = timed ? clock::now() : clock::time_point{};
      compute_forces_cross(t, b, e, st[s & 1]);
      gather_to(last, st[s & 1], st[(s + 1) & 1]);
      if (timed) busy += std::chrono::duration<double>(clock::now() - c0).count();
    } else {
      compute_forces(b, e);
      const uint32_t forces_done = pool_->arrive(t);
      // (no grain from lead on takes column entries from another thread's
      // rows: it sums no entries of the transposed index)
      gather(lead, e, 0, last);
      for (int u = 0; u < t; ++u) pool_->wait_for(u, forces_done);
      gather(b, lead, b, last);
    }
    if (last) {
      ++s;
      break;
    }
    publish(s + 1);
  }
  batch_bounds_[static_cast<size_t>(t)] = {bounded, bounded_short};
  if (cross) cross_[static_cast<size_t>(t)].busy_s = busy;
  if (t == 0) {
    batch_done_ = s;
    batch_below_ = all_below;
    batch_expired_ = expired;
  }
}

void Simulation::wave_figures(double bound_cm) {
  const NeighborList& L = nl_;
  const size_t n = g_.size();
  // each grain's listed partners: its row, the rows it is the column of,
  // its walls
  std::vector<uint32_t>& partners = wave_partners_;   // (its room kept)
  partners.resize(n);
  for (size_t i = 0; i < n; ++i)
    partners[i] = (L.row[i + 1] - L.row[i]) + (L.wrow[i + 1] - L.wrow[i]);
  for (size_t k = 0, m = L.col.size(); k < m; ++k) ++partners[L.col[k]];
  wave_n_ = wave_n_m_ = 0;
  for (size_t i = 0; i < n; ++i) {
    wave_n_ = std::max(wave_n_, static_cast<double>(partners[i]));
    wave_n_m_ = std::max(wave_n_m_, static_cast<double>(partners[i]) * g_.inv_m[i]);
  }
  // the largest overlap of a listed pair now (cm)
  double xi = 0;
  for (size_t k = 0, m = L.col.size(); k < m; ++k) {
    const uint32_t i = L.owner[k], j = L.col[k];
    const double dx = g_.x[j] - g_.x[i], dy = g_.y[j] - g_.y[i], R = L.R[k];
    const double r2 = dx * dx + dy * dy;
    if (r2 < R * R) xi = std::max(xi, R - std::sqrt(r2));
  }
  for (size_t k = 0, m = L.wcol.size(); k < m; ++k) {
    const uint32_t i = L.wowner[k], w = L.wcol[k];
    const double dx = w_.x[w] - g_.x[i], dy = w_.y[w] - g_.y[i];
    const double R = 0.5 * g_.d[i] + 0.5 * w_.d[w];
    const double r2 = dx * dx + dy * dy;
    if (r2 < R * R) xi = std::max(xi, R - std::sqrt(r2));
  }
  wave_xi_ = xi;
  double lowest = HUGE_VAL;
  for (size_t i = 0; i < n; ++i) lowest = std::min(lowest, g_.y[i]);
  wave_lowest_ = lowest;
  wave_b0_ = bound_cm;
  wave_figures_fresh_ = true;
}

int Simulation::wave_room(int steps, double bound_cm, double u2, double max_abs_cm) {
  if (steps < 2 || p_.contact.rotation) return 1;
  if (!wave_figures_fresh_) wave_figures(bound_cm);
  // every bound rounded up by far more than its operations could round
  constexpr double kUp = 1.0 + 1e-9;
  const ContactCoeffs c = coeffs_of(p_);
  const double dt = p_.run.dt_s;
  // a touching pair's force: |F_n| <= Y xi + gamma m_eff |v_n| (the clamp
  // only lowers it), |F_t| <= mu |F_n| (the cap); m_eff <= m of either
  // grain; |v_n| <= 2 v (the walls stand still)
  const double law = std::sqrt(1.0 + c.mu * c.mu) * kUp;
  const double g = std::sqrt(gx_ * gx_ + gy_ * gy_) * kUp;
  double v = std::sqrt(u2) * kUp;   // cm/s: the drifts' speeds, bounded
  MoveBound moves;                  // the moves since the build, bounded
  moves.cm = bound_cm;
  int room = 1;
  for (; room < steps; ++room) {
    // the force phase of step `room - 1` of the wave: at positions whose
    // moves since the build are at most moves.cm, so its overlaps at most
    // those of wave_figures() plus twice both moves (cm)
    const double xi = (wave_xi_ + 2.0 * (moves.cm + wave_b0_)) * kUp;
    const double a = (g + law * (c.Y * xi * wave_n_m_ + 2.0 * c.gamma * v * wave_n_)) * kUp;
    v = (v + dt * a) * kUp;
    // its drift: step `room` is taken on the list only if that drift
    // cannot expire it, nor take a grain below the outlet line
    moves.add_drift(dt, v * v, (max_abs_cm + 2.0 * skin_) * kUp);
    if (list_expired(moves.cm * moves.cm)) break;
    // (a centre is at most both moves below where wave_figures() found it)
    if (outflow_enabled_ && !(wave_lowest_ - (moves.cm + wave_b0_) * kUp > y_remove_)) break;
  }
  return room;
}

size_t Simulation::col_ring_for_batch() {
  const size_t n = g_.size();
  column_ring_size_ = 0;
  if (column_ring_ == ColumnRing::kNever || p_.contact.rotation || n <= kFuseGrains) return 0;
  const size_t size = std::bit_ceil(static_cast<size_t>(nl_.reach) + kFuseGrains);
  // (where the ring is more than an eighth of the grains, the column
  // arrays are not that much larger: at 100,000 grains no faster)
  if (column_ring_ == ColumnRing::kAuto && 8 * size > n) return 0;
  if (ring_fx_.size() < size) {   // (the new places +0, as the ring between steps)
    ring_fx_.resize(size);
    ring_fy_.resize(size);
  }
  column_ring_size_ = size;
  return size - 1;
}

int64_t Simulation::batch_room(bool& team) const {
  const int T = pool_->size();
  const size_t n = g_.size();
  team = false;
  if (n == 0 || !observers_.empty() || walls_moving_ || need_rebuild_ ||
      (!p_.contact.rotation && alpha_stale_) || row_tq_.size() < n || col_fx_.size() < n)
    return 0;
  team = T > 1 && n >= 2 * static_cast<size_t>(T);
  int64_t room = INT64_MAX;
  if (team && adaptive_team_) {
    if (team_clock_ < 2 * kTeamProbe && !probe_off_) {
      // probing: the rest of a turn, alone or on the team as the turn is
      // (its first step, untimed, step()'s), timed by run_batch
      if (team_clock_ % kTeamTurn == 0) return 0;
      team = (team_clock_ / kTeamTurn) % 2 == 1;
      room = kTeamTurn - team_clock_ % kTeamTurn;
    } else {
      // on the team where the last probe chose it
      team = team_pays_;
      room = kTeamPeriod - team_clock_;
    }
  }
  if (T > 1 && team_balance_ && !(team && batch_cross_)) {
    // (a team's batch with cross moves its own cuts, after every batch)
    const int64_t into = steps_ % kBalancePeriod;
    if (team) {
      // not in the balance period's timed steps
      if (into < kBalanceTimed) return 0;
      room = std::min(room, kBalancePeriod - into);
    } else {
      // alone, up to the step that moves the cuts (step() takes it)
      const int64_t to = (kBalanceTimed - 1 - into + kBalancePeriod) % kBalancePeriod;
      room = std::min(room, to);
    }
  }
  return room;
}

int64_t Simulation::run_batch(int64_t max_steps, const Sampler& sample) {
  batch_sampler_ = &sample;
  try {
    const int64_t done = run_batch(max_steps);
    batch_sampler_ = nullptr;
    return done;
  } catch (...) {
    batch_sampler_ = nullptr;
    throw;
  }
}

void Simulation::sample_all() const {
  if (batch_sampler_) (*batch_sampler_)(0, g_.x.data(), g_.y.data(), g_.size());
}

int64_t Simulation::run_batch(int64_t max_steps) {
  if (max_steps <= 0) return 0;
  bool team = false;
  const int64_t room = std::min(max_steps, batch_room(team));
  if (room < 2) {
    const double s0 = phase_timing_ ? phase_now() : 0.0;
    step();
    if (phase_timing_) {
      phases_.single_s += phase_now() - s0;
      ++phases_.single_steps;
    }
    sample_all();
    return 1;
  }
  const int T = pool_->size();
  const size_t n = g_.size();
  // (a probe's turn, alone or on the team: timed, as step() times it)
  const int64_t clock0 = team_clock_;
  const bool probing =
      adaptive_team_ && T > 1 && n >= 2 * static_cast<size_t>(T) && clock0 < 2 * kTeamProbe &&
      !probe_off_;
  // (a batch on the team that the last probe chose: timed, against the
  // probe's steps alone)
  const bool watched = !probing && team && adaptive_team_ && team_alone_step_s_ > 0;
  const double t0 = probing || watched ? probe_now() : 0.0;
  if (p_.contact.rotation) alpha_stale_ = true;
  team_now_ = team;
  if (batch_bounds_.size() != static_cast<size_t>(T)) batch_bounds_.assign(static_cast<size_t>(T), {});
  if (batch_max_ != room) batch_max_ = room;
  const bool cross = team && batch_cross_;
  if (cross) {
    for (BigVector<double>* a : {&alt_x_, &alt_y_, &alt_vx_, &alt_vy_, &alt_omega_}) a->resize(n);
    if (cross_.size() != static_cast<size_t>(T)) cross_.resize(static_cast<size_t>(T));
    const size_t units = (n + kCrossUnit - 1) / kCrossUnit;
    if (cross_cuts_.size() != static_cast<size_t>(T) + 1)
      cross_cuts_ = even_cuts(units, T);
    else if (cross_cuts_.back() != units)
      cross_cuts_ = rescale_cuts(cross_cuts_, units);
  }
  const double b0 = phase_timing_ ? phase_now() : 0.0;
  if (team) {
    team_jobs();
    fit_team_cuts(n, T);
    if (team_timing_) team_timing_ = false;
    pool_->run(team_batch_);
    if (cross && team_balance_) {
      std::vector<double> busy(static_cast<size_t>(T));
      for (size_t u = 0; u < busy.size(); ++u) busy[u] = cross_[u].busy_s;
      cross_cuts_ = balance_cuts(cross_cuts_, busy, 0.01);
    }
    // after an odd count of steps, the state is in the second copy
    if (cross && (batch_done_ & 1) != 0) {
      g_.x.swap(alt_x_);
      g_.y.swap(alt_y_);
      g_.vx.swap(alt_vx_);
      g_.vy.swap(alt_vy_);
      if (p_.contact.rotation) g_.omega.swap(alt_omega_);
    }
  } else {
    if (T > 1) pool_->rest();
    // (the scratch of a batch over more than kFuseGrains grains, once)
    if (n > kFuseGrains && block_sums_.empty()) block_sums_.assign(2 * kFuseGrains, 0.0);
    col_ring_mask_ = col_ring_for_batch();
    batch_steps(0, 1);
    col_ring_mask_ = 0;
  }
  int64_t done = batch_done_;
  double p0 = 0.0;
  double build_s = 0;   // s, of a list build after the batch (not the probe's or the watch's)
  if (phase_timing_) {
    p0 = phase_now();
    (team ? phases_.team_batches_s : phases_.alone_batches_s) += p0 - b0;
    ++(team ? phases_.team_batches : phases_.alone_batches);
    phases_.batched_steps += done + (batch_expired_ ? 1 : 0);
    if (cross) {
      phases_.busy_s.resize(static_cast<size_t>(T), 0.0);
      for (size_t u = 0; u < phases_.busy_s.size(); ++u) phases_.busy_s[u] += cross_[u].busy_s;
      phases_.busy_steps += done;
      phases_.busy_timed += (done + kCrossTimed - 1) / kCrossTimed;
    }
  }
  for (int u = 0; u < (team ? T : 1); ++u) {
    drifts_bounded_ += batch_bounds_[static_cast<size_t>(u)].bounded;
    drifts_bounded_short_ += batch_bounds_[static_cast<size_t>(u)].short_;
  }
  steps_ += done;
  tick_team_clock(done);
  below_outlet_ = batch_below_;
  if (batch_expired_) {
    // the step whose drift expired the list, finished as step() does
    tick_team_clock(1);
    const double r0 = probing || watched ? probe_now() : 0.0;
    rebuild();
    if (probing || watched) build_s = probe_now() - r0;
    const double p1 = phase_timing_ ? phase_now() : 0.0;
    if (team) {
      pool_->run(team_forces_);
    } else {
      forces_and_kick(0.5 * p_.run.dt_s);
    }
    if (phase_timing_) {
      const double p2 = phase_now();
      phases_.builds_s += p1 - p0;
      phases_.build_step_s += p2 - p1;
      ++phases_.builds;
      p0 = p2;
    }
    ++done;
    handle_outflow();
    ++steps_;
  } else {
    handle_outflow();
  }
  if (phase_timing_) phases_.outflow_s += phase_now() - p0;
  sample_all();
  if (probing) {
    turn_s_ += probe_now() - t0 - build_s;
    turn_n_ += done;
    probe_verdict(clock0 + done, team);
  } else if (watched && done >= kTeamTurn &&
             probe_now() - t0 - build_s >
                 team_give_up_ * team_alone_step_s_ * static_cast<double>(done)) {
    // the team slowed down since the probe, or this batch was held up:
    // the probe tells which
    probe_again();
    ++teams_given_up_;
  }
  return done;
}

double Simulation::phase_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double Simulation::probe_now() const { return probe_clock_ ? probe_clock_() : phase_now(); }

Simulation::PhaseTimes& Simulation::PhaseTimes::operator+=(const PhaseTimes& o) {
  team_batches_s += o.team_batches_s;
  alone_batches_s += o.alone_batches_s;
  builds_s += o.builds_s;
  build_step_s += o.build_step_s;
  outflow_s += o.outflow_s;
  single_s += o.single_s;
  team_batches += o.team_batches;
  alone_batches += o.alone_batches;
  builds += o.builds;
  single_steps += o.single_steps;
  batched_steps += o.batched_steps;
  if (busy_s.size() < o.busy_s.size()) busy_s.resize(o.busy_s.size(), 0.0);
  for (size_t u = 0; u < o.busy_s.size(); ++u) busy_s[u] += o.busy_s[u];
  busy_steps += o.busy_steps;
  busy_timed += o.busy_timed;
  return *this;
}

void Simulation::set_probe_clock(std::function<double()> seconds) {
  probe_clock_ = std::move(seconds);
}

void Simulation::set_team_give_up(double ratio) {
  if (!(ratio >= 0))
    throw std::invalid_argument("team give-up ratio " + std::to_string(ratio) +
                                "; allowed: >= 0 (infinity: never)");
  team_give_up_ = ratio;
}

namespace {
// the median of the first n of `v` (n > 0)
template <size_t N>
double median_of(const std::array<double, N>& v, int n) {
  std::array<double, N> s = v;
  // (insertion: a handful of values)
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && s[static_cast<size_t>(j - 1)] > s[static_cast<size_t>(j)]; --j)
      std::swap(s[static_cast<size_t>(j - 1)], s[static_cast<size_t>(j)]);
  const size_t h = static_cast<size_t>(n) / 2;
  return n % 2 == 1 ? s[h] : 0.5 * (s[h - 1] + s[h]);
}
}  // namespace

void Simulation::probe_verdict(int64_t clock, bool team_turn) {
  if (clock % kTeamTurn == 0) {
    // a turn done: its time a step
    int& count = team_turn ? team_turns_n_ : alone_turns_n_;
    if (turn_n_ > 0 && count < kProbeTurns)
      (team_turn ? team_turns_ : alone_turns_)[static_cast<size_t>(count++)] =
          turn_s_ / static_cast<double>(turn_n_);
    turn_s_ = 0;
    turn_n_ = 0;
  }
  const bool both = alone_turns_n_ > 0 && team_turns_n_ > 0;
  if (clock >= 2 * kTeamProbe) {
    // by the turns' medians: a turn held up (the host took the vCPU a
    // while) moves them little
    const double alone = alone_turns_n_ > 0 ? median_of(alone_turns_, alone_turns_n_) : 0.0;
    team_pays_ = both && median_of(team_turns_, team_turns_n_) < alone;
    team_alone_step_s_ = alone;
  } else if (team_turn && clock % kTeamTurn == 0 && both && team_turns_n_ >= 2 &&
             *std::min_element(team_turns_.begin(), team_turns_.begin() + team_turns_n_) >
                 team_give_up_ * median_of(alone_turns_, alone_turns_n_)) {
    // every turn on the team so far (two or more) far slower than alone
    team_pays_ = false;
    probe_off_ = true;
    ++teams_given_up_;
  } else {
    return;
  }
  alone_turns_n_ = team_turns_n_ = 0;
}

void Simulation::probe_anew() {
  probe_off_ = false;
  turn_s_ = 0;
  turn_n_ = 0;
  alone_turns_n_ = team_turns_n_ = 0;
}

void Simulation::probe_again() {
  team_clock_ = 0;
  probe_anew();
}

void Simulation::tick_team_clock(int64_t steps) {
  team_clock_ += steps;
  if (team_clock_ >= kTeamPeriod) {
    team_clock_ %= kTeamPeriod;
    probe_anew();   // a new period, a new probe
  }
}

void Simulation::step() {
  const size_t n = g_.size();
  const double half = 0.5 * p_.run.dt_s;

  advance_walls();
  // without rotation the force phase leaves alpha alone: zero, once rotation
  // is off (and at the first step)
  if (p_.contact.rotation) {
    alpha_stale_ = true;
  } else if (alpha_stale_) {
    std::fill(g_.alpha.begin(), g_.alpha.end(), 0.0);
    alpha_stale_ = false;
  }

  // half kick and drift; the largest move since the list was built decides
  // whether the list is rebuilt before the forces
  const int T = pool_->size();
  if (row_tq_.size() < n) row_tq_.resize(n);   // grows only with the grains
  if (col_fx_.size() < n) {                    // (zero between steps)
    col_fx_.resize(n);
    col_fy_.resize(n);
    col_tq_.resize(n);
  }
  // the team or alone (set_adaptive_team): probes at the start of a period
  const int64_t k = team_clock_;
  tick_team_clock(1);
  const bool probing = adaptive_team_ && T > 1 && k < 2 * kTeamProbe && !probe_off_;
  const bool probe_team = (k / kTeamTurn) % 2 == 1;   // while probing: turns alone, then on the team
  team_now_ = T > 1 && n >= 2 * static_cast<size_t>(T) &&
              (!adaptive_team_ || (probing ? probe_team : team_pays_));
  // (the first step of a turn is not timed: it wakes the team, or finds
  // the grains' data in the other cores' caches)
  const bool timed = probing && k % kTeamTurn != 0;
  const double t0 = timed ? probe_now() : 0.0;
  // alone, the team's other threads sleep rather than spin for the next
  // run: a spinning thread takes from this one where the machine runs two
  // threads on one core
  if (!team_now_ && T > 1) pool_->rest();
  int64_t below = 0;
  // (a list build, which falls in some turns and not in others, is left
  // out of the turn's time)
  double build_s = 0;
  const auto build = [&] {
    const double b0 = timed ? probe_now() : 0.0;
    rebuild();
    if (timed) build_s = probe_now() - b0;
  };
  if (!team_now_) {
    if (list_expired(kick_drift(0, n, &below))) build();
    forces_and_kick(half);
  } else {
    team_jobs();
    fit_team_cuts(n, T);
    // the first steps of a balance period timed (the flag written only
    // when it changes: the team reads it every step)
    const bool timing = team_balance_ && steps_ % kBalancePeriod < kBalanceTimed;
    if (team_timing_ != timing) team_timing_ = timing;
    pool_->run(team_drift_forces_);
    for (const DriftSlot& d : drift_) below += d.below;
    if (list_expired(drift_max_d2())) {
      build();
      pool_->run(team_forces_);
    }
    if (timing) ++balance_timed_;
  }
  if (team_balance_ && T > 1 && steps_ % kBalancePeriod == kBalanceTimed - 1) {
    // the period's timed team steps, if most of them were: the cuts moved
    if (balance_timed_ >= kBalanceTimed / 2 && team_cuts_.size() == static_cast<size_t>(T) + 1) {
      std::vector<double> busy(static_cast<size_t>(T));
      for (int t = 0; t < T; ++t) busy[static_cast<size_t>(t)] = drift_[static_cast<size_t>(t)].busy_s;
      std::vector<size_t> cuts = balance_cuts(team_cuts_, busy);
      if (cuts != team_cuts_) team_cuts_ = std::move(cuts);
    }
    for (DriftSlot& d : drift_) d.busy_s = 0;
    balance_timed_ = 0;
  }
  below_outlet_ = below;   // grains below the removal line: handle_outflow() looks only then

  handle_outflow();
  ++steps_;
  if (probing) {
    if (timed) {
      turn_s_ += probe_now() - t0 - build_s;
      ++turn_n_;
    }
    probe_verdict(k + 1, probe_team);
  }
  for (auto& o : observers_) o(*this);
}

// ---------------------------------------------------------------------------
// outflow

void Simulation::remove_slots(const std::vector<uint32_t>& slots) {
  std::vector<uint8_t> gone(g_.size(), 0);
  for (uint32_t s : slots) gone[s] = 1;
  std::vector<uint32_t> keep;
  keep.reserve(g_.size());
  for (uint32_t i = 0; i < g_.size(); ++i)
    if (!gone[i]) keep.push_back(i);
  const size_t n_before = g_.size();
  permute(keep);  // an order shorter than the arrays compacts them
  // the list follows the compaction, unless it is to be rebuilt anyway
  if (!need_rebuild_ && nl_.row.size() == n_before + 1)
    nl_.remove_slots(slots, n_before, g_, team_now_ ? pool_.get() : nullptr);
  else need_rebuild_ = true;
}

bool Simulation::reinsert(size_t i) {
  wave_figures_fresh_ = false;
  // a random free place above the pile, inside the walls
  const double r = 0.5 * g_.d[i];
  // the top of the pile: the height below which 98% of the grains lie, so
  // that a few grains bouncing high do not lift the insertion band to the lid
  reinsert_scratch_.assign(g_.y.begin(), g_.y.end());
  const size_t q = reinsert_scratch_.size() * 98 / 100;
  double y_top = 0;
  if (!reinsert_scratch_.empty()) {
    std::nth_element(reinsert_scratch_.begin(), reinsert_scratch_.begin() + q,
                     reinsert_scratch_.end());
    y_top = std::max(0.0, reinsert_scratch_[q]);
  }
  const double H = hopper_.height_cm();
  const double dw = hopper_.wall_d_cm();
  Rng rng(static_cast<uint64_t>(p_.particles.seed), 0x5eed0000ull + reinsert_counter_++);
  // just above the pile (the band starts no higher than nine tenths of the
  // container's height, which a loose, bouncing fill can reach) and widens
  // upwards, to the top of the walls, while no free place is found
  const double lo = std::min(y_top + 2.0 * r, 0.9 * H);
  const double d0 = p_.d0_cm();
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double hi = std::min(lo + (3.0 + 0.05 * attempt) * d0, H - 0.5 * dw - r);   // below the lid
    double y = rng.uniform(lo, std::max(lo, hi));
    double half = hopper_.wall_x(shape_, y) - 0.5 * dw - r;
    if (half <= 0) continue;
    double x = rng.uniform(-half, half);
    bool free = true;
    for (size_t k = 0; k < g_.size() && free; ++k) {
      if (k == i) continue;
      double dx = g_.x[k] - x, dy = g_.y[k] - y, c = r + 0.5 * g_.d[k];
      if (dx * dx + dy * dy < c * c) free = false;
    }
    for (size_t k = 0; k < w_.size() && free; ++k) {
      double dx = w_.x[k] - x, dy = w_.y[k] - y, c = r + 0.5 * w_.d[k];
      if (dx * dx + dy * dy < c * c) free = false;
    }
    if (!free) continue;
    g_.x[i] = x;
    g_.y[i] = y;
    g_.vx[i] = g_.vy[i] = 0;
    g_.omega[i] = 0;
    g_.ax[i] = gx_;
    g_.ay[i] = gy_;
    g_.alpha[i] = 0;
    return true;
  }
  return false;
}

void Simulation::handle_outflow() {
  if (!outflow_enabled_ || below_outlet_ == 0) return;
  leaving_.clear();
  for (uint32_t i = 0; i < g_.size(); ++i)
    if (g_.y[i] < y_remove_) leaving_.push_back(i);
  if (leaving_.empty()) return;
  passed_ += static_cast<int64_t>(leaving_.size());
  if (hopper_scene_ && p_.run.outflow == Outflow::Recirculate) {
    // a grain put back far from where it was needs new neighbours: rebuild
    invalidate();
    std::vector<uint32_t> failed;
    for (uint32_t i : leaving_) {
      if (reinsert(i)) {
        ++reinserted_;
      } else {
        failed.push_back(i);
      }
    }
    if (!failed.empty()) {
      // no room above the pile: the grain leaves after all (counted removed)
      removed_ += static_cast<int64_t>(failed.size());
      remove_slots(failed);
    }
    // rebuild now, so that the list is valid at every step boundary
    rebuild();
  } else {
    // grains that leave are dropped from the arrays and from the list; the
    // list stays valid for the others
    removed_ += static_cast<int64_t>(leaving_.size());
    remove_slots(leaving_);
    if (need_rebuild_) rebuild();
  }
}

// ---------------------------------------------------------------------------
// observables

double Simulation::kinetic_energy_erg() const {
  double e = 0;
  for (size_t i = 0; i < g_.size(); ++i) {
    e += 0.5 * g_.m[i] * (g_.vx[i] * g_.vx[i] + g_.vy[i] * g_.vy[i]);
    if (p_.contact.rotation) e += 0.5 / g_.inv_I[i] * g_.omega[i] * g_.omega[i];
  }
  return e;
}

double Simulation::potential_energy_erg() const {
  double e = 0;
  for (size_t i = 0; i < g_.size(); ++i) e -= g_.m[i] * (gx_ * g_.x[i] + gy_ * g_.y[i]);
  return e;
}

double Simulation::elastic_energy_erg() const {
  double e = 0;
  const auto& L = nl_;
  const double Y = p_.contact.Y_g_s2, ks = p_.contact.k_s_g_s2;
  for (size_t i = 0; i + 1 < L.row.size(); ++i) {
    for (uint32_t k = L.row[i]; k < L.row[i + 1]; ++k) {
      uint32_t j = L.col[k];
      double dx = g_.x[j] - g_.x[i], dy = g_.y[j] - g_.y[i];
      double xi = 0.5 * (g_.d[i] + g_.d[j]) - std::sqrt(dx * dx + dy * dy);
      if (xi > 0) e += 0.5 * Y * xi * xi + 0.5 * ks * L.ds[k] * L.ds[k];
    }
    for (uint32_t k = L.wrow[i]; k < L.wrow[i + 1]; ++k) {
      uint32_t w = L.wcol[k];
      double dx = w_.x[w] - g_.x[i], dy = w_.y[w] - g_.y[i];
      double xi = 0.5 * (g_.d[i] + w_.d[w]) - std::sqrt(dx * dx + dy * dy);
      if (xi > 0) e += 0.5 * Y * xi * xi + 0.5 * ks * L.wds[k] * L.wds[k];
    }
  }
  return e;
}

double Simulation::max_overlap_cm() const {
  double m = 0;
  const auto& L = nl_;
  for (size_t i = 0; i + 1 < L.row.size(); ++i) {
    for (uint32_t k = L.row[i]; k < L.row[i + 1]; ++k) {
      uint32_t j = L.col[k];
      double dx = g_.x[j] - g_.x[i], dy = g_.y[j] - g_.y[i];
      m = std::max(m, 0.5 * (g_.d[i] + g_.d[j]) - std::sqrt(dx * dx + dy * dy));
    }
    for (uint32_t k = L.wrow[i]; k < L.wrow[i + 1]; ++k) {
      uint32_t w = L.wcol[k];
      double dx = w_.x[w] - g_.x[i], dy = w_.y[w] - g_.y[i];
      m = std::max(m, 0.5 * (g_.d[i] + w_.d[w]) - std::sqrt(dx * dx + dy * dy));
    }
  }
  return m;
}

int64_t Simulation::contact_count() const {
  int64_t c = 0;
  const auto& L = nl_;
  for (size_t i = 0; i + 1 < L.row.size(); ++i) {
    for (uint32_t k = L.row[i]; k < L.row[i + 1]; ++k) {
      uint32_t j = L.col[k];
      double dx = g_.x[j] - g_.x[i], dy = g_.y[j] - g_.y[i];
      double R = 0.5 * (g_.d[i] + g_.d[j]);
      if (dx * dx + dy * dy < R * R) ++c;
    }
    for (uint32_t k = L.wrow[i]; k < L.wrow[i + 1]; ++k) {
      uint32_t w = L.wcol[k];
      double dx = w_.x[w] - g_.x[i], dy = w_.y[w] - g_.y[i];
      double R = 0.5 * (g_.d[i] + w_.d[w]);
      if (dx * dx + dy * dy < R * R) ++c;
    }
  }
  return c;
}

bool Simulation::inside(double x, double y) const {
  if (!hopper_scene_) return true;
  if (y >= hopper_.height_cm()) return false;   // at or above the lid
  const double ax = std::fabs(x);
  if (y < 0) {
    // falling out of the outlet: within a generous cone below it
    return ax < hopper_.outlet_edge_x(shape_) + 2.0 * (-y) + p_.d0_cm();
  }
  return ax < hopper_.wall_x(shape_, y);
}

uint64_t Simulation::state_hash() const {
  uint64_t h = 0xcbf29ce484222325ull;
  hash_bytes(h, &steps_, sizeof steps_);
  hash_bytes(h, g_.id.data(), g_.id.size() * sizeof(uint32_t));
  for (const auto* v : {&g_.x, &g_.y, &g_.vx, &g_.vy, &g_.omega})
    hash_bytes(h, v->data(), v->size() * sizeof(double));
  hash_bytes(h, nl_.ds.data(), nl_.ds.size() * sizeof(double));
  hash_bytes(h, nl_.wds.data(), nl_.wds.size() * sizeof(double));
  hash_bytes(h, w_.x.data(), w_.x.size() * sizeof(double));
  hash_bytes(h, w_.y.data(), w_.y.size() * sizeof(double));
  return h;
}

}  // namespace hopper
