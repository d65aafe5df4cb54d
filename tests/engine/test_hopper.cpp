// The hopper as a whole: discharge and recirculation keep every grain
// accounted for and inside the walls, live changes never break it, and runs
// are deterministic.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/rng.h"
#include "engine/simulation.h"

using namespace hopper;

namespace {

// every grain inside the container, or falling out below the outlet
int64_t escaped(const Simulation& sim) {
  int64_t n = 0;
  const auto& g = sim.grains();
  for (size_t i = 0; i < g.size(); ++i)
    if (!sim.inside(g.x[i], g.y[i])) ++n;
  return n;
}

bool all_finite(const Simulation& sim) {
  const auto& g = sim.grains();
  for (size_t i = 0; i < g.size(); ++i)
    if (!std::isfinite(g.x[i]) || !std::isfinite(g.y[i]) || !std::isfinite(g.vx[i]) ||
        !std::isfinite(g.vy[i]))
      return false;
  return true;
}

}  // namespace

TEST(Hopper, DefaultHopperDischargesAndAccountsForEveryGrain) {
  Params p;  // the paper's Fig. 1 set-up
  Simulation sim(p);
  ASSERT_EQ(sim.total(), 1500);
  EXPECT_EQ(escaped(sim), 0);
  for (int k = 0; k < 40000; ++k) {
    sim.step();
    ASSERT_EQ(sim.in_hopper() + sim.removed(), sim.total()) << "step " << sim.steps();
    if (k % 10 == 0) {
      ASSERT_EQ(escaped(sim), 0) << "step " << sim.steps();
    }
  }
  EXPECT_GT(sim.removed(), 50) << "grains must leave through the outlet";
  EXPECT_EQ(sim.passed(), sim.removed());
  EXPECT_TRUE(all_finite(sim));
}

TEST(Hopper, RecirculationKeepsAllGrainsInTheHopper) {
  Params p;
  p.particles.count = 600;
  p.run.outflow = Outflow::Recirculate;
  Simulation sim(p);
  for (int k = 0; k < 40000; ++k) {
    sim.step();
    ASSERT_EQ(sim.in_hopper(), sim.total()) << "step " << sim.steps();
    if (k % 10 == 0) {
      ASSERT_EQ(escaped(sim), 0) << "step " << sim.steps();
    }
  }
  EXPECT_GT(sim.passed(), 20);
  EXPECT_EQ(sim.reinserted(), sim.passed());
  EXPECT_EQ(sim.removed(), 0);
}

TEST(Hopper, ClosedGateHoldsTheFillAndOpeningStartsTheFlow) {
  Params p;
  p.particles.count = 400;
  p.hopper.gate_closed = true;
  Simulation sim(p);
  sim.run(20000);
  EXPECT_EQ(sim.passed(), 0) << "a closed gate lets nothing through";
  sim.set_gate(false);
  sim.run(20000);
  EXPECT_GT(sim.passed(), 10);
}

TEST(Hopper, RandomLiveChangesNeverBreakTheSimulation) {
  Params p;
  p.particles.count = 500;
  p.run.outflow = Outflow::Recirculate;
  Simulation sim(p);
  Rng rng(99);
  const double d0 = p.d0_cm();
  double worst_overlap = 0;
  for (int block = 0; block < 25; ++block) {
    switch (block % 5) {
      case 0: sim.set("hopper.theta_deg", rng.uniform(20, 120)); break;
      case 1: sim.set("hopper.outlet_d0", rng.uniform(3, 10)); break;
      case 2: sim.set("hopper.roughness", rng.uniform(0, 0.8)); break;
      case 3: sim.set("contact.mu", rng.uniform(0, 0.8)); break;
      case 4: sim.set_gate(rng.coin()); break;
    }
    for (int k = 0; k < 2000; ++k) {
      sim.step();
      if (k % 20 == 0) {
        ASSERT_TRUE(all_finite(sim)) << "step " << sim.steps();
        ASSERT_EQ(escaped(sim), 0) << "step " << sim.steps();
        worst_overlap = std::max(worst_overlap, sim.max_overlap_cm());
      }
      ASSERT_EQ(sim.in_hopper() + sim.removed(), sim.total());
    }
  }
  EXPECT_LT(worst_overlap, 0.1 * d0) << "largest overlap " << worst_overlap / d0 << " d0";
}

TEST(Hopper, LiveChangesMoveTheWallsAtTheBoundedSpeed) {
  Params p;
  p.particles.count = 300;
  Simulation sim(p);
  const double x_before = sim.hopper().outlet_edge_x(sim.wall_shape());
  sim.set("hopper.outlet_d0", 12.0);
  sim.step();
  const double moved = sim.hopper().outlet_edge_x(sim.wall_shape()) - x_before;
  EXPECT_GT(moved, 0);
  EXPECT_LE(moved, p.run.wall_speed_cm_s * p.run.dt_s * 1.0001);
  // and it gets there
  sim.run(20000);
  EXPECT_DOUBLE_EQ(sim.wall_shape().outlet_cm, 12.0 * p.d0_cm());
}

TEST(Hopper, LiveChangeOutOfRangeIsRefusedAndChangesNothing) {
  Params p;
  p.particles.count = 200;
  Simulation sim(p);
  EXPECT_THROW(sim.set("hopper.theta_deg", 5.0), ParamError);
  EXPECT_THROW(sim.set("hopper.outlet_d0", 1000.0), ParamError);
  EXPECT_THROW(sim.set("particles.count", 10.0), ParamError);  // not live
  EXPECT_THROW(sim.set("contact.muu", 0.1), ParamError);
  EXPECT_DOUBLE_EQ(sim.params().hopper.theta_deg, 30.0);
  EXPECT_DOUBLE_EQ(sim.params().hopper.outlet_d0, 8.0);
}

namespace {
uint64_t run_hash(int64_t seed, int threads, bool live_change, bool adaptive_team = false) {
  Params p;
  p.particles.count = 600;
  p.particles.seed = seed;
  p.run.threads = threads;
  Simulation sim(p);
  sim.set_adaptive_team(adaptive_team);   // off: every step on the team
  sim.run(2000);
  if (live_change) {
    sim.set("hopper.theta_deg", 40.0);
    sim.set("contact.mu", 0.3);
  }
  sim.run(4000);
  return sim.state_hash();
}
}  // namespace

TEST(Determinism, SameSeedSameStateDifferentSeedDifferentState) {
  const uint64_t a = run_hash(1, 1, true);
  EXPECT_EQ(a, run_hash(1, 1, true));
  EXPECT_NE(a, run_hash(2, 1, true));
  EXPECT_NE(a, run_hash(1, 1, false));
}

TEST(Determinism, BitIdenticalForOneAndTwoThreads) {
  const uint64_t alone = run_hash(3, 1, true);
  EXPECT_EQ(alone, run_hash(3, 2, true));
  // the team used only while it pays: some steps alone, some on the team
  EXPECT_EQ(alone, run_hash(3, 2, true, true));
}

TEST(Determinism, AHopperWiderThanATileBitIdenticalForOneAndTwoThreads) {
  // the grains sorted by tiles of cells (NeighborList::bin): the blocks and
  // the team's split then fall across tiles
  const auto hash = [](int threads) {
    Params p;
    p.particles.count = 2500;
    p.particles.seed = 5;
    p.hopper.width_d0 = 120;
    p.run.threads = threads;
    Simulation sim(p);
    EXPECT_GT(sim.neighbors().grid.nx, NeighborList::kTile);
    sim.set_adaptive_team(false);   // every step on the team
    sim.run(1500);
    sim.set("hopper.theta_deg", 40.0);
    sim.run(6000);
    EXPECT_GT(sim.list_builds(), 8);   // the first build sorts, and every eighth
    return sim.state_hash();
  };
  EXPECT_EQ(hash(1), hash(2));
}

TEST(Determinism, TheTeamIsProbedInTurnsWithRunningAlone) {
  Params p;
  p.particles.count = 600;
  p.run.threads = 2;
  Simulation sim(p);
  // (all its turns, however slow the team is on this machine)
  sim.set_team_give_up(std::numeric_limits<double>::infinity());
  // in turns: kTeamTurn steps alone, kTeamTurn on the team, until each way
  // has had kTeamProbe steps
  int64_t on_team = 0;
  for (int64_t k = 0; k < 2 * Simulation::kTeamProbe; ++k) {
    sim.step();
    ASSERT_EQ(sim.team_in_use(), (k / Simulation::kTeamTurn) % 2 == 1) << "step " << k;
    on_team += sim.team_in_use();
  }
  EXPECT_EQ(on_team, Simulation::kTeamProbe);
  // then the way the probe found faster, for the rest of the period
  sim.step();
  const bool verdict = sim.team_in_use();
  for (int k = 0; k < 200; ++k) {
    sim.step();
    ASSERT_EQ(sim.team_in_use(), verdict) << "step " << k;
  }
  sim.set_adaptive_team(false);
  sim.step();
  EXPECT_TRUE(sim.team_in_use());
  Params one = p;
  one.run.threads = 1;
  Simulation alone(one);
  alone.set_adaptive_team(false);
  alone.step();
  EXPECT_FALSE(alone.team_in_use());
}

namespace {

// A probe's clock for tests: each step costs `alone` s alone and `team` s on
// the team, each list build `build` s (on the team: `team_build`), read as
// the simulation reads it (before and after each step, batch or build it
// times), so that a test decides how fast each way looks
struct ProbeClock {
  const Simulation* sim = nullptr;
  double t = 0, alone = 2.0, team = 1.0, build = 0.0, team_build = 0.0;
  int64_t last = 0, last_builds = 0;
  int64_t builds_on_team = 0;   // builds the clock charged at team_build
  double operator()() {
    const bool on_team = sim->team_in_use();
    t += static_cast<double>(sim->steps() - last) * (on_team ? team : alone);
    const int64_t b = sim->list_builds() - last_builds;
    t += static_cast<double>(b) * (on_team ? team_build : build);
    if (on_team) builds_on_team += b;
    last = sim->steps();
    last_builds = sim->list_builds();
    return t;
  }
};

void use_clock(Simulation& sim, ProbeClock& c) {
  c.sim = &sim;
  c.last = sim.steps();
  c.last_builds = sim.list_builds();
  sim.set_probe_clock([&c] { return c(); });
}

// the hopper of the probe's tests: 600 grains, two threads
Params small_team() {
  Params p;
  p.particles.count = 600;
  p.run.threads = 2;
  return p;
}

// `count` batches of up to 1000 steps: how many of their steps ran on the team
int64_t steps_on_team(Simulation& sim, int count) {
  int64_t on_team = 0;
  for (int k = 0; k < count; ++k) on_team += sim.run_batch(1000) * sim.team_in_use();
  return on_team;
}

// runs `sim` in batches to step `end`, each batch's first step and whether
// it ran on the team handed to `seen`
template <class Seen>
void batches_to(Simulation& sim, int64_t end, Seen&& seen) {
  while (sim.steps() < end) {
    const int64_t k = sim.steps();
    const int64_t done = sim.run_batch(end - k);
    seen(k, done, sim.team_in_use());
  }
}

}  // namespace

TEST(Determinism, ATeamThatSlowsDownIsProbedAgainAtOnce) {
  // the probe finds the team twice as fast; then the team slows to five
  // times a step alone: the first batch of kTeamTurn steps or more on it
  // ends the period there, and a new probe starts at once: a turn alone,
  // a turn on the team, a turn alone, a second turn on the team, after
  // which the probe gives up (both its team turns over 3 times the alone
  // ones) and the rest of the new period runs alone; the period after
  // probes again
  Simulation sim(small_team());
  ProbeClock clock;
  use_clock(sim, clock);
  const int64_t P = Simulation::kTeamPeriod, T = Simulation::kTeamTurn;
  batches_to(sim, 2 * Simulation::kTeamProbe, [](int64_t, int64_t, bool) {});
  EXPECT_GT(steps_on_team(sim, 5), 0);   // the probe's verdict: the team
  EXPECT_EQ(sim.teams_given_up(), 0);
  clock.team = 10.0;
  int64_t long_batches = 0;
  while (sim.teams_given_up() == 0 && sim.steps() < P) {
    const int64_t done = sim.run_batch(P - sim.steps());
    long_batches += sim.team_in_use() && done >= T;
  }
  ASSERT_EQ(sim.teams_given_up(), 1);
  EXPECT_EQ(long_batches, 1);   // the first long batch on the slow team
  const int64_t S = sim.steps();
  // the new probe's turns, then alone
  int64_t wrong = 0;
  batches_to(sim, S + P, [&](int64_t k, int64_t done, bool team) {
    const int64_t turn = (k - S) / T;
    const bool want = turn == 1 || turn == 3;
    wrong += team != want;
    EXPECT_LE((k - S) % T + done, turn < 4 ? T : P) << "step " << k;
  });
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(sim.teams_given_up(), 2);
  // the next period's probe: alone, then on the team
  int64_t probed_team = 0;
  batches_to(sim, S + P + 2 * T, [&](int64_t k, int64_t, bool team) {
    if (k >= S + P + T) probed_team += team;
    else EXPECT_FALSE(team) << "step " << k;
  });
  EXPECT_GT(probed_team, 0);
}

TEST(Determinism, AHeldUpTurnOrBatchDoesNotEndTheTeam) {
  // one turn of the probe on the team held up (fifty times a step alone,
  // as when the host takes a vCPU away): the probe goes on, and its
  // verdict by the turns' medians is the team, twice as fast; then one
  // batch of the period held up the same way: a new probe at once, which
  // finds the team fast again
  Simulation sim(small_team());
  ProbeClock clock;
  use_clock(sim, clock);
  const int64_t T = Simulation::kTeamTurn;
  batches_to(sim, 2 * Simulation::kTeamProbe, [&](int64_t k, int64_t, bool) {
    // the first team turn's steps cost what the clock says when it reads
    // them, after the batch: held up during the first team turn only
    clock.team = k + 1 < 2 * T ? 100.0 : 1.0;
  });
  EXPECT_EQ(sim.teams_given_up(), 0);
  clock.team = 1.0;
  EXPECT_GT(steps_on_team(sim, 5), 0);
  // a batch held up
  int64_t held = 0;
  const int64_t limit = sim.steps() + Simulation::kTeamPeriod;
  while (held == 0 && sim.steps() < limit) {
    clock.team = 100.0;
    const int64_t done = sim.run_batch(1000);
    clock.team = 1.0;
    held += sim.team_in_use() && done >= T;
  }
  ASSERT_EQ(held, 1);
  EXPECT_EQ(sim.teams_given_up(), 1);
  const int64_t S = sim.steps();
  bool last_team = false;
  batches_to(sim, S + 2 * Simulation::kTeamProbe + 4 * T,
             [&](int64_t, int64_t, bool team) { last_team = team; });
  EXPECT_TRUE(last_team);
  EXPECT_EQ(sim.teams_given_up(), 1);
}

TEST(Determinism, ListBuildsAreLeftOutOfTheTeamsTimes) {
  // every list build on the team costs the clock a million seconds, a step
  // nothing more than alone: left out of the probe's turns and the watch's
  // batches, the builds move neither (the team, twice as fast, runs the
  // period, never given up); builds did fall on the team
  Simulation sim(small_team());
  ProbeClock clock;
  clock.team_build = 1e6;
  use_clock(sim, clock);
  batches_to(sim, Simulation::kTeamPeriod / 2, [](int64_t, int64_t, bool) {});
  EXPECT_EQ(sim.teams_given_up(), 0);
  EXPECT_TRUE(sim.team_in_use());
  EXPECT_GT(clock.builds_on_team, 2) << "builds " << sim.list_builds();
}

TEST(Determinism, AProbeGivesUpOnATeamFarSlowerThanAlone) {
  // a give-up ratio of 0: every team turn is "too slow", so each probe ends
  // after its second turn on the team and the rest of its period runs
  // alone; the next period probes again (by the batches). step() and
  // run_batch alike, and the same bits as a team on every step
  Params p;
  p.particles.count = 600;
  p.run.threads = 2;
  for (bool batches : {false, true}) {
    SCOPED_TRACE(batches ? "run_batch" : "step");
    Simulation sim(p), ref(p);
    sim.set_team_give_up(0.0);
    ref.set_adaptive_team(false);
    const int64_t T = Simulation::kTeamTurn, P = Simulation::kTeamPeriod;
    // (step() by step() through the first probe only; the batches on
    // into the next period's)
    const int64_t end = batches ? P + 6 * T : 6 * T;
    int64_t wrong = 0;
    while (sim.steps() < end) {
      const int64_t k = sim.steps() % P;
      const int64_t done = batches ? sim.run_batch(end - sim.steps()) : (sim.step(), 1);
      // (a batch runs alone or on the team throughout)
      const bool want = (k >= T && k < 2 * T) || (k >= 3 * T && k < 4 * T);
      wrong += sim.team_in_use() != want;
      if (sim.team_in_use() != want && wrong < 5)
        ADD_FAILURE() << "step " << sim.steps() << ": on the team " << sim.team_in_use();
      if (batches) {
        ASSERT_LE(k + done, k < 4 * T ? (k / T + 1) * T : P) << "step " << k;
      }
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(sim.teams_given_up(), batches ? 2 : 1);
    ref.run(sim.steps());
    EXPECT_EQ(sim.state_hash(), ref.state_hash());
  }
  Simulation sim(p);
  EXPECT_THROW(sim.set_team_give_up(-1.0), std::invalid_argument);
  EXPECT_THROW(sim.set_team_give_up(std::nan("")), std::invalid_argument);
  EXPECT_EQ(sim.teams_given_up(), 0);
}

namespace {

// run_batch(m) on `b` against step() on its twin `a`, m going through
// `sizes` until `steps` steps: after every call the same bits and step
// count, and the grains in the hopper the same at the start of each step
// the call took; returns the calls that took more than one step
int64_t batches_against_steps(Simulation& a, Simulation& b, int64_t steps,
                              const std::vector<int64_t>& sizes, int64_t live_change_at = -1) {
  int64_t multi = 0;
  for (size_t c = 0; b.steps() < steps; ++c) {
    if (b.steps() >= live_change_at && live_change_at >= 0) {
      a.set("hopper.theta_deg", 40.0);
      b.set("hopper.theta_deg", 40.0);
      live_change_at = -1;
    }
    const int64_t m = sizes[c % sizes.size()];
    const int64_t in = b.in_hopper();
    const int64_t done = b.run_batch(m);
    EXPECT_GE(done, 1);
    EXPECT_LE(done, m);
    for (int64_t k = 0; k < done; ++k) {
      EXPECT_EQ(a.in_hopper(), in) << "step " << a.steps() << " of a batch from " << in << " grains";
      a.step();
    }
    EXPECT_EQ(a.steps(), b.steps());
    if (a.state_hash() != b.state_hash()) {
      ADD_FAILURE() << "state differs after step " << b.steps() << " (a batch of " << done << ")";
      return multi;
    }
    multi += done > 1;
  }
  return multi;
}

Params batch_params(int threads, bool rotation) {
  Params p;
  p.particles.count = 600;   // three blocks: one a thread on three
  p.particles.seed = 11;
  p.run.threads = threads;
  p.contact.rotation = rotation;
  return p;
}

}  // namespace

TEST(Batch, RunBatchIsItsStepsOneByOne) {
  for (int threads : {1, 2, 3})
    for (bool rotation : {false, true}) {
      if (threads == 3 && rotation) continue;   // (three threads on two cores are slow)
      SCOPED_TRACE(std::to_string(threads) + " threads, rotation " + (rotation ? "on" : "off"));
      const Params p = batch_params(threads, rotation);
      Simulation a(p), b(p);
      a.set_adaptive_team(false);   // every step on the team (where there is one)
      b.set_adaptive_team(false);
      // up to the start of the discharge (grains leave from about step 9,500)
      for (int k = 0; k < 9000; ++k) a.step();
      for (int k = 0; k < 9000; ++k) b.step();
      const int64_t builds = b.list_builds();
      // a live change at step 11,000: the walls move for a while (no batches then)
      const int64_t multi = batches_against_steps(a, b, 14000, {1, 2, 5, 37, 400}, 11000);
      // the batches stopped at list builds and at grains leaving
      EXPECT_GT(b.list_builds() - builds, 3);
      EXPECT_GT(b.removed(), 0);
      EXPECT_GT(multi, 10);   // many steps in one batch
      // most drifts kept the list on a bound of the moves; near each build
      // the bound fell short and the moves were computed
      EXPECT_EQ(a.drifts_bounded(), 0);
      EXPECT_GT(b.drifts_bounded(), 1000);
      EXPECT_GT(b.drifts_bounded_short(), 3);
    }
}

namespace {

// A packing of cols x rows grains of diameter d (cm) in a box of wall
// grains under gravity: the floor at y = 0, the sides at x = -s and
// x = cols s, grain centres s = 0.995 d apart (squeezed) and speeds that
// differ from grain to grain (a stir of up to 1 cm/s).
Scene squeezed_packing(int cols, int rows, double d) {
  Scene scene;
  scene.gravity_y = -981.0;
  const double sp = 0.995 * d;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double vx = std::sin(0.7 * c + 1.3 * r), vy = std::cos(1.1 * c - 0.4 * r);   // cm/s
      scene.grains.push_back({sp * c, sp * (r + 1), vx, vy, d});
    }
  for (int c = -1; c <= cols; ++c) scene.walls.push_back({sp * c, 0.0, d});
  for (int r = 1; r <= rows + 5; ++r) {
    scene.walls.push_back({-sp, sp * r, d});
    scene.walls.push_back({sp * cols, sp * r, d});
  }
  return scene;
}

// `steps` steps of `sim`: in batches (run), or one at a time (step)
void advance(Simulation& sim, int steps, bool batches) {
  if (batches) {
    sim.run(steps);
  } else {
    for (int k = 0; k < steps; ++k) sim.step();
  }
}

// the listed grain pairs that touch
int64_t touching_pairs(const Simulation& sim) {
  int64_t count = 0;
  for (size_t k = 0; k < sim.neighbors().col.size(); ++k) count += sim.pair_normal_force(k) != 0.0;
  return count;
}

}  // namespace

TEST(Batch, APackingOfSeveralFusedRangesHasTheBitsOfTheTeamsPhases) {
  // more grains than kFuseGrains: alone, step() and the batches kick (and
  // drift) each range of grains as soon as its forces are done, the
  // batches with the force sums in a scratch; the team does each phase
  // over its grains before the next. A packing squeezed on a floor, every
  // grain pressed against its neighbours (pairs within and across blocks,
  // tiles and ranges), under gravity, with a stir: the same bits all three
  // ways.
  for (bool rotation : {false, true}) {
    SCOPED_TRACE(std::string("rotation ") + (rotation ? "on" : "off"));
    const auto hash = [rotation](int threads, bool batches) {
      Params p;
      p.run.threads = threads;
      p.run.skin_d0 = 0.1;
      p.contact.rotation = rotation;
      Simulation sim(p, squeezed_packing(100, 50, p.d0_cm()));
      EXPECT_GT(static_cast<size_t>(sim.in_hopper()), Simulation::kFuseGrains);
      sim.set_adaptive_team(false);   // every step on the team (where there is one)
      advance(sim, 50, batches);
      EXPECT_GT(touching_pairs(sim), 3 * sim.in_hopper() / 2);   // pressed together
      advance(sim, 2950, batches);   // the packing springs apart, falls back, collides
      EXPECT_GT(sim.list_builds(), 3);   // through list builds
      EXPECT_GT(touching_pairs(sim), 0);
      return sim.state_hash();
    };
    const uint64_t team = hash(2, false);
    EXPECT_EQ(hash(1, false), team);
    EXPECT_EQ(hash(1, true), team);
  }
}

TEST(Batch, TheColumnRingKeepsTheBitsOfTheColumnArrays) {
  // one thread's batches over a packing taller than the column ring (the
  // sums of the pairs across blocks, grain j's at j & mask): the ring
  // wraps, every place taken by grains a ring apart in turn, with the same
  // bits as the batches without it and as step(), whose column sums are
  // arrays over all the grains. A packing squeezed on a floor, 60 grains
  // wide (plain row order: the list reaches about a row up the slots), 200
  // rows high, under gravity, with a stir.
  const auto hash = [](Simulation::ColumnRing ring, bool batches, size_t* ring_size) {
    Params p;
    p.run.threads = 1;
    p.run.skin_d0 = 0.1;
    Simulation sim(p, squeezed_packing(60, 200, p.d0_cm()));
    sim.set_column_ring(ring);
    advance(sim, 50, batches);
    EXPECT_GT(touching_pairs(sim), 3 * sim.in_hopper() / 2);   // pressed together
    advance(sim, 950, batches);
    EXPECT_GT(sim.list_builds(), 2);   // through list builds
    *ring_size = sim.column_ring_size();
    return sim.state_hash();
  };
  size_t none = 0, never = 1, automatic = 1, always = 0;
  const uint64_t steps = hash(Simulation::ColumnRing::kAlways, false, &none);
  EXPECT_EQ(none, 0u);   // step() has no ring
  EXPECT_EQ(hash(Simulation::ColumnRing::kNever, true, &never), steps);
  EXPECT_EQ(never, 0u);
  EXPECT_EQ(hash(Simulation::ColumnRing::kAlways, true, &always), steps);
  // a ring of whole ranges of kFuseGrains, shorter than the packing
  EXPECT_GE(always, 2 * Simulation::kFuseGrains);
  EXPECT_EQ(always % Simulation::kFuseGrains, 0u);
  EXPECT_LT(always, 12000u);
  // on its own, the ring is taken only where it is at most an eighth of
  // the grains
  EXPECT_EQ(hash(Simulation::ColumnRing::kAuto, true, &automatic), steps);
  EXPECT_EQ(automatic, 0u);
}

TEST(Batch, AWaveOfStepsKeepsTheBitsOfStepsOneAtATime) {
  // one thread's batches in waves of steps (set_wave_steps: each step on a
  // range of grains once the step before has moved every grain its pairs
  // read) over the packing above, its floor open under its middle ten
  // grains, which are thrown down and taken out below the floor's centre
  // line, and through list builds: the same bits as steps one at a time
  // and as batches without waves. The waves take most steps, but stop
  // short of each build and of each grain's leaving, where the bound of
  // the speeds (Simulation::wave_room) cannot keep the list, nor every
  // grain above the line, for the steps after the first.
  const auto run = [](int wave, bool batches, int64_t* in_waves, int64_t* left,
                      size_t min_grains = 0) {
    Params p;
    p.run.threads = 1;
    p.run.skin_d0 = 0.1;
    const double d = p.d0_cm();
    Scene scene = squeezed_packing(60, 200, d);
    std::erase_if(scene.walls, [&](const Scene::Wall& w) {
      return w.y == 0.0 && std::abs(w.x - 29.5 * 0.995 * d) < 5.0 * d;
    });
    for (Scene::Grain& g : scene.grains)
      if (std::abs(g.x - 29.5 * 0.995 * d) < 5.0 * d && g.y < 10.0 * d) g.vy -= 30.0;   // cm/s
    scene.outflow = true;
    scene.y_remove_cm = 0.0;
    Simulation sim(p, scene);
    sim.set_column_ring(Simulation::ColumnRing::kAlways);
    sim.set_wave_min_grains(min_grains);   // (on their own, waves wait for larger hoppers)
    sim.set_wave_steps(wave);
    advance(sim, 3000, batches);
    EXPECT_GT(sim.list_builds(), 2);   // through list builds
    *in_waves = sim.wave_steps_run();
    *left = 60 * 200 - sim.in_hopper();
    return sim.state_hash();
  };
  int64_t in_waves = -1, left = -1;
  const uint64_t steps = run(Simulation::kWaveSteps, false, &in_waves, &left);
  EXPECT_EQ(in_waves, 0);   // step() takes no waves
  EXPECT_GT(left, 10);      // grains taken out
  int64_t none = -1, left_none = -1;
  EXPECT_EQ(run(1, true, &none, &left_none), steps);
  EXPECT_EQ(none, 0);
  int64_t waves = -1, left_waves = -1;
  EXPECT_EQ(run(Simulation::kWaveSteps, true, &waves, &left_waves), steps);
  EXPECT_EQ(left_waves, left);
  EXPECT_GT(waves, 1000);   // most steps in waves (1,632)
  EXPECT_LT(waves, 2990);   // not those the bound refused
  // on its own, a hopper of 12,000 grains takes no waves
  int64_t small = -1, left_small = -1;
  EXPECT_EQ(run(Simulation::kWaveSteps, true, &small, &left_small, Simulation::kWaveMinGrains),
            steps);
  EXPECT_EQ(small, 0);
}

TEST(Batch, TheProbeAndTheBalanceKeepTheirSteps) {
  // the team probed against running alone, and its split balanced, as with
  // step(): over a whole probe period, the same bits
  // (which way the probe finds faster depends on the machine; either way
  // the batches stop at the probe, and alone at the step that moves the
  // team's cuts; on the team, the batches move their own)
  const Params p = batch_params(2, false);
  Simulation a(p), b(p);
  const int64_t multi =
      batches_against_steps(a, b, Simulation::kTeamPeriod + 600, {700, 3, 1000});
  EXPECT_GT(multi, 5);
  EXPECT_GT(b.list_builds(), 5);
}

TEST(Batch, TheProbesTurnsRunAsBatches) {
  // the probe's turns, alone and on the team by turns: each turn's first
  // step is step()'s, the rest one batch, alone or on the team as the turn
  // is, never past the turn's end
  const Params p = batch_params(2, false);
  Simulation sim(p);
  sim.set_team_give_up(std::numeric_limits<double>::infinity());
  int64_t multi = 0;
  while (sim.steps() < 2 * Simulation::kTeamProbe) {
    const int64_t k = sim.steps() % Simulation::kTeamPeriod, into = k % Simulation::kTeamTurn;
    const int64_t done = sim.run_batch(1000);
    ASSERT_GE(done, 1);
    ASSERT_LE(done, into == 0 ? 1 : Simulation::kTeamTurn - into) << "step " << k;
    EXPECT_EQ(sim.team_in_use(), (k / Simulation::kTeamTurn) % 2 == 1) << "step " << k;
    multi += done > 1;
  }
  EXPECT_EQ(sim.steps(), 2 * Simulation::kTeamProbe);
  EXPECT_GT(multi, 8);
  // then the way the probe found faster, in batches as long as they go
  int64_t longest = 0;
  for (int c = 0; c < 20; ++c) longest = std::max(longest, sim.run_batch(1000));
  EXPECT_GT(longest, Simulation::kTeamTurn);
}

TEST(Batch, PhaseTimesAddUpTheBatchesAndWhatComesBetween) {
  // with phase timing, the wall time of run_batch's parts: the batches on
  // the team and alone (the probe's turns), the list builds after them,
  // the steps taken one at a time; every step counted once, the parts
  // within the time the calls took, each team thread's work timed; the
  // same bits as without, where nothing is counted
  const Params p = batch_params(2, false);
  Simulation timed(p), plain(p);
  timed.set_phase_timing(true);
  constexpr int64_t kSteps = 3000;
  const auto t0 = std::chrono::steady_clock::now();
  while (timed.steps() < kSteps) timed.run_batch(kSteps - timed.steps());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  while (plain.steps() < kSteps) plain.run_batch(kSteps - plain.steps());
  EXPECT_EQ(timed.state_hash(), plain.state_hash());

  const Simulation::PhaseTimes& t = timed.phase_times();
  EXPECT_EQ(t.batched_steps + t.single_steps, kSteps);
  EXPECT_GT(t.team_batches, 0);
  EXPECT_GT(t.alone_batches, 0);   // the probe's turns alone
  EXPECT_GT(t.single_steps, 0);    // each turn's first step
  EXPECT_GT(t.builds, 0);
  EXPECT_LE(t.builds, timed.list_builds());
  for (double s : {t.team_batches_s, t.alone_batches_s, t.builds_s, t.build_step_s, t.single_s})
    EXPECT_GT(s, 0.0);
  EXPECT_GE(t.outflow_s, 0.0);
  const double parts = t.team_batches_s + t.alone_batches_s + t.builds_s + t.build_step_s +
                       t.outflow_s + t.single_s;
  EXPECT_LE(parts, wall);
  ASSERT_EQ(t.busy_s.size(), 2u);
  EXPECT_GT(t.busy_timed, 0);
  EXPECT_LE(t.busy_timed, t.busy_steps);
  for (double b : t.busy_s) {
    EXPECT_GT(b, 0.0);
    EXPECT_LE(b, t.team_batches_s);
  }

  const Simulation::PhaseTimes& none = plain.phase_times();
  EXPECT_EQ(none.team_batches + none.alone_batches + none.builds + none.single_steps, 0);
  EXPECT_EQ(none.team_batches_s + none.alone_batches_s + none.builds_s + none.single_s, 0.0);
  EXPECT_TRUE(none.busy_s.empty());
  // (rounds added up, as `hopper bench --phases` adds them)
  Simulation::PhaseTimes twice = t;
  twice += t;
  EXPECT_EQ(twice.batched_steps, 2 * t.batched_steps);
  EXPECT_EQ(twice.team_batches + twice.alone_batches, 2 * (t.team_batches + t.alone_batches));
  EXPECT_DOUBLE_EQ(twice.builds_s, 2 * t.builds_s);
  EXPECT_DOUBLE_EQ(twice.busy_s[1], 2 * t.busy_s[1]);
  EXPECT_EQ(twice.busy_timed, 2 * t.busy_timed);
  timed.reset_phase_times();
  EXPECT_EQ(timed.phase_times().batched_steps, 0);
  EXPECT_EQ(timed.phase_times().team_batches_s, 0.0);
}

TEST(Batch, ABoundThatFallsShortHasTheMovesComputed) {
  // a grain rattling between two wall grains (elastic, frictionless): the
  // bound of its moves, a sum of its speeds step by step, grows while its
  // move does not, and falls short again and again; the moves computed
  // then keep the list as step() keeps it, and the bound begins anew
  Params p;
  p.contact.gamma_hz = 0.0;
  p.contact.mu = 0.0;
  const double d = p.d0_cm(), gap = 0.02 * d;
  Scene scene;
  scene.grains.push_back({0.0, 0.0, 20.0, 0.0, d});
  scene.grains.push_back({0.0, 3.0 * d, 0.0, 0.0, d});   // at rest
  scene.walls.push_back({-(d + gap), 0.0, d});
  scene.walls.push_back({d + gap, 0.0, d});
  Simulation a(p, scene), b(p, scene);
  const double e0 = b.kinetic_energy_erg();
  batches_against_steps(a, b, 20000, {1000});
  EXPECT_EQ(b.list_builds(), a.list_builds());
  EXPECT_EQ(b.list_builds(), 1);   // the first; the grain never moves a skin
  EXPECT_GT(b.kinetic_energy_erg() + b.elastic_energy_erg(), 0.9 * e0);   // still rattling
  EXPECT_GT(b.drifts_bounded_short(), 5);
  EXPECT_GT(b.drifts_bounded(), 10 * b.drifts_bounded_short());
}

TEST(Batch, ObserversSeeEveryStep) {
  const Params p = batch_params(2, false);
  Simulation sim(p);
  sim.set_adaptive_team(false);
  std::vector<int64_t> seen;
  sim.add_observer([&](const Simulation& s) { seen.push_back(s.steps()); });
  EXPECT_EQ(sim.run_batch(50), 1);   // one step at a time, each observed
  sim.run(99);
  ASSERT_EQ(seen.size(), 100u);
  for (size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k], static_cast<int64_t>(k) + 1);
  EXPECT_EQ(sim.run_batch(0), 0);
}

TEST(TimeStep, AboveTheStabilityLimitIsRefused) {
  Params p;
  p.run.dt_s = 5e-5;  // t_c of the lightest grains is about 5e-5 s
  try {
    Simulation sim(p);
    FAIL() << "dt = 5e-5 s accepted";
  } catch (const ParamError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("run.dt_s"), std::string::npos) << m;
    EXPECT_NE(m.find("t_c"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed"), std::string::npos) << m;
  }
  // the paper's step passes (with a warning for the lightest grains)
  Params ok;
  ok.particles.count = 100;
  EXPECT_NO_THROW(Simulation{ok});
  Params mono = ok;
  mono.particles.polydispersity = 0;
  Simulation sim(mono);
  EXPECT_FALSE(sim.time_step_check().warn) << sim.time_step_check().message;
}
