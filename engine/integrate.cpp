#include "engine/integrate.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "engine/target_clones.h"

namespace hopper {

namespace {

// The largest of values that are +0 or positive, kept in mx as the largest
// bit pattern (the IEEE patterns of such numbers order as integers do, and
// an integer maximum vectorises where a floating point one, with NaN's
// rules, does not; NaN's pattern is above every number, so NaN is masked
// out first). Inlined into each loop, for the loop's clone.
[[gnu::always_inline]] inline void largest(double v, int64_t& mx) {
  int64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits = v == v ? bits : 0;
  mx = bits > mx ? bits : mx;
}

// A grain's squared move from (xr, yr) to (x, y), cm².
[[gnu::always_inline]] inline double squared_move(double x, double y, double xr, double yr) {
  const double dx = x - xr, dy = y - yr;
  return dx * dx + dy * dy;
}

// The drift's test of grain i, now at (x, y): its squared move from (xr,
// yr) into the largest, mx, and whether it is below y_below into count.
[[gnu::always_inline]] inline void moved(double x, double y, double xr, double yr, double y_below,
                                         int64_t& mx, int64_t& count) {
  largest(squared_move(x, y, xr, yr), mx);
  count += y < y_below ? 1 : 0;
}

// Grain i's second half kick, from its force sums (fx + cfx, cleared) and
// its velocity (vxi, vyi), then at once the next step's first half kick:
// (ux, uy), the velocity it drifts with, as gather_kick_range and
// kick_drift_range compute it.
[[gnu::always_inline]] inline void kick_kick(size_t i, double half, double gx, double gy,
                                             const double* __restrict fx,
                                             const double* __restrict fy, double* __restrict cfx,
                                             double* __restrict cfy,
                                             const double* __restrict inv_m, double vxi,
                                             double vyi, double& ux, double& uy) {
  const double ai = gx + (fx[i] + cfx[i]) * inv_m[i], bi = gy + (fy[i] + cfy[i]) * inv_m[i];
  cfx[i] = cfy[i] = 0.0;
  ux = vxi + half * ai;
  uy = vyi + half * bi;
  ux += half * ai;
  uy += half * bi;
}

// kick_kick, then the drift, in place
[[gnu::always_inline]] inline void kick_kick_drift(
    size_t i, double dt, double half, double gx, double gy, const double* __restrict fx,
    const double* __restrict fy, double* __restrict cfx, double* __restrict cfy,
    const double* __restrict inv_m, double* __restrict vx, double* __restrict vy,
    double* __restrict x, double* __restrict y, double& ux, double& uy) {
  kick_kick(i, half, gx, gy, fx, fy, cfx, cfy, inv_m, vx[i], vy[i], ux, uy);
  vx[i] = ux;
  vy[i] = uy;
  x[i] += dt * ux;
  y[i] += dt * uy;
}

// the same from one copy of the state (vx0, vy0, x0, y0) into another
// (vx, vy, x, y)
[[gnu::always_inline]] inline void kick_kick_drift_to(
    size_t i, double dt, double half, double gx, double gy, const double* __restrict fx,
    const double* __restrict fy, double* __restrict cfx, double* __restrict cfy,
    const double* __restrict inv_m, const double* __restrict vx0, const double* __restrict vy0,
    const double* __restrict x0, const double* __restrict y0, double* __restrict vx,
    double* __restrict vy, double* __restrict x, double* __restrict y, double& ux, double& uy) {
  kick_kick(i, half, gx, gy, fx, fy, cfx, cfy, inv_m, vx0[i], vy0[i], ux, uy);
  vx[i] = ux;
  vy[i] = uy;
  x[i] = x0[i] + dt * ux;
  y[i] = y0[i] + dt * uy;
}

double as_double(int64_t bits) {
  double out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

}  // namespace

HOPPER_CLONES
double kick_drift_range(size_t b, size_t e, double dt, double* __restrict x, double* __restrict y,
                        double* __restrict vx, double* __restrict vy,
                        const double* __restrict ax, const double* __restrict ay,
                        const double* __restrict xr, const double* __restrict yr,
                        double y_below, int64_t* below) {
  const double half = 0.5 * dt;
  int64_t mx = 0, count = 0;
  for (size_t i = b; i < e; ++i) {
    vx[i] += half * ax[i];
    vy[i] += half * ay[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    moved(x[i], y[i], xr[i], yr[i], y_below, mx, count);
  }
  *below = count;
  return as_double(mx);
}

HOPPER_CLONES
void gather_kick_range(size_t b, size_t e, double half, double gx, double gy,
                       double* __restrict fx, double* __restrict fy, double* __restrict cfx,
                       double* __restrict cfy, const double* __restrict inv_m,
                       double* __restrict vx, double* __restrict vy) {
  for (size_t i = b; i < e; ++i) {
    const double ai = gx + (fx[i] + cfx[i]) * inv_m[i], bi = gy + (fy[i] + cfy[i]) * inv_m[i];
    cfx[i] = cfy[i] = 0.0;
    fx[i] = ai;
    fy[i] = bi;
    vx[i] += half * ai;
    vy[i] += half * bi;
  }
}

HOPPER_CLONES
double gather_kick_drift_range(size_t b, size_t e, double dt, double gx, double gy,
                               const double* __restrict fx, const double* __restrict fy,
                               double* __restrict cfx, double* __restrict cfy,
                               const double* __restrict inv_m, double* __restrict vx,
                               double* __restrict vy, double* __restrict x, double* __restrict y,
                               const double* __restrict xr, const double* __restrict yr,
                               double y_below, int64_t* below) {
  const double half = 0.5 * dt;
  int64_t mx = 0, count = 0;
  for (size_t i = b; i < e; ++i) {
    double ux, uy;
    kick_kick_drift(i, dt, half, gx, gy, fx, fy, cfx, cfy, inv_m, vx, vy, x, y, ux, uy);
    moved(x[i], y[i], xr[i], yr[i], y_below, mx, count);
  }
  *below = count;
  return as_double(mx);
}

HOPPER_CLONES
double gather_kick_drift_speed_range(size_t b, size_t e, double dt, double gx, double gy,
                                     const double* __restrict fx, const double* __restrict fy,
                                     double* __restrict cfx, double* __restrict cfy,
                                     const double* __restrict inv_m, double* __restrict vx,
                                     double* __restrict vy, double* __restrict x,
                                     double* __restrict y, double y_below, int64_t* below,
                                     double* max_abs) {
  const double half = 0.5 * dt;
  int64_t mu = 0, ma = 0, count = 0;
  for (size_t i = b; i < e; ++i) {
    double ux, uy;
    kick_kick_drift(i, dt, half, gx, gy, fx, fy, cfx, cfy, inv_m, vx, vy, x, y, ux, uy);
    largest(ux * ux + uy * uy, mu);
    largest(std::fabs(x[i]) > std::fabs(y[i]) ? std::fabs(x[i]) : std::fabs(y[i]), ma);
    count += y[i] < y_below ? 1 : 0;
  }
  *below = count;
  *max_abs = as_double(ma);
  return as_double(mu);
}

HOPPER_CLONES
double max_moved_range(size_t b, size_t e, const double* __restrict x, const double* __restrict y,
                       const double* __restrict xr, const double* __restrict yr) {
  int64_t mx = 0;
  for (size_t i = b; i < e; ++i) largest(squared_move(x[i], y[i], xr[i], yr[i]), mx);
  return as_double(mx);
}

HOPPER_CLONES
void spin_kick_range(size_t b, size_t e, double half, const double* __restrict rtq,
                     double* __restrict ctq, const double* __restrict d,
                     const double* __restrict inv_I, double* __restrict alpha,
                     double* __restrict omega) {
  for (size_t i = b; i < e; ++i) {
    const double tq = rtq[i] + ctq[i];
    ctq[i] = 0.0;
    alpha[i] = (0.5 * d[i] * tq + alpha[i]) * inv_I[i];
    omega[i] += half * alpha[i];
  }
}

HOPPER_CLONES
void gather_kick_to_range(size_t b, size_t e, double half, double gx, double gy,
                          double* __restrict fx, double* __restrict fy, double* __restrict cfx,
                          double* __restrict cfy, const double* __restrict inv_m,
                          const double* __restrict vx0, const double* __restrict vy0,
                          const double* __restrict x0, const double* __restrict y0,
                          double* __restrict vx, double* __restrict vy, double* __restrict x,
                          double* __restrict y) {
  for (size_t i = b; i < e; ++i) {
    const double ai = gx + (fx[i] + cfx[i]) * inv_m[i], bi = gy + (fy[i] + cfy[i]) * inv_m[i];
    cfx[i] = cfy[i] = 0.0;
    fx[i] = ai;
    fy[i] = bi;
    vx[i] = vx0[i] + half * ai;
    vy[i] = vy0[i] + half * bi;
    x[i] = x0[i];
    y[i] = y0[i];
  }
}

HOPPER_CLONES
double gather_kick_drift_to_range(size_t b, size_t e, double dt, double gx, double gy,
                                  const double* __restrict fx, const double* __restrict fy,
                                  double* __restrict cfx, double* __restrict cfy,
                                  const double* __restrict inv_m, const double* __restrict vx0,
                                  const double* __restrict vy0, const double* __restrict x0,
                                  const double* __restrict y0, double* __restrict vx,
                                  double* __restrict vy, double* __restrict x,
                                  double* __restrict y, const double* __restrict xr,
                                  const double* __restrict yr, double y_below, int64_t* below) {
  const double half = 0.5 * dt;
  int64_t mx = 0, count = 0;
  for (size_t i = b; i < e; ++i) {
    double ux, uy;
    kick_kick_drift_to(i, dt, half, gx, gy, fx, fy, cfx, cfy, inv_m, vx0, vy0, x0, y0, vx, vy, x,
                       y, ux, uy);
    moved(x[i], y[i], xr[i], yr[i], y_below, mx, count);
  }
  *below = count;
  return as_double(mx);
}

HOPPER_CLONES
double gather_kick_drift_speed_to_range(
    size_t b, size_t e, double dt, double gx, double gy, const double* __restrict fx,
    const double* __restrict fy, double* __restrict cfx, double* __restrict cfy,
    const double* __restrict inv_m, const double* __restrict vx0, const double* __restrict vy0,
    const double* __restrict x0, const double* __restrict y0, double* __restrict vx,
    double* __restrict vy, double* __restrict x, double* __restrict y, double y_below,
    int64_t* below, double* max_abs) {
  const double half = 0.5 * dt;
  int64_t mu = 0, ma = 0, count = 0;
  for (size_t i = b; i < e; ++i) {
    double ux, uy;
    kick_kick_drift_to(i, dt, half, gx, gy, fx, fy, cfx, cfy, inv_m, vx0, vy0, x0, y0, vx, vy, x,
                       y, ux, uy);
    largest(ux * ux + uy * uy, mu);
    largest(std::fabs(x[i]) > std::fabs(y[i]) ? std::fabs(x[i]) : std::fabs(y[i]), ma);
    count += y[i] < y_below ? 1 : 0;
  }
  *below = count;
  *max_abs = as_double(ma);
  return as_double(mu);
}

HOPPER_CLONES
void spin_kick_to_range(size_t b, size_t e, double half, const double* __restrict rtq,
                        double* __restrict ctq, const double* __restrict d,
                        const double* __restrict inv_I, double* __restrict alpha,
                        const double* __restrict omega0, double* __restrict omega, bool twice) {
  for (size_t i = b; i < e; ++i) {
    const double tq = rtq[i] + ctq[i];
    ctq[i] = 0.0;
    alpha[i] = (0.5 * d[i] * tq + alpha[i]) * inv_I[i];
    double w = omega0[i] + half * alpha[i];
    if (twice) w += half * alpha[i];
    omega[i] = w;
  }
}

}  // namespace hopper
