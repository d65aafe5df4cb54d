// Density boxes against hand-placed grains: exact counts, exact frame
// averages, the edge convention and the probe box.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "engine/density_boxes.h"

namespace hopper {
namespace {

// a box side and a container whose sizes are exact in binary, so that edge
// cases are decided by the convention and not by rounding
constexpr double kBox = 0.25;      // cm
constexpr double kWidth = 1.0;     // cm
constexpr double kHeight = 1.0;    // cm

TEST(BoxGrid, AxisColumnIsCentredAndGridCoversContainer) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  EXPECT_EQ(g.cols % 2, 1);
  EXPECT_EQ(g.cols, 5);   // centres at -0.5, -0.25, 0, 0.25, 0.5
  EXPECT_EQ(g.rows, 4);
  EXPECT_EQ(g.axis_col, 2);
  EXPECT_DOUBLE_EQ(g.x_center_cm(g.axis_col), 0.0);
  EXPECT_LE(g.x0_cm, -0.5 * kWidth);
  EXPECT_GE(g.x0_cm + g.cols * g.box_cm, 0.5 * kWidth);
  EXPECT_DOUBLE_EQ(g.y0_cm, 0.0);
  EXPECT_GE(g.rows * g.box_cm, kHeight);

  // the paper's box: 1.56 d0 over a 39 d0 wide container
  BoxGrid p = BoxGrid::over_container(3.9, 17.4, 0.156);
  EXPECT_DOUBLE_EQ(p.x_center_cm(p.axis_col), 0.0);
  EXPECT_LE(p.x0_cm, -1.95);
  EXPECT_GE(p.x0_cm + p.cols * p.box_cm, 1.95);
  EXPECT_LT(p.x0_cm + p.cols * p.box_cm, 1.95 + p.box_cm);
}

TEST(BoxGrid, EdgesBelongToTheBoxAboveAndRight) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  // x0 = -0.625: x = -0.375 is the edge between columns 0 and 1
  EXPECT_EQ(g.cell_of(-0.375, 0.1), 1);
  EXPECT_EQ(g.cell_of(-0.3750001, 0.1), 0);
  EXPECT_EQ(g.cell_of(0.0, 0.25), 1 * g.cols + 2);
  EXPECT_EQ(g.cell_of(0.0, 0.0), 2);
  EXPECT_EQ(g.cell_of(0.0, -1e-12), -1);
  EXPECT_EQ(g.cell_of(-0.6250001, 0.1), -1);
  EXPECT_EQ(g.cell_of(0.625, 0.1), -1);   // the right edge of the last column is outside
  EXPECT_EQ(g.cell_of(0.0, 1.0), -1);
}

TEST(DensityBoxes, HandPlacedGrainsGiveExactCounts) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  DensityBoxes boxes(g, 1);
  // three centres in the axis box of row 0, one in column 0 of row 3, one on
  // the edge x = -0.375 (column 1, row 1), one left of the grid, one below
  // the outlet and one above the top
  std::vector<double> x = {0.0, 0.1, -0.1, -0.5, -0.375, -0.7, 0.0, 0.0};
  std::vector<double> y = {0.1, 0.2, 0.01, 0.9, 0.3, 0.5, -0.1, 1.2};
  EXPECT_TRUE(boxes.add_sample(x.data(), y.data(), x.size()));
  const auto& f = boxes.frame();
  ASSERT_EQ(f.size(), g.cells());
  std::vector<float> want(g.cells(), 0.0f);
  want[0 * g.cols + 2] = 3;
  want[3 * g.cols + 0] = 1;
  want[1 * g.cols + 1] = 1;
  for (size_t k = 0; k < f.size(); ++k) EXPECT_EQ(f[k], want[k]) << "box " << k;
  EXPECT_EQ(std::accumulate(f.begin(), f.end(), 0.0f), 5.0f);
  EXPECT_EQ(boxes.frames(), 1);
}

TEST(DensityBoxes, ManyCentresCountAsCellOfPlacesThem) {
  // more centres than the sample takes at once (it works in chunks), some
  // outside the grid and some in the probe box: every count as cell_of
  // says, and the probe's as counted by hand
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  DensityBoxes boxes(g, 1);
  const double probe_y = 0.375;   // the axis column's box of row 1
  boxes.set_probe(probe_y);
  std::vector<double> x, y;
  uint64_t s = 12345;
  const auto next = [&] {   // a small LCG in [0, 1)
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  for (int i = 0; i < 5000; ++i) {
    x.push_back(-0.8 + 1.6 * next());
    y.push_back(-0.2 + 1.4 * next());
  }
  std::vector<float> want(g.cells(), 0.0f);
  int in_probe = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const long c = g.cell_of(x[i], y[i]);
    if (c >= 0) ++want[static_cast<size_t>(c)];
    if (c == 1 * g.cols + g.axis_col) ++in_probe;
  }
  ASSERT_GT(in_probe, 0);
  EXPECT_TRUE(boxes.add_sample(x.data(), y.data(), x.size()));
  const auto& f = boxes.frame();
  ASSERT_EQ(f.size(), g.cells());
  for (size_t k = 0; k < f.size(); ++k) EXPECT_EQ(f[k], want[k]) << "box " << k;
  EXPECT_EQ(boxes.probe_count(), static_cast<double>(in_probe));
}

TEST(DensityBoxes, FramesAverageConsecutiveSamples) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  DensityBoxes boxes(g, 4);
  const long a = g.cell_of(0.0, 0.1), b = g.cell_of(0.25, 0.1), c = g.cell_of(0.0, 0.6);
  // grain 0 sits in box a for three samples, then crosses into b; grain 1
  // stays in c; grain 2 is in c only in the last sample
  std::vector<std::vector<double>> xs = {{0.0, 0.0, 5.0}, {0.05, 0.0, 5.0}, {0.12, 0.0, 5.0},
                                         {0.2, 0.0, 0.05}};
  std::vector<std::vector<double>> ys = {{0.1, 0.6, 0.6}, {0.1, 0.6, 0.6}, {0.1, 0.6, 0.6},
                                         {0.1, 0.6, 0.6}};
  for (int s = 0; s < 3; ++s) {
    EXPECT_FALSE(boxes.add_sample(xs[s].data(), ys[s].data(), 3));
    EXPECT_EQ(boxes.samples_in_frame(), s + 1);
    EXPECT_EQ(boxes.frames(), 0);
  }
  EXPECT_TRUE(boxes.add_sample(xs[3].data(), ys[3].data(), 3));
  EXPECT_EQ(boxes.frames(), 1);
  EXPECT_EQ(boxes.samples_in_frame(), 0);
  const auto& f = boxes.frame();
  EXPECT_EQ(f[static_cast<size_t>(a)], 0.75f);
  EXPECT_EQ(f[static_cast<size_t>(b)], 0.25f);
  EXPECT_EQ(f[static_cast<size_t>(c)], 1.25f);
  EXPECT_EQ(std::accumulate(f.begin(), f.end(), 0.0f), 2.25f);

  // the next frame starts from nothing
  std::vector<double> x1 = {0.0}, y1 = {0.85};
  for (int s = 0; s < 4; ++s) boxes.add_sample(x1.data(), y1.data(), 1);
  EXPECT_EQ(boxes.frames(), 2);
  EXPECT_EQ(boxes.frame()[static_cast<size_t>(a)], 0.0f);
  EXPECT_EQ(boxes.frame()[static_cast<size_t>(g.cell_of(0.0, 0.85))], 1.0f);
}

TEST(DensityBoxes, ProbeCountsItsBoxOnTheAxisAndMovesAtTheNextFrame) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  DensityBoxes boxes(g, 2);
  boxes.set_probe(0.5);
  // the probe spans x in [-0.125, 0.125), y in [0.375, 0.625)
  std::vector<double> x = {0.0, -0.125, 0.124, 0.125, 0.0, 0.0};
  std::vector<double> y = {0.5, 0.4, 0.624, 0.5, 0.625, 0.374};
  boxes.add_sample(x.data(), y.data(), x.size());
  boxes.set_probe(0.75);   // during a frame: applies to the next one
  EXPECT_DOUBLE_EQ(boxes.probe_y_cm(), 0.5);
  std::vector<double> x2 = {0.0};
  std::vector<double> y2 = {0.5};
  EXPECT_TRUE(boxes.add_sample(x2.data(), y2.data(), 1));
  EXPECT_DOUBLE_EQ(boxes.probe_count(), (3.0 + 1.0) / 2.0);
  EXPECT_DOUBLE_EQ(boxes.probe_frame_y_cm(), 0.5);
  EXPECT_DOUBLE_EQ(boxes.probe_y_cm(), 0.75);
  std::vector<double> y3 = {0.75};
  boxes.add_sample(x2.data(), y3.data(), 1);
  boxes.add_sample(x2.data(), y2.data(), 1);
  EXPECT_DOUBLE_EQ(boxes.probe_count(), 0.5);
  EXPECT_DOUBLE_EQ(boxes.probe_frame_y_cm(), 0.75);
}

TEST(DensityBoxes, SamplesCountedInPartsGiveTheFramesOfWholeSamples) {
  // random centres over the grid and around it, the probe's box among them;
  // `whole` takes every sample at once, `parts` all but each frame's last
  // split at random over three parts, in random order
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  constexpr int kSpf = 7;
  DensityBoxes whole(g, kSpf), parts(g, kSpf);
  whole.set_probe(0.5);
  parts.set_probe(0.5);
  parts.set_parts(3);
  EXPECT_EQ(parts.parts(), 3);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-0.8, 0.8), uy(-0.2, 1.2), near(-0.15, 0.15),
      near_y(0.35, 0.65);
  constexpr size_t kN = 700;
  std::vector<double> x(kN), y(kN);
  for (int frame = 0; frame < 5; ++frame) {
    for (int s = 0; s < kSpf; ++s) {
      for (size_t i = 0; i < kN; ++i) {
        const bool probe = i % 5 == 0;
        x[i] = probe ? near(rng) : ux(rng);
        y[i] = probe ? near_y(rng) : uy(rng);
      }
      whole.add_sample(x.data(), y.data(), kN);
      if (s + 1 < kSpf) {
        // cuts at random, the runs given to random parts
        size_t a = rng() % (kN + 1), b = rng() % (kN + 1);
        if (a > b) std::swap(a, b);
        const size_t cut[4] = {0, a, b, kN};
        for (int r = 2; r >= 0; --r)
          parts.add_part(static_cast<int>(rng() % 3), x.data() + cut[r], y.data() + cut[r],
                         cut[r + 1] - cut[r]);
        EXPECT_EQ(parts.samples_before_close(), kSpf - 1 - s);
        parts.count_samples(1);
      } else {
        EXPECT_EQ(parts.samples_before_close(), 0);
        EXPECT_TRUE(parts.add_sample(x.data(), y.data(), kN));
      }
    }
    ASSERT_EQ(parts.frames(), frame + 1);
    ASSERT_EQ(whole.frames(), frame + 1);
    EXPECT_EQ(parts.frame(), whole.frame()) << "frame " << frame;
    EXPECT_EQ(parts.probe_count(), whole.probe_count()) << "frame " << frame;
    EXPECT_GT(whole.probe_count(), 10.0);
  }
  // several samples counted at once
  for (int s = 0; s < kSpf - 1; ++s) {
    for (size_t i = 0; i < kN; ++i) {
      x[i] = ux(rng);
      y[i] = uy(rng);
    }
    whole.add_sample(x.data(), y.data(), kN);
    parts.add_part(s % 3, x.data(), y.data(), kN);
  }
  parts.count_samples(kSpf - 1);
  whole.add_sample(x.data(), y.data(), kN);
  parts.add_sample(x.data(), y.data(), kN);
  EXPECT_EQ(parts.frame(), whole.frame());

  // a part's counts of a frame dropped are dropped with it
  parts.add_part(1, x.data(), y.data(), kN);
  parts.discard_partial();
  for (int s = 0; s < kSpf; ++s) parts.add_sample(x.data(), y.data(), 1);
  const auto& f = parts.frame();
  EXPECT_EQ(std::accumulate(f.begin(), f.end(), 0.0f), g.cell_of(x[0], y[0]) >= 0 ? 1.0f : 0.0f);
}

TEST(DensityBoxes, PartsRefuseWhatWouldCloseAFrameOrHasNoPart) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  DensityBoxes boxes(g, 4);
  EXPECT_THROW(boxes.set_parts(0), std::invalid_argument);
  EXPECT_THROW(boxes.set_parts(257), std::invalid_argument);
  boxes.set_parts(2);
  std::vector<double> x = {0.0}, y = {0.1};
  EXPECT_THROW(boxes.add_part(2, x.data(), y.data(), 1), std::out_of_range);
  EXPECT_THROW(boxes.count_samples(4), std::invalid_argument);   // would close the frame
  EXPECT_THROW(boxes.count_samples(-1), std::invalid_argument);
  boxes.count_samples(3);
  EXPECT_EQ(boxes.samples_in_frame(), 3);
  EXPECT_THROW(boxes.count_samples(1), std::invalid_argument);
  EXPECT_EQ(boxes.frames(), 0);
}

TEST(DensityBoxes, RejectsBadSettings) {
  BoxGrid g = BoxGrid::over_container(kWidth, kHeight, kBox);
  EXPECT_THROW(DensityBoxes(g, 0), std::invalid_argument);
  EXPECT_THROW(BoxGrid::over_container(kWidth, kHeight, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace hopper
