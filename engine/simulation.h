// Simulation: the hopper, its grains and one time step.
//
// A step is velocity Verlet in the form LAMMPS's fix nve uses: half kick and
// drift, forces from the half-step velocities, half kick. The forces are the
// contact law of contact_law.h over the Verlet list (neighbor_list.h); the
// walls are fixed grains of infinite mass (hopper_walls.h) that move only
// while a live change of θ, D, r or the gate relaxes towards its target at a
// bounded speed. Grains that fall below the outlet leave (discharge) or are
// put back above the pile (recirculate); in_hopper() + removed() == N always.
//
// Determinism: the same Params, seed and sequence of live changes, applied
// at the same steps, give bit-identical states for any thread count. The
// phases write disjoint memory and every sum runs in a fixed order.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/hopper_walls.h"
#include "engine/neighbor_list.h"
#include "engine/params.h"
#include "engine/state.h"
#include "engine/thread_pool.h"

namespace hopper {

// A hand-made scene for tests and studies: grains and wall grains given
// explicitly instead of a hopper and a random fill.
struct Scene {
  struct Grain { double x, y, vx, vy, d; double omega = 0; };
  struct Wall { double x, y, d; };
  std::vector<Grain> grains;
  std::vector<Wall> walls;
  double gravity_x = 0, gravity_y = 0;   // cm/s²
  bool outflow = false;                  // remove grains below y_remove
  double y_remove_cm = -1e30;
};

// The collision time of two grains of these masses (wall: m_j = infinity),
// s; NaN where the contact is overdamped.
double collision_time_s(const ContactParams& c, double m_eff_g);

// Result of the time-step check.
struct TimeStepCheck {
  double dt_s, t_c_s;
  bool warn;     // dt > t_c/20
  bool refuse;   // dt > t_c/5
  std::string message;
};
TimeStepCheck check_time_step(const Params& p, double min_grain_mass_g);

class Simulation {
 public:
  // The hopper of `p`, filled at random (throws ParamError on bad input,
  // including a time step above the stability limit).
  explicit Simulation(const Params& p);
  // A hand-made scene with the contact law and run settings of `p`.
  Simulation(const Params& p, const Scene& scene);
  ~Simulation();

  void step();
  // Up to max_steps steps (at least one, for max_steps > 0), the same bits
  // as step() called as often, and returns how many it took. It stops after
  // a step in which grains left or came back, so in_hopper() is the same at
  // the start of every step it takes. With no observers and nothing
  // changing between the steps (no live change pending, the walls at rest,
  // the team's probe and balance not timing), it runs them as one batch,
  // until the list has to be rebuilt or grains leave: each grain's second
  // half kick goes on at once into the next step's half kick and drift (one
  // pass over the grains' arrays where step() takes two), and a team passes
  // from step to step in one wake, without the caller's join and wake in
  // between.
  int64_t run_batch(int64_t max_steps);
  // The same, with the grains' centres sampled after every step it takes,
  // as an observer would see them (the grains in the hopper, after the
  // outflow): sample(part, x_cm, y_cm, n) is called once or more a step,
  // with runs of the step's centres that together hold each grain once, in
  // no set order. The batch's threads sample their own grains in the batch
  // (part: the thread, 0 <= part < threads()), so that calls of different
  // parts run at once and calls of one part in step order, never at once;
  // a step's sampling ends before the next step's of that part begins, and
  // all of it before run_batch returns. It must not throw, nor touch the
  // simulation. The results are the same bits as without it.
  using Sampler = std::function<void(int part, const double* x_cm, const double* y_cm, size_t n)>;
  int64_t run_batch(int64_t max_steps, const Sampler& sample);
  int threads() const { return pool_->size(); }
  void run(int64_t steps) {
    while (steps > 0) steps -= run_batch(steps);
  }

  // live changes, applied at the start of the next step: any key of the
  // parameter table marked live ("hopper.theta_deg", "contact.mu", ...)
  void set(std::string_view key, double value);
  void set(std::string_view key, std::string_view text);
  // the gate: open at once; closing grows its grains at the wall speed
  void set_gate(bool closed);

  // the parameters the engine runs with: those given, with the fast
  // classroom mode's softening applied (effective_params in params.h)
  const Params& params() const { return p_; }
  const Grains& grains() const { return g_; }
  const WallGrains& walls() const { return w_; }
  // the list's skin: pairs within (d_i + d_j)/2 + skin are listed, cm
  double skin_cm() const { return skin_; }
  const HopperWalls& hopper() const { return hopper_; }
  const WallShape& wall_shape() const { return shape_; }        // current
  const WallShape& wall_target() const { return target_; }      // where it is going
  const NeighborList& neighbors() const { return nl_; }
  const TimeStepCheck& time_step_check() const { return dt_check_; }

  int64_t steps() const { return steps_; }
  double time_s() const { return static_cast<double>(steps_) * p_.run.dt_s; }
  int64_t total() const { return total_; }            // N
  int64_t in_hopper() const { return static_cast<int64_t>(g_.size()); }
  int64_t removed() const { return removed_; }        // discharge: grains out so far
  int64_t passed() const { return passed_; }          // grains through the outlet (both modes)
  int64_t reinserted() const { return reinserted_; }
  int64_t list_builds() const { return nl_.builds; }
  // run_batch's drifts, a thread's grains in a step each: those whose
  // decision to keep the list took a bound on the grains' moves rather than
  // the moves themselves (MoveBound, engine/integrate.h), and of those, the
  // ones whose bound fell short, so that the moves were computed after all
  int64_t drifts_bounded() const { return drifts_bounded_; }
  int64_t drifts_bounded_short() const { return drifts_bounded_short_; }
  // With more than one thread, the step uses the team only while it pays:
  // every kTeamPeriod steps, kTeamProbe steps alone and kTeamProbe on the
  // team are timed, in turns of kTeamTurn steps (alone first), so that a
  // machine whose speed changes during the probe slows both ways alike, and
  // the faster way by the median of its turns' times a step runs the rest
  // of the period (a small hopper, or a machine whose other cores are busy,
  // can be faster alone; a turn held up, as when the host takes a vCPU
  // away for a millisecond, moves the medians little); run_batch() runs
  // each turn's steps after its first as one batch, timed as a whole.
  // Results do not depend on it. Off: the team runs every step.
  void set_adaptive_team(bool on) { adaptive_team_ = on; }
  // One thread's batch over more than kFuseGrains grains, without
  // rotation, sums the forces of the pairs across blocks into a ring of
  // places rather than into arrays as long as the grains (col_ring_mask_
  // below): kAuto where the ring is at most an eighth of the grains (the
  // arrays then stream from memory on a large hopper, the ring stays in
  // the cache), kAlways wherever it can, kNever not. Results do not
  // depend on it. column_ring_size(): the last one-thread batch's ring
  // (0: none).
  enum class ColumnRing { kAuto, kAlways, kNever };
  void set_column_ring(ColumnRing mode) { column_ring_ = mode; }
  size_t column_ring_size() const { return column_ring_size_; }
  // Where that ring is, one thread's batch takes up to kWaveSteps steps
  // in one pass over the grains (a wave): step s+1 on the grains of one
  // range right after step s has moved every grain that range's pairs
  // read, and so on, each step's column sums in a ring of its own, so that
  // the later steps find the grains' arrays in the cache. A step joins the
  // wave only where the list's decision for it is known before the steps
  // before it are done: a bound of the grains' speeds from the contact law
  // (wave_room) shows that no grain can have moved far enough to expire
  // the list, nor below the outlet, by then; elsewhere the steps go one
  // at a time. The same operations either way: results do not depend on
  // it. set_wave_steps(1): no waves; wave_steps_run(): the steps taken in
  // waves so far. Waves are taken on hoppers of kWaveMinGrains grains and
  // more (set_wave_min_grains), where a step's arrays no longer fit the
  // caches: on the machine measured, waves were slower than steps one at a
  // time at 100,000 grains and no faster at 200,000 (docs/performance.md).
  static constexpr int kWaveSteps = 8;
  static constexpr size_t kWaveMinGrains = NeighborList::kShortTilesFrom;
  void set_wave_steps(int steps) { wave_steps_ = std::clamp(steps, 1, kWaveSteps); }
  void set_wave_min_grains(size_t grains) { wave_min_grains_ = grains; }
  int64_t wave_steps_run() const { return wave_steps_run_; }
  // A probe gives up on the team as soon as two or more turns on it are
  // done and the fastest of them is slower than `ratio` times the median
  // of the alone turns before (a machine whose other vCPU is busy
  // elsewhere can make a team step twenty times one alone): the rest of
  // the period runs alone. A period on the team whose batch (run_batch,
  // kTeamTurn steps or more) takes more than `ratio` times the probe's
  // median step alone is ended there, and the next period's probe starts
  // at once. Default kTeamGiveUp; infinity: never (every probe runs all
  // its turns, every period its steps); refused with std::invalid_argument
  // below 0 or NaN. teams_given_up() counts the probes and periods so
  // ended.
  void set_team_give_up(double ratio);
  int64_t teams_given_up() const { return teams_given_up_; }
  static constexpr double kTeamGiveUp = 3.0;
  // The clock, s, that the probe and the watch of the team read (empty:
  // the steady clock), for tests that make the team look slow or fast; the
  // probe reads it before and after each step or batch it times, after the
  // step count has moved on.
  void set_probe_clock(std::function<double()> seconds);
  // whether the last step ran on the team
  bool team_in_use() const { return team_now_; }
  // The team's split of the grains in step() (engine/team_split.h; a
  // team's batch has its own, batch_cross_cuts()): whole blocks of
  // NeighborList::kBlock grains, cuts[t] the first block of thread t. Every
  // kBalancePeriod steps the team's first kBalanceTimed steps are timed,
  // each thread's work apart from its waits, and the split moves toward
  // equal times (a thread on a slower core takes fewer blocks). Results do
  // not depend on the split. Off: the cuts stay where they are;
  // set_team_cuts() puts them (T + 1 cuts, 0 first, the blocks' count
  // last, or refused with std::invalid_argument).
  void set_team_balance(bool on) { team_balance_ = on; }
  void set_team_cuts(const std::vector<size_t>& cuts);
  const std::vector<size_t>& team_cuts() const { return team_cuts_; }
  // How a team's batch (run_batch) passes the grains between its threads:
  // on (the default), the threads wait for each other once a step, after
  // the drift. The force phase reads one copy of the grains' state while
  // the gathers write the other, and each thread takes the pairs of the
  // rows of the threads before it with its own grains itself (the same
  // law on the same numbers as the rows' thread: the same bits). Off, as
  // a step() on the team: the rows' thread leaves those pairs' forces in
  // the list's entries, and the grains that take them gather only after
  // its forces, a second wait a step. Results do not depend on it.
  void set_batch_cross(bool on) { batch_cross_ = on; }
  // Its split of the grains: cuts[t] the first grain of thread t, in
  // multiples of kCrossUnit grains (the last cut the grains' count), moved
  // after every batch toward equal times of the threads' work unless
  // set_team_balance(false); empty before the first such batch.
  // set_batch_cross_cuts() puts them (T + 1 cuts, 0 first, the grains'
  // count last, the others multiples of kCrossUnit, never decreasing, or
  // refused with std::invalid_argument).
  std::vector<size_t> batch_cross_cuts() const;
  void set_batch_cross_cuts(const std::vector<size_t>& cuts);
  static constexpr size_t kCrossUnit = 8;
  static constexpr int64_t kBalancePeriod = 1024, kBalanceTimed = 64;
  static constexpr int64_t kTeamPeriod = 8192, kTeamProbe = 128, kTeamTurn = 16;
  static_assert(kTeamProbe % kTeamTurn == 0 && 2 * kTeamProbe < kTeamPeriod);
  // Alone, a step takes the second half kick (and in a batch the next
  // drift) of every kFuseGrains grains as soon as their forces are done,
  // while their arrays are still in the cache (a grain's force sums are
  // complete once the rows of its block and the blocks before it are done,
  // and no later block's rows read its state): the same operations on the
  // same numbers as a phase over all grains after the forces. In a batch
  // over more than kFuseGrains grains their force sums go to a scratch of
  // that size, never out to memory.
  static constexpr size_t kFuseGrains = 16 * NeighborList::kBlock;

  // Where run_batch's time goes (`hopper bench --phases`): the wall time
  // of its parts, s (the steady clock), counted while phase timing is on
  // (off by default; results do not depend on it). A batch's steps are the
  // force phase, the kicks and the drift of each step; between batches
  // come the list's builds, the forces of the step whose drift expired the
  // list, and the outflow (grains below the outlet taken out or put back).
  struct PhaseTimes {
    double team_batches_s = 0, alone_batches_s = 0;   // batches on the team, on one thread
    double builds_s = 0;        // list builds after a batch (every eighth with a sort of the grains)
    double build_step_s = 0;    // the forces and kick of the step that expired the list
    double outflow_s = 0;       // after each batch
    double single_s = 0;        // steps one at a time (step(): no room for a batch), builds and all
    int64_t team_batches = 0, alone_batches = 0, builds = 0, single_steps = 0;
    int64_t batched_steps = 0;  // steps in batches, and the steps that expired the list
    // a team's batches with the cross split (set_batch_cross): each
    // thread's work apart from its waits in the steps timed for the split
    // (every kCrossTimed-th, busy_timed of them, out of busy_steps)
    std::vector<double> busy_s;
    int64_t busy_steps = 0, busy_timed = 0;
    PhaseTimes& operator+=(const PhaseTimes& o);   // every field added up
  };
  void set_phase_timing(bool on) { phase_timing_ = on; }
  const PhaseTimes& phase_times() const { return phases_; }
  void reset_phase_times() { phases_ = PhaseTimes{}; }

  double kinetic_energy_erg() const;     // translational + rotational
  double elastic_energy_erg() const;     // ½Y ξ² + ½k_s δs² over the contacts
  double potential_energy_erg() const;   // m g y
  double max_overlap_cm() const;         // largest grain-grain or grain-wall overlap
  // the normal force F_n of the pair in list entry k by the contact law at
  // the present positions and velocities, g cm/s² (0 apart; the list keeps
  // no per-pair forces between steps)
  double pair_normal_force(size_t k) const;
  int64_t contact_count() const;

  // is the grain at (x, y) inside the container (or below the outlet, falling)?
  bool inside(double x_cm, double y_cm) const;

  // a hash of every grain's id, position, velocity and spring: bit-identical
  // runs give equal hashes
  uint64_t state_hash() const;

  // called after every step (measurements)
  using Observer = std::function<void(const Simulation&)>;
  void add_observer(Observer o) { observers_.push_back(std::move(o)); }

  // clears a jam: adds `speed_cm_s` upwards to the velocity of every grain in
  // the hopper (y >= 0) within `radius_cm` of the outlet's centre; changes
  // velocities only. Returns the number of grains kicked (simulation_kick.cpp)
  int64_t kick_near_outlet(double radius_cm, double speed_cm_s);

  // put grains back to a state (checkpoints)
  Grains& mutable_grains() { return g_; }

 private:
  friend struct CheckpointAccess;  // engine/checkpoint.cpp saves and restores every field
  void init_common();
  void advance_walls();
  void invalidate();
  void rebuild();
  double kick_drift(size_t begin, size_t end, int64_t* below);
  // whether the list must be rebuilt before the forces, the largest squared
  // move of a grain since the last build being max_d2 (cm²)
  bool list_expired(double max_d2) const;
  // the largest squared move over the team's drift results, cm²
  double drift_max_d2() const;
  void team_jobs();
  // how many steps from now may run as one batch (run_batch), and whether
  // on the team; 0 where the next step is step()'s
  int64_t batch_room(bool& team) const;
  void batch_steps(int t, int threads);
  void compute_forces(size_t begin, size_t end);
  // The same, calling after(b, e) as soon as the forces of the grains
  // [b, e) are done, for every kFuseGrains grains from `begin` on (and the
  // rest at the end): their sums are complete then (a grain's column takes
  // entries only from the rows of its block and the blocks before), and no
  // later block's rows read their state. With sums_x, sums_y (kFuseGrains
  // each), those grains' force sums go there, b's at [0], rather than to
  // ax, ay, for after() to read before the next grains' overwrite them.
  template <class After>
  void compute_forces_then(size_t begin, size_t end, double* sums_x, double* sums_y,
                           After&& after);
  // one copy of the grains' moving state: the arrays' data
  struct StateView {
    double *x, *y, *vx, *vy, *omega;
  };
  StateView state_view() {
    return {g_.x.data(), g_.y.data(), g_.vx.data(), g_.vy.data(), g_.omega.data()};
  }
  // (kCross: the forces of a team's batch, where each thread takes the
  // pairs of other threads' rows with its grains itself, cross_forces(),
  // and leaves its own rows' pairs with later threads' grains to them)
  struct CrossEntries;
  template <bool kRotation, bool kSums, bool kCross, class After>
  void compute_forces_impl(size_t begin, size_t end, double* sums_x, double* sums_y,
                           const StateView& st, After&& after, CrossEntries* cross);
  // a team's batch, thread t of [b, e): the forces of the grains [b, e)
  // from the state s, the pairs of the rows before b with them first
  void compute_forces_cross(int t, size_t b, size_t e, const StateView& s);
  // the list's entries of the rows before b whose partner is in [b, e),
  // each partner's in entry order, and their springs now, into cross_[t]
  void find_cross(int t, size_t b, size_t e);
  // their forces on the partners, from the state s, into the partners'
  // column sums, each partner's in entry order: the same operations, the
  // same springs (kept in cross_[t], as the rows' thread keeps them in the
  // list), as the rows' thread
  // (kSame: those whose rows share the partner's block, which precede
  // the cut there, into the partner's own sums, after its wall forces)
  template <bool kRotation, bool kSame>
  void cross_forces(CrossEntries& cr, const StateView& s);
  // a team's batch: the gather of [b, e) from the state s into d, and with
  // drift_below the next step's half kick and drift (as gather_and_kick,
  // rows_from 0)
  double gather_kick_to(size_t b, size_t e, double half_dt, const StateView& s,
                        const StateView& d, int64_t* drift_below, double* drift_max_abs);
  // (rows_from: the grains whose columns take entries from rows before it,
  // another thread's, sum their column's entries rather than take their
  // column sums; 0: none)
  // With drift_below, it goes on at once into the next step's half kick and
  // drift (as kick_drift: the largest squared move returned, the grains
  // below y_remove_ in *drift_below; the accelerations not written, the
  // next force phase's to set), and with drift_max_abs too, the largest
  // squared drift speed returned instead and the largest coordinate after
  // the drift in *drift_max_abs (gather_kick_drift_speed_range); else it
  // returns 0.
  // (sums_x, sums_y: with drift_below, the force sums of [begin, end), the
  // first grain's at [0], rather than ax, ay)
  double gather_and_kick(size_t begin, size_t end, double half_dt, size_t rows_from,
                         int64_t* drift_below = nullptr, double* drift_max_abs = nullptr,
                         const double* sums_x = nullptr, const double* sums_y = nullptr);
  // one thread: the forces of every grain and their second half kick
  // (half = ½Δt, s), the accelerations left in ax, ay (kFuseGrains)
  void forces_and_kick(double half);
  void handle_outflow();
  void sample_all() const;   // every grain's centre to batch_sampler_, if any, as part 0
  bool reinsert(size_t slot);
  void remove_slots(const std::vector<uint32_t>& slots);
  void permute(const std::vector<uint32_t>& order);

  Params p_;
  HopperWalls hopper_;
  WallShape shape_, target_;
  WallGrains w_;
  std::vector<double> wvx_, wvy_;   // cm/s, wall grain velocities
  std::vector<double> row_tq_;      // g cm/s², per grain: F_t summed over its row (force to gather phase)
  // g cm/s², per grain: the pair forces across blocks where it is the
  // column (minus F for cx, cy; F_t for the torque), summed in entry order
  // by the force phase (or, on a team, the gather from the entries); zero
  // between steps
  BigVector<double> col_fx_, col_fy_, col_tq_;
  // one thread's batch: the force sums of kFuseGrains grains, x then y (dyn)
  std::vector<double> block_sums_;
  // and where the list reaches less far than the grains go (no rotation),
  // the column sums of its steps with those scratch sums: grain j's at
  // j & col_ring_mask_ of a ring of col_ring_mask_ + 1 (a power of two,
  // at least kFuseGrains past the list's reach, so that a grain's place
  // is summed and cleared by its gather before any row reaches the next
  // grain to take it), which stays in the cache where col_fx_, col_fy_
  // would stream from memory; 0: no ring. Zero between steps
  BigVector<double> ring_fx_, ring_fy_;
  size_t col_ring_mask_ = 0;
  // a wave (set_wave_steps): the rings of its steps after the first (each
  // swapped into ring_fx_, ring_fy_ for its ranges), and, while its force
  // phases run range by range, every row is the thread's (the list's
  // whole range for the pairs across blocks and the held bits)
  int wave_steps_ = kWaveSteps;
  size_t wave_min_grains_ = kWaveMinGrains;
  bool wave_pass_ = false;
  std::vector<BigVector<double>> wave_rx_, wave_ry_;
  int64_t wave_steps_run_ = 0;
  // what wave_room() bounds the contact forces with, of the list as it was
  // when taken (not fresh after a build, a change of the slots or a live
  // change): the most
  // listed partners (grains and walls) of a grain, the most of those over
  // its mass (1/g), the largest overlap of a listed pair then (cm), the
  // lowest centre then (cm), and the bound of the grains' moves since the
  // build then (cm)
  bool wave_figures_fresh_ = false;
  double wave_n_ = 0, wave_n_m_ = 0, wave_xi_ = 0, wave_lowest_ = 0, wave_b0_ = 0;
  std::vector<uint32_t> wave_partners_;   // wave_figures()'s count a grain
  void wave_figures(double bound_cm);
  // how many of the next `steps` steps (at least 1), the first at the
  // positions the last drift reached, may run in one wave: for each after
  // the first, the speeds of the drifts before it bounded from the last
  // drift's (squared, (cm/s)²) and the law's largest forces, and the
  // moves since the build from `bound_cm` and those speeds, short of
  // expiring the list, and every centre above the outlet line by more
  // than those moves and the moves before wave_figures()
  int wave_room(int steps, double bound_cm, double u2, double max_abs_cm);
  ColumnRing column_ring_ = ColumnRing::kAuto;   // set_column_ring()
  size_t column_ring_size_ = 0;
  // the ring's mask for one thread's batch over the list as it is (0: none)
  size_t col_ring_for_batch();
  // a team's batch: the second copy of the state (the copies take turns,
  // StateView), as many grains as the first
  BigVector<double> alt_x_, alt_y_, alt_vx_, alt_vy_, alt_omega_;
  // a team's batch: thread t's pairs of earlier threads' rows with its
  // grains (find_cross), and their springs, written by thread t alone
  struct alignas(64) CrossEntries {
    std::vector<uint32_t> k, same_k;   // the pairs across blocks, within the cut's block
    std::vector<double> ds, same_ds;   // cm
    double busy_s = 0;                 // s, the thread's work in the batch's timed steps
  };
  std::vector<CrossEntries> cross_;
  bool batch_cross_ = true;   // set_batch_cross()
  // a team's batch with cross: the cuts in units of kCrossUnit grains
  // (a cache line of each array: no line holds two threads' grains), moved
  // by the threads' times in every kCrossTimed-th step after each batch
  // (team_split.h), written by the caller only between batches
  std::vector<size_t> cross_cuts_;
  static constexpr int64_t kCrossTimed = 8;
  size_t cross_range_begin(int t, size_t n) const {
    return std::min(n, cross_cuts_[static_cast<size_t>(t)] * kCrossUnit);
  }
  Grains g_;
  NeighborList nl_;
  std::unique_ptr<ThreadPool> pool_;
  TimeStepCheck dt_check_{};

  double gx_ = 0, gy_ = 0;          // cm/s²
  double y_remove_ = -1e30;         // cm
  bool outflow_enabled_ = true;
  bool hopper_scene_ = true;
  bool need_rebuild_ = true;
  bool history_saved_ = false;
  bool walls_moving_ = false;
  double wall_disp_ = 0;            // cm, wall motion since the last build
  double skin_ = 0;                 // cm
  // the team's work of a step, made once (they capture the simulation
  // alone): the same jobs every step, so that a woken thread of the team
  // finds them in its cache (team_jobs())
  std::function<void(int)> team_drift_forces_, team_forces_, team_batch_;
  bool team_jobs_made_ = false;
  // a thread's results of its drift, a cache line each, written by that
  // thread alone
  struct alignas(64) DriftSlot {
    double max_d2 = 0;              // cm², the largest squared move since the build
    int64_t below = 0;              // grains below y_remove_
    double busy_s = 0;              // s, the thread's work in the timed steps (balance)
  };
  std::vector<DriftSlot> drift_;
  // the team's cuts in blocks (set_team_cuts), written by the caller only
  // when they change, and whether the threads time their work this step
  alignas(64) std::vector<size_t> team_cuts_;
  bool team_timing_ = false;
  bool phase_timing_ = false;
  static double phase_now();   // s, the steady clock
  PhaseTimes phases_;
  int64_t batch_max_ = 0;           // the steps the team's run_batch wake may take
  const Sampler* batch_sampler_ = nullptr;   // run_batch's, while it runs
  // thread t's count of its drifts in the batch that took the bound, and
  // of those whose bound fell short (a cache line each)
  struct alignas(64) BoundCount {
    int64_t bounded = 0, short_ = 0;
  };
  std::vector<BoundCount> batch_bounds_;
  size_t team_range_begin(int t, size_t n) const {
    return std::min(n, team_cuts_[static_cast<size_t>(t)] << NeighborList::kBlockShift);
  }
  // the cuts for the grains' count now (made even, or kept in proportion)
  void fit_team_cuts(size_t n, int threads);

  // Written by the calling thread between (or at the end of) its steps and
  // read by it alone: on cache lines of their own, apart from the members
  // above, which the team's threads read every step (a line the caller
  // writes every step would go back to another core at every read there).
  alignas(64) int64_t steps_ = 0;
  int64_t total_ = 0, removed_ = 0, passed_ = 0, reinserted_ = 0;
  int64_t rebuilds_since_sort_ = 0;
  uint64_t reinsert_counter_ = 0;
  bool alpha_stale_ = true;         // alpha may hold torques of a step with rotation
  int64_t below_outlet_ = 0;        // grains below y_remove_ after this step's drift
  // what the team's run_batch wake did (written by the caller's thread in it):
  // the steps it finished, whether it stopped at a drift that expired the
  // list (that step's forces still to come), and the grains below y_remove_
  // after its last drift
  int64_t batch_done_ = 0, batch_below_ = 0;
  bool batch_expired_ = false;
  int64_t drifts_bounded_ = 0, drifts_bounded_short_ = 0;   // the threads' BoundCounts summed
  bool adaptive_team_ = true;       // set_adaptive_team()
  bool team_now_ = false;           // this step runs on the team
  bool team_pays_ = true;           // the last probe's verdict
  int64_t team_clock_ = 0;          // steps into the probe period
  bool team_balance_ = true;        // set_team_balance()
  int64_t balance_timed_ = 0;       // team steps timed in this balance period
  // the probe's turn under way (turn_s_ over its turn_n_ timed steps),
  // and the time a step of each turn done so far, alone and on the team
  double turn_s_ = 0;
  int64_t turn_n_ = 0;
  static constexpr int kProbeTurns = static_cast<int>(kTeamProbe / kTeamTurn);
  std::array<double, kProbeTurns> alone_turns_{}, team_turns_{};
  int alone_turns_n_ = 0, team_turns_n_ = 0;
  double team_give_up_ = kTeamGiveUp;   // set_team_give_up()
  int64_t teams_given_up_ = 0;
  double team_alone_step_s_ = 0;   // the last whole probe's time a step alone, its turns' median (0: none)
  std::function<double()> probe_clock_;   // set_probe_clock()
  double probe_now() const;
  // the probe after its steps up to `clock` (team_clock_ then), the last
  // of them alone or on the team: the verdict at its end, or the team given
  // up at the end of a slow turn on it
  void probe_verdict(int64_t clock, bool team_turn);
  bool probe_off_ = false;   // this period's probe given up: its turns alone, untimed
  void tick_team_clock(int64_t steps);   // team_clock_ on, a new period's probe on
  void probe_anew();    // the probe's turns from the first, none given up
  void probe_again();   // a new period at once, its probe from its first turn
  std::vector<uint32_t> leaving_;   // slots below the outlet this step
  std::vector<double> reinsert_scratch_;
  std::vector<Observer> observers_;
};

}  // namespace hopper
