// The team's split of the grains (engine/team_split.h): even at first, kept
// in proportion when grains leave, moved by the threads' measured times
// toward equal times; and a step's results the same for any split.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/simulation.h"
#include "engine/team_split.h"
#include "tests/engine/lattice_scene.h"

using namespace hopper;

namespace {

size_t blocks_of(const std::vector<size_t>& cuts, size_t t) { return cuts[t + 1] - cuts[t]; }

}  // namespace

TEST(TeamSplit, EvenCutsAreTheListsSplit) {
  EXPECT_EQ(even_cuts(6, 2), (std::vector<size_t>{0, 3, 6}));
  EXPECT_EQ(even_cuts(7, 3), (std::vector<size_t>{0, 2, 4, 7}));
  EXPECT_EQ(even_cuts(1, 2), (std::vector<size_t>{0, 0, 1}));
  // the blocks the list's index gives each thread (NeighborList::team_first)
  for (size_t n : {300u, 1500u, 49886u})
    for (int T : {2, 3}) {
      const size_t blocks = NeighborList::blocks_of(n);
      const std::vector<size_t> c = even_cuts(blocks, T);
      for (int t = 0; t <= T; ++t)
        EXPECT_EQ(std::min(n, c[static_cast<size_t>(t)] * NeighborList::kBlock),
                  NeighborList::team_first(n, t, T))
            << n << " grains, thread " << t << " of " << T;
    }
}

TEST(TeamSplit, RescaledCutsKeepTheirProportions) {
  EXPECT_EQ(rescale_cuts({0, 30, 100}, 50), (std::vector<size_t>{0, 15, 50}));
  EXPECT_EQ(rescale_cuts({0, 10, 20, 40}, 20), (std::vector<size_t>{0, 5, 10, 20}));
  EXPECT_EQ(rescale_cuts({0, 0, 0}, 4), (std::vector<size_t>{0, 2, 4}));   // none before: even
}

TEST(TeamSplit, ASlowerThreadTakesFewerBlocks) {
  // thread 0 takes twice as long a block: equal times at a third of the
  // blocks, approached half-way each time
  std::vector<size_t> cuts = even_cuts(300, 2);
  const auto times = [](const std::vector<size_t>& c) {
    return std::vector<double>{2.0 * static_cast<double>(blocks_of(c, 0)),
                               1.0 * static_cast<double>(blocks_of(c, 1))};
  };
  cuts = balance_cuts(cuts, times(cuts));
  EXPECT_EQ(cuts, (std::vector<size_t>{0, 125, 300}));   // half-way from 150 to 100
  for (int k = 0; k < 12; ++k) cuts = balance_cuts(cuts, times(cuts));
  EXPECT_NEAR(static_cast<double>(cuts[1]), 100.0, 5.0);   // within the 2% gain asked
  EXPECT_EQ(cuts.front(), 0u);
  EXPECT_EQ(cuts.back(), 300u);
  // and back, once the cores are alike again
  const std::vector<size_t> slow = cuts;
  for (int k = 0; k < 12; ++k)
    cuts = balance_cuts(cuts, {static_cast<double>(blocks_of(cuts, 0)),
                               static_cast<double>(blocks_of(cuts, 1))});
  EXPECT_GT(cuts[1], slow[1]);
  EXPECT_NEAR(static_cast<double>(cuts[1]), 150.0, 7.0);   // within the 2% gain asked
}

TEST(TeamSplit, ThreeThreadsEvenOutTheirTimes) {
  std::vector<size_t> cuts = even_cuts(600, 3);
  const std::vector<double> per_block{1.0, 1.5, 3.0};
  for (int k = 0; k < 20; ++k) {
    std::vector<double> busy(3);
    for (size_t t = 0; t < 3; ++t) busy[t] = per_block[t] * static_cast<double>(blocks_of(cuts, t));
    cuts = balance_cuts(cuts, busy);
  }
  // rates 1 : 2/3 : 1/3 of 2: 300, 200 and 100 blocks
  EXPECT_NEAR(static_cast<double>(blocks_of(cuts, 0)), 300.0, 5.0);
  EXPECT_NEAR(static_cast<double>(blocks_of(cuts, 1)), 200.0, 5.0);
  EXPECT_NEAR(static_cast<double>(blocks_of(cuts, 2)), 100.0, 5.0);
}

TEST(TeamSplit, CutsStayWhereTheGainIsSmallOrUnknown) {
  const std::vector<size_t> cuts{0, 3, 6};
  // a sixth of the work is one block: 3 and 3 blocks at 1.2 : 1 a block
  // would become 2 and 4, a longer time (4 against 3.6)
  EXPECT_EQ(balance_cuts(cuts, {3.6, 3.0}), cuts);
  EXPECT_EQ(balance_cuts(cuts, {1.0, 1.0}), cuts);                     // balanced
  EXPECT_EQ(balance_cuts(cuts, {0.0, 1.0}), cuts);                     // not measured
  EXPECT_EQ(balance_cuts(cuts, {1.0, std::nan("")}), cuts);
  EXPECT_EQ(balance_cuts({0, 0, 6}, {0.0, 1.0}), (std::vector<size_t>{0, 0, 6}));   // no blocks
  EXPECT_EQ(balance_cuts({0, 1, 2}, {1.0, 1.0}), (std::vector<size_t>{0, 1, 2}));
  EXPECT_EQ(balance_cuts({0, 1}, {5.0}), (std::vector<size_t>{0, 1}));   // one thread
  // within the gain asked: 1% better is not enough for 2%
  const std::vector<size_t> wide{0, 500, 1000};
  EXPECT_EQ(balance_cuts(wide, {1.02, 1.0}), wide);
  EXPECT_NE(balance_cuts(wide, {1.2, 1.0}), wide);
  // every thread keeps a block, however slow
  const std::vector<size_t> last = balance_cuts({0, 2, 4}, {1000.0, 1.0});
  EXPECT_EQ(last, (std::vector<size_t>{0, 1, 4}));
}

namespace {

// a gas over many blocks (12,480 grains, 49 blocks), as the contact tests'
Simulation* make_gas(int threads, bool rotation = false) {
  Params p;
  p.run.threads = threads;
  p.contact.gamma_hz = 0;
  p.contact.rotation = rotation;
  auto* sim = new Simulation(p, test::compressed_lattice(120, 104, 0.1, 23, 4));
  sim->set_adaptive_team(false);   // every step on the team
  return sim;
}

bool same_bits(const BigVector<double>& a, const BigVector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST(TeamSplit, ResultsAreTheSameForAnySplit) {
  const int kSteps = 150;
  std::unique_ptr<Simulation> alone(make_gas(1));
  alone->run(kSteps);
  const Grains& a = alone->grains();
  ASSERT_GT(alone->contact_count(), 5000);
  const size_t blocks = NeighborList::blocks_of(a.size());
  ASSERT_EQ(blocks, 49u);
  const std::vector<std::vector<size_t>> splits{
      {0, 1, blocks}, {0, blocks - 1, blocks}, {0, 17, blocks}, {0, 1, 2, blocks},
      {0, 30, 31, blocks}, {0, 0, blocks}};
  for (const std::vector<size_t>& cuts : splits) {
    std::unique_ptr<Simulation> team(make_gas(static_cast<int>(cuts.size()) - 1));
    team->set_team_balance(false);
    team->set_team_cuts(cuts);
    team->run(kSteps);
    EXPECT_EQ(team->team_cuts(), cuts);   // not moved with the balance off
    const Grains& g = team->grains();
    std::string where = "cuts";
    for (size_t c : cuts) where += " " + std::to_string(c);
    EXPECT_TRUE(same_bits(g.x, a.x)) << where;
    EXPECT_TRUE(same_bits(g.y, a.y)) << where;
    EXPECT_TRUE(same_bits(g.vx, a.vx)) << where;
    EXPECT_TRUE(same_bits(g.vy, a.vy)) << where;
  }
}

TEST(TeamSplit, TheBalancedTeamKeepsTheBitsAndValidCuts) {
  // past a balance period, the split free to move with the threads' times
  const int kSteps = static_cast<int>(Simulation::kBalancePeriod) + 100;
  std::unique_ptr<Simulation> alone(make_gas(1));
  alone->run(kSteps);
  std::unique_ptr<Simulation> team(make_gas(2));
  team->run(kSteps);
  EXPECT_TRUE(same_bits(team->grains().x, alone->grains().x));
  EXPECT_TRUE(same_bits(team->grains().vy, alone->grains().vy));
  const std::vector<size_t>& cuts = team->team_cuts();
  ASSERT_EQ(cuts.size(), 3u);
  EXPECT_EQ(cuts[0], 0u);
  EXPECT_EQ(cuts[2], 49u);
  EXPECT_GE(cuts[1], 1u);
  EXPECT_LE(cuts[1], 48u);
}

TEST(TeamSplit, BadCutsAreRefused) {
  std::unique_ptr<Simulation> team(make_gas(2));
  for (const std::vector<size_t>& bad : std::vector<std::vector<size_t>>{
           {0, 49}, {0, 10, 20, 49}, {1, 10, 49}, {0, 10, 48}, {0, 30, 20}}) {
    try {
      team->set_team_cuts(bad);
      ADD_FAILURE() << "accepted cuts of size " << bad.size();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("49 blocks of 12480 grains"), std::string::npos) << e.what();
    }
  }
  const std::vector<size_t> good{0, 20, 49};
  team->set_team_cuts(good);
  EXPECT_EQ(team->team_cuts(), good);
}

namespace {

// `steps` steps in batches (run_batch), as many as each may take
void run_batches(Simulation& sim, int64_t steps) {
  for (int64_t s = 0; s < steps;) s += sim.run_batch(steps - s);
}

}  // namespace

TEST(TeamSplit, TheTeamsBatchesSplitAnywhereWithTheSameBits) {
  // a team's batches cut in grains, multiples of kCrossUnit: within a
  // block, at a block's edge, a unit from either end, three threads with
  // two cuts in one block; each thread takes the pairs of the rows before
  // its first grain with its grains itself (set_batch_cross)
  constexpr size_t U = Simulation::kCrossUnit;
  static_assert(NeighborList::kBlock % U == 0);
  for (bool rotation : {false, true}) {
    SCOPED_TRACE(std::string("rotation ") + (rotation ? "on" : "off"));
    const int kSteps = 150;
    std::unique_ptr<Simulation> alone(make_gas(1, rotation));
    run_batches(*alone, kSteps);
    const Grains& a = alone->grains();
    const size_t n = a.size();
    ASSERT_EQ(n, 12480u);
    const std::vector<std::vector<size_t>> splits{
        {0, U, n},    {0, n - U, n},           {0, 25 * U, n},    {0, 256, n},
        {0, 6232, n}, {0, 125 * U, 151 * U, n}, {0, U, 2 * U, n}, {0, 0, n}};
    for (const std::vector<size_t>& cuts : splits) {
      std::string where = "cuts";
      for (size_t c : cuts) where += " " + std::to_string(c);
      SCOPED_TRACE(where);
      std::unique_ptr<Simulation> team(make_gas(static_cast<int>(cuts.size()) - 1, rotation));
      team->set_team_balance(false);
      team->set_batch_cross_cuts(cuts);
      run_batches(*team, kSteps);
      EXPECT_EQ(team->batch_cross_cuts(), cuts);   // not moved with the balance off
      const Grains& g = team->grains();
      EXPECT_TRUE(same_bits(g.x, a.x));
      EXPECT_TRUE(same_bits(g.y, a.y));
      EXPECT_TRUE(same_bits(g.vx, a.vx));
      EXPECT_TRUE(same_bits(g.vy, a.vy));
      EXPECT_TRUE(same_bits(g.omega, a.omega));
      EXPECT_EQ(team->state_hash(), alone->state_hash());
    }
    // the balanced batches, and the batches that pass the pairs' forces in
    // the list's entries (a second wait a step), the same bits
    for (bool cross : {true, false}) {
      std::unique_ptr<Simulation> team(make_gas(2, rotation));
      team->set_batch_cross(cross);
      run_batches(*team, kSteps);
      EXPECT_EQ(team->state_hash(), alone->state_hash()) << "cross " << cross;
      EXPECT_EQ(team->batch_cross_cuts().size(), cross ? 3u : 0u);
    }
  }
}

TEST(TeamSplit, BadBatchCutsAreRefused) {
  std::unique_ptr<Simulation> team(make_gas(2));
  const size_t n = team->grains().size();
  for (const std::vector<size_t>& bad : std::vector<std::vector<size_t>>{
           {0, n}, {0, 8, 16, n}, {8, 16, n}, {0, 16, n - 1}, {0, 12, n}, {0, 32, 16}}) {
    try {
      team->set_batch_cross_cuts(bad);
      ADD_FAILURE() << "accepted batch cuts of size " << bad.size();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("12480 grains"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("multiples of 8"), std::string::npos) << e.what();
    }
  }
  const std::vector<size_t> good{0, 200, n};
  team->set_batch_cross_cuts(good);
  EXPECT_EQ(team->batch_cross_cuts(), good);
}
