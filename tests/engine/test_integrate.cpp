// The grain-wise loops of the step (engine/integrate.h): each is the
// formula it documents, element by element, to the bit, on the clone the
// processor picks, over a range that starts and ends off the vector width,
// and leaves the elements outside its range alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "engine/integrate.h"

namespace hopper {
namespace {

constexpr size_t kN = 1037, kB = 3, kE = 1030;

std::vector<double> random_values(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(kN);
  for (double& x : v) x = u(rng);
  return v;
}

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    uint64_t x, y;
    std::memcpy(&x, &a[i], sizeof x);
    std::memcpy(&y, &b[i], sizeof y);
    ASSERT_EQ(x, y) << what << "[" << i << "]: " << a[i] << " against " << b[i];
  }
}

TEST(Integrate, GatherKickIsTheSecondHalfKickBitForBit) {
  std::mt19937_64 rng(11);
  const double half = 0.5 * 3.3e-6, gx = 0.25, gy = -981.0;
  std::vector<double> fx = random_values(rng, -2.0, 2.0), fy = random_values(rng, -2.0, 2.0);
  std::vector<double> cfx = random_values(rng, -1.0, 1.0), cfy = random_values(rng, -1.0, 1.0);
  const std::vector<double> inv_m = random_values(rng, 100.0, 5000.0);
  std::vector<double> vx = random_values(rng, -30.0, 30.0), vy = random_values(rng, -30.0, 30.0);
  cfx[kB] = -0.0;   // a grain with no pair across blocks, and one with a cancelling one
  cfy[kB + 1] = -fy[kB + 1];
  std::vector<double> rfx = fx, rfy = fy, rcfx = cfx, rcfy = cfy, rvx = vx, rvy = vy;
  for (size_t i = kB; i < kE; ++i) {
    const double fxi = rfx[i] + rcfx[i], fyi = rfy[i] + rcfy[i];
    rcfx[i] = rcfy[i] = 0.0;
    rfx[i] = gx + fxi * inv_m[i];
    rfy[i] = gy + fyi * inv_m[i];
    rvx[i] += half * rfx[i];
    rvy[i] += half * rfy[i];
  }
  gather_kick_range(kB, kE, half, gx, gy, fx.data(), fy.data(), cfx.data(), cfy.data(),
                    inv_m.data(), vx.data(), vy.data());
  expect_same_bits(fx, rfx, "ax");
  expect_same_bits(fy, rfy, "ay");
  expect_same_bits(cfx, rcfx, "column x");
  expect_same_bits(cfy, rcfy, "column y");
  expect_same_bits(vx, rvx, "vx");
  expect_same_bits(vy, rvy, "vy");
  EXPECT_NE(cfx[kB - 1], 0.0);   // outside the range: as it was
  EXPECT_NE(cfx[kE], 0.0);
}

TEST(Integrate, SpinKickIsTheSecondHalfKickOfTheSpinsBitForBit) {
  std::mt19937_64 rng(12);
  const double half = 0.5 * 1e-6;
  const std::vector<double> rtq = random_values(rng, -1.0, 1.0), d = random_values(rng, 0.08, 0.12);
  const std::vector<double> inv_I = random_values(rng, 1e5, 1e7);
  std::vector<double> ctq = random_values(rng, -1.0, 1.0), alpha = random_values(rng, -0.1, 0.1);
  std::vector<double> omega = random_values(rng, -100.0, 100.0);
  std::vector<double> rctq = ctq, ralpha = alpha, romega = omega;
  for (size_t i = kB; i < kE; ++i) {
    const double tq = rtq[i] + rctq[i];
    rctq[i] = 0.0;
    ralpha[i] = (0.5 * d[i] * tq + ralpha[i]) * inv_I[i];
    romega[i] += half * ralpha[i];
  }
  spin_kick_range(kB, kE, half, rtq.data(), ctq.data(), d.data(), inv_I.data(), alpha.data(),
                  omega.data());
  expect_same_bits(ctq, rctq, "column torque");
  expect_same_bits(alpha, ralpha, "alpha");
  expect_same_bits(omega, romega, "omega");
  EXPECT_NE(ctq[kE], 0.0);
}

TEST(Integrate, KickDriftMovesTheGrainsAndFindsTheLargestMoveAndTheGrainsBelow) {
  std::mt19937_64 rng(13);
  const double dt = 3.3e-6, y_below = 0.5;
  std::vector<double> x = random_values(rng, -5.0, 5.0), y = random_values(rng, 0.0, 10.0);
  std::vector<double> vx = random_values(rng, -30.0, 30.0), vy = random_values(rng, -30.0, 30.0);
  const std::vector<double> ax = random_values(rng, -1e4, 1e4), ay = random_values(rng, -1e4, 1e4);
  std::vector<double> xr = x, yr = y;
  for (size_t i = 0; i < kN; ++i) xr[i] -= 1e-4 * static_cast<double>(i % 17);
  xr[kB + 5] = x[kB + 5] - 0.01;                               // the largest move
  xr[kE] = x[kE] - 1.0;                                        // larger, but outside the range
  xr[kB + 7] = std::numeric_limits<double>::quiet_NaN();       // a NaN move is not counted
  std::vector<double> rx = x, ry = y, rvx = vx, rvy = vy;
  double r_max = 0;
  int64_t r_below = 0;
  for (size_t i = kB; i < kE; ++i) {
    rvx[i] += 0.5 * dt * ax[i];
    rvy[i] += 0.5 * dt * ay[i];
    rx[i] += dt * rvx[i];
    ry[i] += dt * rvy[i];
    const double dx = rx[i] - xr[i], dy = ry[i] - yr[i], d2 = dx * dx + dy * dy;
    if (d2 == d2) r_max = std::max(r_max, d2);
    r_below += ry[i] < y_below;
  }
  int64_t below = -1;
  const double mx = kick_drift_range(kB, kE, dt, x.data(), y.data(), vx.data(), vy.data(),
                                     ax.data(), ay.data(), xr.data(), yr.data(), y_below, &below);
  expect_same_bits(x, rx, "x");
  expect_same_bits(y, ry, "y");
  expect_same_bits(vx, rvx, "vx");
  expect_same_bits(vy, rvy, "vy");
  EXPECT_EQ(mx, r_max);
  EXPECT_GT(mx, 0.97e-4);   // the planted move of 0.01 cm, not the one outside
  EXPECT_LT(mx, 1.03e-4);
  EXPECT_EQ(below, r_below);
  EXPECT_GT(below, 0);
}

TEST(Integrate, GatherKickDriftIsTheGatherThenTheNextKickDriftBitForBit) {
  std::mt19937_64 rng(14);
  const double dt = 3.3e-6, gx = 0.0, gy = -981.0, y_below = 0.5;
  std::vector<double> fx = random_values(rng, -2.0, 2.0), fy = random_values(rng, -2.0, 2.0);
  std::vector<double> cfx = random_values(rng, -1.0, 1.0), cfy = random_values(rng, -1.0, 1.0);
  const std::vector<double> inv_m = random_values(rng, 100.0, 5000.0);
  std::vector<double> vx = random_values(rng, -30.0, 30.0), vy = random_values(rng, -30.0, 30.0);
  std::vector<double> x = random_values(rng, -5.0, 5.0), y = random_values(rng, 0.0, 10.0);
  std::vector<double> xr = x, yr = y;
  for (size_t i = 0; i < kN; ++i) yr[i] += 1e-4 * static_cast<double>(i % 13);
  yr[kB + 9] = y[kB + 9] + 0.02;                               // the largest move
  xr[kB + 2] = std::numeric_limits<double>::quiet_NaN();       // not counted
  const std::vector<double> fx0 = fx, fy0 = fy, cfx0 = cfx, cfy0 = cfy, vx0 = vx, vy0 = vy, x0 = x,
                            y0 = y;
  // the two loops one after the other
  std::vector<double> rfx = fx, rfy = fy, rcfx = cfx, rcfy = cfy, rvx = vx, rvy = vy, rx = x, ry = y;
  gather_kick_range(kB, kE, 0.5 * dt, gx, gy, rfx.data(), rfy.data(), rcfx.data(), rcfy.data(),
                    inv_m.data(), rvx.data(), rvy.data());
  int64_t r_below = -1;
  const double r_max = kick_drift_range(kB, kE, dt, rx.data(), ry.data(), rvx.data(), rvy.data(),
                                        rfx.data(), rfy.data(), xr.data(), yr.data(), y_below,
                                        &r_below);
  int64_t below = -1;
  const double mx = gather_kick_drift_range(kB, kE, dt, gx, gy, fx.data(), fy.data(), cfx.data(),
                                            cfy.data(), inv_m.data(), vx.data(), vy.data(),
                                            x.data(), y.data(), xr.data(), yr.data(), y_below,
                                            &below);
  // the force sums left as they were (the next force phase sets them)
  expect_same_bits(fx, fx0, "fx");
  expect_same_bits(fy, fy0, "fy");
  expect_same_bits(cfx, rcfx, "column x");
  expect_same_bits(cfy, rcfy, "column y");
  expect_same_bits(vx, rvx, "vx");
  expect_same_bits(vy, rvy, "vy");
  expect_same_bits(x, rx, "x");
  expect_same_bits(y, ry, "y");
  EXPECT_EQ(mx, r_max);
  EXPECT_GT(mx, 3.9e-4);   // the planted move of 0.02 cm
  EXPECT_EQ(below, r_below);
  EXPECT_GT(below, 0);
  EXPECT_NE(cfx[kE], 0.0);   // outside the range: as it was

  // the same pass for a bound: the same grains, and the largest speed and
  // coordinate in place of the largest move
  std::vector<double> sfx = fx0, sfy = fy0, scfx = cfx0, scfy = cfy0, svx = vx0, svy = vy0,
                      sx = x0, sy = y0;
  sx[kB + 11] = -7.5;    // the largest coordinate (after a drift of about 1e-4 cm)
  svy[kB + 20] = 95.0;   // the fastest grain
  int64_t s_below = -1;
  double max_abs = -1;
  const double mu2 = gather_kick_drift_speed_range(
      kB, kE, dt, gx, gy, sfx.data(), sfy.data(), scfx.data(), scfy.data(), inv_m.data(),
      svx.data(), svy.data(), sx.data(), sy.data(), y_below, &s_below, &max_abs);
  double r_u2 = 0, r_abs = 0;
  for (size_t i = kB; i < kE; ++i) {
    r_u2 = std::max(r_u2, svx[i] * svx[i] + svy[i] * svy[i]);
    r_abs = std::max({r_abs, std::fabs(sx[i]), std::fabs(sy[i])});
  }
  EXPECT_EQ(mu2, r_u2);
  EXPECT_GT(mu2, 94.0 * 94.0);
  EXPECT_EQ(max_abs, r_abs);
  EXPECT_GT(max_abs, 7.49);
  EXPECT_EQ(s_below, r_below);
  expect_same_bits(scfx, rcfx, "column x (speeds)");
  expect_same_bits(sfx, fx0, "fx (speeds)");
  for (size_t i : {kB, kB + 1, kE - 1}) {   // the same drift as the pass above
    EXPECT_EQ(sx[i], rx[i]);
    EXPECT_EQ(svy[i], rvy[i]);
  }
  // and the moves computed apart, as the drift computes them
  EXPECT_EQ(max_moved_range(kB, kE, x.data(), y.data(), xr.data(), yr.data()), r_max);
  EXPECT_LT(max_moved_range(kB, kB + 9, x.data(), y.data(), xr.data(), yr.data()), r_max);
}

// The bound, step by step over drifts of grains moving fast and turning,
// far from the origin and near it, stays at or above the largest move as
// kick_drift_range computes it, and close to it while the grains go
// straight.
TEST(Integrate, MoveBoundStaysAboveTheComputedMoves) {
  std::mt19937_64 rng(15);
  for (const double origin : {0.0, 3.0, 250.0}) {
    const double dt = 3.3e-6, y_below = -1e9;
    std::vector<double> x = random_values(rng, -5.0, 5.0), y = random_values(rng, 0.0, 10.0);
    for (double& v : x) v += origin;
    std::vector<double> vx = random_values(rng, -100.0, 100.0), vy = random_values(rng, -100.0, 100.0);
    const std::vector<double> xr = x, yr = y;
    std::vector<double> fx(kN), fy(kN), cfx(kN, 0.0), cfy(kN, 0.0);
    const std::vector<double> inv_m(kN, 1.0);
    MoveBound bound;
    bound.set_computed(max_moved_range(0, kN, x.data(), y.data(), xr.data(), yr.data()));
    EXPECT_EQ(bound.cm, 0.0);
    for (int s = 0; s < 400; ++s) {
      // forces that turn the grains now and then
      std::uniform_real_distribution<double> f(-3e6, 3e6);
      for (size_t i = 0; i < kN; ++i) fx[i] = fy[i] = s % 50 == 7 ? f(rng) : 0.0;
      int64_t below = 0;
      double max_abs = 0;
      const double mu2 =
          gather_kick_drift_speed_range(0, kN, dt, 0.0, -981.0, fx.data(), fy.data(), cfx.data(),
                                        cfy.data(), inv_m.data(), vx.data(), vy.data(), x.data(),
                                        y.data(), y_below, &below, &max_abs);
      bound.add_drift(dt, mu2, max_abs);
      const double m = max_moved_range(0, kN, x.data(), y.data(), xr.data(), yr.data());
      ASSERT_GE(bound.cm * bound.cm, m) << "step " << s << ", origin " << origin;
      if (s == 5) EXPECT_LT(bound.cm, 1.001 * std::sqrt(m));   // going straight so far
    }
    MoveBound again;
    again.set_computed(1e-4);
    EXPECT_GE(again.cm, 1e-2);
    EXPECT_LT(again.cm, 1.0000001e-2);
  }
}

}  // namespace
}  // namespace hopper
