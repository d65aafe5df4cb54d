// Jam detection: the arch search on hand-placed grains, the detector's
// sequence of states and events on a scripted outflow, and hoppers with a
// tiny outlet (it jams) and a wide one (it never does).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/jam.h"
#include "engine/measurements.h"
#include "engine/simulation.h"

namespace hopper {
namespace {

constexpr double kD0 = 0.1;  // cm

TEST(FindArch, ThreeGrainsSpanningTheGapBlockIt) {
  // a gap of 3 d0; grains of 1 d0 side by side across it, one more above
  std::vector<double> x = {-0.1, 0.0, 0.1, 0.0}, y = {0.03, 0.05, 0.03, 0.15}, d(4, kD0);
  std::vector<uint32_t> id = {7, 8, 9, 10};
  Arch a = find_arch(0.3, kD0, x.data(), y.data(), d.data(), id.data(), x.size());
  EXPECT_TRUE(a.blocked);
  EXPECT_EQ(a.ids, (std::vector<uint32_t>{7, 8, 9}));
  EXPECT_DOUBLE_EQ(a.top_cm, 0.05);
}

TEST(FindArch, AHoleInTheArchLeavesTheOutletOpen) {
  std::vector<double> x = {-0.1, 0.1}, y = {0.03, 0.03}, d(2, kD0);
  Arch a = find_arch(0.3, kD0, x.data(), y.data(), d.data(), nullptr, x.size());
  EXPECT_FALSE(a.blocked);
  EXPECT_TRUE(a.ids.empty());
  // a grain far above the hole does not close it (centre above D + 2 d0)
  x.push_back(0.0);
  y.push_back(0.55);
  d.push_back(kD0);
  EXPECT_FALSE(find_arch(0.3, kD0, x.data(), y.data(), d.data(), nullptr, x.size()).blocked);
  // one resting in it does, and is part of the arch
  y.back() = 0.12;
  Arch b = find_arch(0.3, kD0, x.data(), y.data(), d.data(), nullptr, x.size());
  EXPECT_TRUE(b.blocked);
  EXPECT_EQ(b.ids, (std::vector<uint32_t>{0, 1, 2}));
}

// a scripted outflow: updates every 1 ms with a blocking arch available
struct Script {
  JamDetector det{JamSettings{0.05, 1.0, kD0}};
  std::vector<double> x = {-0.1, 0.0, 0.1}, y = {0.03, 0.05, 0.03}, d = {kD0, kD0, kD0};
  double t = 0;
  bool arch = true;
  void step(int64_t passed, double rms, int64_t in_hopper = 100, bool gate = false) {
    t += 0.001;
    // without an arch, the grains sit beside the gap
    std::vector<double> xs = x;
    if (!arch)
      for (auto& v : xs) v += v < 0 ? -0.3 : 0.3;
    det.update(t, passed, in_hopper, rms, gate, 0.3, xs.data(), y.data(), d.data(), nullptr, 3);
  }
};

TEST(JamDetector, JamKickAvalancheAndTheSameArchAgain) {
  Script s;
  int64_t out = 0;
  for (int i = 0; i < 100; ++i) s.step(out += 2, 10.0);       // flowing
  EXPECT_EQ(s.det.state(), FlowState::Flowing);
  for (int i = 0; i < 40; ++i) s.step(out, 0.5);              // no outflow, 40 ms
  EXPECT_EQ(s.det.state(), FlowState::Flowing);               // not yet jam_time
  for (int i = 0; i < 20; ++i) s.step(out, 0.5);
  ASSERT_EQ(s.det.state(), FlowState::Jammed);
  ASSERT_EQ(s.det.jams().size(), 1u);
  EXPECT_EQ(s.det.jams()[0].avalanche, -1);                   // the first: initial flow
  EXPECT_EQ(s.det.jams()[0].arch_ids.size(), 3u);
  EXPECT_NEAR(s.det.jams()[0].t_last_out_s, 0.100, 1e-9);
  EXPECT_TRUE(s.det.wants_kick());
  EXPECT_TRUE(s.det.stopped_once());
  EXPECT_EQ(s.det.remaining_at_stop(), 100);

  // a kick that does not break it: the same jam again, kicked twice
  s.det.kicked(s.t);
  EXPECT_FALSE(s.det.wants_kick());
  for (int i = 0; i < 60; ++i) s.step(out, 0.5);
  EXPECT_EQ(s.det.state(), FlowState::Jammed);
  EXPECT_EQ(s.det.jams().size(), 1u);
  s.det.kicked(s.t);
  EXPECT_EQ(s.det.jams()[0].kicks, 2);

  // now it flows: 37 grains, then jams again: an avalanche of 37
  for (int i = 0; i < 37; ++i) s.step(++out, 10.0);
  EXPECT_TRUE(s.det.jams()[0].cleared);
  for (int i = 0; i < 60; ++i) s.step(out, 0.5);
  ASSERT_EQ(s.det.jams().size(), 2u);
  EXPECT_EQ(s.det.jams()[1].avalanche, 37);
  ASSERT_EQ(s.det.avalanches().size(), 1u);
  EXPECT_EQ(s.det.avalanches()[0].grains, 37);
  EXPECT_LT(s.det.avalanches()[0].t_start_s, s.det.avalanches()[0].t_end_s);
  EXPECT_EQ(s.det.kicks(), 2);
}

TEST(JamDetector, MovingGrainsAreNoJamAndAnOpenOutletIsAStop) {
  Script s;
  for (int i = 0; i < 200; ++i) s.step(0, 5.0);   // settling: no outflow, still moving
  EXPECT_EQ(s.det.state(), FlowState::Flowing);
  EXPECT_TRUE(s.det.jams().empty());
  s.arch = false;
  for (int i = 0; i < 10; ++i) s.step(0, 0.2);
  EXPECT_EQ(s.det.state(), FlowState::Stopped);
  EXPECT_TRUE(s.det.jams().empty());
  EXPECT_FALSE(s.det.wants_kick());
  EXPECT_TRUE(s.det.stopped_once());
  // the gate, then an empty hopper
  s.step(0, 0.2, 100, true);
  EXPECT_EQ(s.det.state(), FlowState::Gated);
  s.step(5, 0.2, 0);
  EXPECT_EQ(s.det.state(), FlowState::Empty);
}

// a small hopper of `count` equal grains with an outlet of `outlet_d0`;
// damped to a restitution of about 0.7, so that the grains settle within
// the test's time (the paper's very elastic grains keep rattling through a
// 2 d0 outlet for a long while)
Params small_hopper(int count, double outlet_d0) {
  Params p;
  p.particles.count = count;
  p.particles.polydispersity = 0;
  p.hopper.outlet_d0 = outlet_d0;
  p.hopper.theta_deg = 60;
  p.contact.gamma_hz = 5000;
  p.measure.jam_time_s = 0.03;
  return p;
}

void run_with(Simulation& sim, Measurements& m, double seconds) {
  sim.add_observer([&m](const Simulation& s) { m.observe(s); });
  const int64_t steps = static_cast<int64_t>(seconds / sim.params().run.dt_s);
  for (int64_t k = 0; k < steps; ++k) {
    sim.step();
    m.clear_jam(sim);
  }
}

// An outlet of 1.5 grain diameters: no two grains pass side by side, and an
// arch of two or three forms within a fraction of a second for every seed
// tried (12 of 12 by 0.16 s; an outlet of 2 diameters jams for about a third
// of the seeds by 0.25 s, too few for a test of the detector)
TEST(JamDetector, TinyOutletJams) {
  for (int64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Params p = small_hopper(200, 1.5);
    p.particles.seed = seed;
    Simulation sim(p);
    Measurements m(p);
    run_with(sim, m, 0.25);
    ASSERT_FALSE(m.jam().jams().empty()) << "state " << to_string(m.jam().state());
    EXPECT_EQ(m.jam().state(), FlowState::Jammed);
    const JamEvent& e = m.jam().jams().front();
    EXPECT_GE(e.arch_ids.size(), 2u);
    EXPECT_GT(e.in_hopper, 150);
    EXPECT_EQ(m.remaining(), e.in_hopper);
    EXPECT_LT(e.arch_top_cm, (2.0 + 2.0) * p.d0_cm());
  }
}

TEST(JamDetector, WideOutletNeverJams) {
  Params p = small_hopper(200, 12.0);
  Simulation sim(p);
  Measurements m(p);
  run_with(sim, m, 0.25);
  EXPECT_TRUE(m.jam().jams().empty());
  EXPECT_NE(m.jam().state(), FlowState::Jammed);
  EXPECT_GT(sim.passed(), 150);
}

TEST(JamDetector, ClearedJamsLetTheFlowGoOn) {
  Params p = small_hopper(200, 1.5);
  p.measure.clear_jams = true;
  Simulation sim(p);
  Measurements m(p);
  run_with(sim, m, 0.4);
  ASSERT_FALSE(m.jam().jams().empty());
  EXPECT_GE(m.jam().kicks(), 1);
  const JamEvent& first = m.jam().jams().front();
  EXPECT_TRUE(first.cleared);
  EXPECT_GE(first.kicks, 1);
  EXPECT_GT(first.t_cleared_s, first.t_detected_s);
  EXPECT_GT(sim.passed(), first.passed);   // grains passed after the first jam
  for (const Avalanche& a : m.jam().avalanches()) EXPECT_GT(a.grains, 0);
}

TEST(Kick, ChangesOnlyTheVelocitiesNearTheOutlet) {
  Params p;
  Scene sc;
  sc.grains = {{0.0, 0.1, 1, 0, 0.1}, {0.3, 0.2, 0, 0, 0.1}, {0.0, -0.05, 0, -3, 0.1},
               {2.0, 2.0, 0, 0, 0.1}};
  Simulation sim(p, sc);
  const Grains before = sim.grains();
  EXPECT_EQ(sim.kick_near_outlet(0.5, 20.0), 2);
  const Grains& g = sim.grains();
  for (size_t i = 0; i < g.size(); ++i) {
    EXPECT_EQ(g.x[i], before.x[i]);
    EXPECT_EQ(g.y[i], before.y[i]);
    EXPECT_EQ(g.vx[i], before.vx[i]);
    const bool near = g.y[i] >= 0 && g.x[i] * g.x[i] + g.y[i] * g.y[i] <= 0.25;
    EXPECT_EQ(g.vy[i], before.vy[i] + (near ? 20.0 : 0.0)) << "grain " << i;
  }
  EXPECT_THROW(sim.kick_near_outlet(-1, 1), ParamError);
}

}  // namespace
}  // namespace hopper
