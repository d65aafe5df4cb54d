// The Measurements aggregator: raw frames in (as the LAMMPS importer feeds
// it), a simulation in (one sample per step), bit-identical figures for any
// thread count, the live probe move, and a fig3-type recirculating run whose
// spectrum gives a finite exponent over more than a decade.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "engine/json_writer.h"
#include "engine/measurements.h"
#include "engine/simulation.h"

namespace hopper {
namespace {

// a preset whose container is 20 d0 wide and 40 d0 high
Params box_params() {
  Params p;
  p.particles.count = 100;
  p.hopper.width_d0 = 20;
  p.hopper.height_d0 = 40;
  return p;
}

TEST(Measurements, RawFramesGiveTheirBoxesRowsColumnAndProbe) {
  Params p = box_params();
  p.measure.probe_height_d0 = 6;
  Measurements m(p, 1, 1e-3);   // one sample per frame, 1 ms apart
  const BoxGrid& g = m.grid();
  const double d0 = p.d0_cm();
  EXPECT_DOUBLE_EQ(g.box_cm, 1.56 * d0);
  EXPECT_DOUBLE_EQ(m.frame_interval_s(), 1e-3);

  // three grains: two on the axis (one inside the probe box, centred 6 d0
  // up), one off the axis in the same row as the probe grain
  std::vector<double> x = {0.0, 0.0, 3 * g.box_cm}, y = {0.5 * d0, 6.2 * d0, 6.2 * d0};
  std::vector<double> v(3, 0.0);
  for (int f = 0; f < 5; ++f) {
    MeasureSample s;
    s.x = x.data();
    s.y = y.data();
    s.vx = s.vy = v.data();
    s.n = 3;
    s.time_s = (f + 1) * 1e-3;
    s.passed = 2 * f;
    m.add_sample(s);
    y[1] += (f == 2) ? 10 * d0 : 0.0;   // the probe grain leaves the probe at frame 3
  }
  ASSERT_EQ(m.frames(), 5);
  const auto& fr = m.frame();
  const long a = g.cell_of(0.0, 0.5 * d0), b = g.cell_of(0.0, 16.2 * d0), c = g.cell_of(x[2], y[2]);
  EXPECT_EQ(fr[static_cast<size_t>(a)], 1.0f);
  EXPECT_EQ(fr[static_cast<size_t>(b)], 1.0f);
  EXPECT_EQ(fr[static_cast<size_t>(c)], 1.0f);
  EXPECT_EQ(std::accumulate(fr.begin(), fr.end(), 0.0f), 3.0f);

  // the probe saw its grain in frames 0..2
  EXPECT_EQ(m.probe_series(), (std::vector<double>{1, 1, 1, 0, 0}));
  for (float h : m.probe_heights_d0()) EXPECT_FLOAT_EQ(h, 6.0f);

  // the space–time column is the axis column of each frame
  ASSERT_EQ(m.spacetime().ring_size(), 5u);
  const float* col = m.spacetime().ring_column(4);
  for (int r = 0; r < g.rows; ++r)
    EXPECT_EQ(col[r], fr[static_cast<size_t>(r) * g.cols + g.axis_col]) << "row " << r;

  // full-width rows: the row of the off-axis grain holds it in every frame
  const int row_c = static_cast<int>(c / g.cols);
  const auto& rc = m.row_counts();
  ASSERT_EQ(rc.size(), 5u * static_cast<size_t>(g.rows));
  EXPECT_EQ(rc[0 * g.rows + row_c], 2.0f);   // with the probe grain
  EXPECT_EQ(rc[4 * g.rows + row_c], 1.0f);

  // the mean field is the mean of the frames (too few for a whole block:
  // all of them)
  Measurements::MeanField mf = m.mean_field();
  EXPECT_DOUBLE_EQ(mf.counts[static_cast<size_t>(a)], 1.0);
  EXPECT_DOUBLE_EQ(mf.counts[static_cast<size_t>(g.cell_of(0.0, 6.2 * d0))], 3.0 / 5.0);
  EXPECT_EQ(mf.frames, 5);
  EXPECT_DOUBLE_EQ(mf.t0_s, 1e-3);
  EXPECT_DOUBLE_EQ(mf.t1_s, 5e-3);

  // discharge points, one a frame
  ASSERT_EQ(m.discharge().size(), 5u);
  EXPECT_EQ(m.discharge().passed().back(), 8);
  EXPECT_DOUBLE_EQ(m.discharge().t_s().back(), 5e-3);

  // every box is inside the container's walls high up; outside below the
  // wedge's edge at the outlet
  EXPECT_FLOAT_EQ(m.open_fraction()[static_cast<size_t>(g.cell_of(0.0, 30 * d0))], 1.0f);
  EXPECT_FLOAT_EQ(m.open_fraction()[static_cast<size_t>(g.cell_of(-9.5 * d0, 0.1 * d0))], 0.0f);
  // packing fraction per count: mean grain area over box area
  EXPECT_NEAR(m.packing_per_count(),
              0.25 * M_PI * d0 * d0 * (1 + 0.01) / (g.box_cm * g.box_cm), 1e-12);
}

TEST(Measurements, SimulationFeedsOneSamplePerStep) {
  Params p = box_params();
  p.measure.frame_steps = 50;
  Simulation sim(p);
  Measurements m(p);
  sim.add_observer([&m](const Simulation& s) { m.observe(s); });
  sim.run(50 * 7);
  EXPECT_EQ(m.frames(), 7);
  EXPECT_DOUBLE_EQ(m.frame_interval_s(), 50 * p.run.dt_s);
  EXPECT_DOUBLE_EQ(m.frame_times_s().back(), sim.time_s());
  // the kinetic energy of the frame's discharge point is the simulation's
  EXPECT_NEAR(m.discharge().kinetic_energy_erg().back(), sim.kinetic_energy_erg(),
              1e-12 * sim.kinetic_energy_erg());
  // every grain is in some box (the fill is inside the container)
  const auto& fr = m.frame();
  EXPECT_NEAR(std::accumulate(fr.begin(), fr.end(), 0.0), 100.0, 1e-4);
  sim.run(20);
  EXPECT_EQ(m.frames(), 7);
  EXPECT_EQ(m.boxes().samples_in_frame(), 20);
}

// `steps` steps of `sim` into `m` as `hopper run` takes them: the steps
// that close a frame observed one by one, those between in batches whose
// threads sample their grains; returns the batches of more than one step,
// and adds the grains sampled or observed to `sampled_grains`
int64_t run_sampled(Simulation& sim, Measurements& m, int64_t steps, int64_t& sampled_grains) {
  m.set_sample_parts(sim.threads());
  std::vector<int64_t> per_part(static_cast<size_t>(sim.threads()), 0);
  const Simulation::Sampler sample = [&](int part, const double* x, const double* y, size_t n) {
    per_part.at(static_cast<size_t>(part)) += static_cast<int64_t>(n);
    m.sample_part(part, x, y, n);
  };
  int64_t multi = 0;
  for (int64_t s = 0; s < steps;) {
    const int64_t room = std::min<int64_t>(steps - s, m.samples_before_frame());
    int64_t done = 1;
    if (room >= 2) {
      done = sim.run_batch(room, sample);
      EXPECT_LE(done, room);
      m.count_samples(static_cast<int>(done));
    } else {
      sim.step();
      m.observe(sim);
      sampled_grains += sim.in_hopper();
    }
    multi += done > 1;
    s += done;
  }
  for (size_t t = 0; t < per_part.size(); ++t) {
    sampled_grains += per_part[t];
    if (sim.threads() > 1) EXPECT_GT(per_part[t], 0) << "part " << t;
  }
  return multi;
}

TEST(Measurements, BatchesSampledByThreadGiveTheFramesOfObservedSteps) {
  // a discharging hopper, from its fill until grains leave, with list
  // builds: observe() after every step against run_sampled, alone and on a
  // team of two
  for (int threads : {1, 2}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    Params p;
    p.particles.count = 600;
    p.particles.seed = 11;
    p.run.threads = threads;
    p.measure.frame_steps = 50;
    Simulation a(p), b(p);
    a.set_adaptive_team(false);
    b.set_adaptive_team(false);
    Measurements ma(p), mb(p);
    std::vector<std::vector<float>> fa, fb;
    ma.on_frame([&fa](const Measurements& m) { fa.push_back(m.frame()); });
    mb.on_frame([&fb](const Measurements& m) { fb.push_back(m.frame()); });
    int64_t observed_grains = 0, sampled_grains = 0;
    constexpr int64_t kSteps = 12000;   // grains leave from about step 9,500
    for (int64_t k = 0; k < kSteps; ++k) {
      a.step();
      ma.observe(a);
      observed_grains += a.in_hopper();
    }
    const int64_t builds = b.list_builds();
    const int64_t multi = run_sampled(b, mb, kSteps, sampled_grains);
    EXPECT_GT(multi, 100);
    EXPECT_GT(b.list_builds() - builds, 10);
    EXPECT_GT(b.removed(), 0);
    EXPECT_EQ(a.state_hash(), b.state_hash());
    // every grain of every step, sampled or observed, once
    EXPECT_EQ(sampled_grains, observed_grains);
    ASSERT_EQ(fa.size(), static_cast<size_t>(kSteps / 50));
    ASSERT_EQ(fb.size(), fa.size());
    for (size_t f = 0; f < fa.size(); ++f) ASSERT_EQ(fa[f], fb[f]) << "frame " << f;
    EXPECT_EQ(ma.probe_series(), mb.probe_series());
    EXPECT_EQ(ma.frame_times_s(), mb.frame_times_s());
  }
}

TEST(Measurements, AdvanceObservesEveryStepOfItsBatches) {
  // advance() in calls of several sizes against step() and observe() one
  // by one, on a team of two, through the start of the discharge
  Params p;
  p.particles.count = 600;
  p.particles.seed = 11;
  p.run.threads = 2;
  p.measure.frame_steps = 40;
  Simulation a(p), b(p);
  Measurements ma(p), mb(p);
  std::vector<std::vector<float>> fa, fb;
  ma.on_frame([&fa](const Measurements& m) { fa.push_back(m.frame()); });
  mb.on_frame([&fb](const Measurements& m) { fb.push_back(m.frame()); });
  constexpr int64_t kSteps = 10400;
  for (int64_t k = 0; k < kSteps; ++k) {
    a.step();
    ma.observe(a);
  }
  const int64_t sizes[] = {1, 3, 1000, 77, 2};
  int64_t multi = 0;
  EXPECT_EQ(mb.advance(b, 0), 0);
  for (size_t c = 0; b.steps() < kSteps; ++c) {
    const int64_t want = std::min(sizes[c % 5], kSteps - b.steps());
    const int64_t done = mb.advance(b, want);
    ASSERT_GE(done, 1);
    ASSERT_LE(done, want);
    multi += done > 1;
  }
  EXPECT_GT(multi, 50);
  EXPECT_GT(b.removed(), 0);
  EXPECT_EQ(a.state_hash(), b.state_hash());
  ASSERT_EQ(fa.size(), static_cast<size_t>(kSteps / 40));
  EXPECT_EQ(fa, fb);
  EXPECT_EQ(ma.probe_series(), mb.probe_series());
  EXPECT_EQ(ma.frame_times_s(), mb.frame_times_s());
  EXPECT_EQ(ma.discharge().kinetic_energy_erg(), mb.discharge().kinetic_energy_erg());
}

TEST(Measurements, RefusesInconsistentSettings) {
  Params p = box_params();
  p.measure.window_start_s = 0.5;
  p.measure.window_end_s = 0.2;
  EXPECT_THROW(Measurements{p}, ParamError);
  p = box_params();
  p.measure.fit_fmin_hz = 100;
  p.measure.fit_fmax_hz = 10;
  EXPECT_THROW(Measurements{p}, ParamError);
  p = box_params();
  p.measure.contrast_y_min_d0 = 10;
  p.measure.contrast_y_max_d0 = 5;
  EXPECT_THROW(Measurements{p}, ParamError);
  EXPECT_THROW(Measurements(box_params(), 1, 0.0), ParamError);
}

std::string summary_of(const Params& p, int64_t steps, bool probe_move) {
  Simulation sim(p);
  Measurements m(p);
  sim.add_observer([&m](const Simulation& s) { m.observe(s); });
  for (int64_t k = 0; k < steps; ++k) {
    if (probe_move && k == steps / 2) sim.set("measure.probe_height_d0", 4.0);
    sim.step();
    m.clear_jam(sim);
  }
  JsonWriter j;
  j.begin_object();
  m.write_summary(j);
  j.end_object();
  return j.str();
}

TEST(Measurements, FiguresAreBitIdenticalForAnyThreadCount) {
  Params p;
  p.particles.count = 400;
  p.run.outflow = Outflow::Recirculate;
  p.measure.clear_jams = true;
  p.run.threads = 1;
  const std::string one = summary_of(p, 30000, true);
  p.run.threads = 2;
  const std::string two = summary_of(p, 30000, true);
  EXPECT_EQ(one, two);
  EXPECT_NE(one.find("\"moves\": 1"), std::string::npos);
}

TEST(Measurements, ProbeMovesAtRunTimeAndTheSpectrumUsesTheNewHeight) {
  Params p = box_params();
  p.measure.frame_steps = 10;
  Simulation sim(p);
  Measurements m(p);
  sim.add_observer([&m](const Simulation& s) { m.observe(s); });
  sim.run(1005);
  sim.set("measure.probe_height_d0", 4.0);
  sim.run(995);
  ASSERT_EQ(m.frames(), 200);
  EXPECT_EQ(m.probe_moves(), 1);
  EXPECT_DOUBLE_EQ(m.probe_height_d0(), 4.0);
  // the frame in progress at the move kept the old height
  EXPECT_EQ(m.probe_since(), 101u);
  EXPECT_FLOAT_EQ(m.probe_heights_d0()[100], 6.0f);
  EXPECT_FLOAT_EQ(m.probe_heights_d0()[101], 4.0f);
  // a direct move is not undone by the next observe
  m.set_probe_height_d0(8.0);
  sim.run(20);
  EXPECT_DOUBLE_EQ(m.probe_height_d0(), 8.0);
}

TEST(Measurements, Fig3TypeRecirculatingRunHasAFiniteExponent) {
  // Fig. 3's hopper, smaller: 300 grains kept flowing for 0.66 s (200k
  // steps, 2000 density frames)
  Params p;
  p.particles.count = 300;
  p.run.outflow = Outflow::Recirculate;
  Simulation sim(p);
  Measurements m(p);
  sim.add_observer([&m](const Simulation& s) { m.observe(s); });
  sim.run(200000);
  Spectrum s = m.spectrum();
  ASSERT_TRUE(s.fit.ok) << s.fit.why;
  EXPECT_TRUE(std::isfinite(s.fit.alpha));
  EXPECT_GT(s.fit.alpha_err, 0.0);
  EXPECT_LT(s.fit.alpha_err, 0.5);
  EXPECT_GT(s.fit.decades, 1.0);
  EXPECT_EQ(s.segments, 4);
  EXPECT_GT(m.flow_rate().rate_per_s, 0.0);
  // the density above the outlet fluctuates: a spectrum with power
  EXPECT_GT(s.series_variance, 0.0);
  EXPECT_TRUE(m.contrast().ok) << m.contrast().why;
}

}  // namespace
}  // namespace hopper
