// The grain-wise loops of the velocity Verlet step, as plain loops over
// arrays that the compiler vectorises (AVX-512 and AVX2 clones beside the
// baseline; the same bits on each).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace hopper {

// Half kick and drift of grains [b, e): v += ½Δt a, x += Δt v. Returns the
// largest squared displacement from (xr, yr), cm² (NaN displacements are
// not counted), and sets *below to the number of grains that end below
// y_below_cm.
double kick_drift_range(size_t b, size_t e, double dt, double* x, double* y, double* vx,
                        double* vy, const double* ax, const double* ay, const double* xr,
                        const double* yr, double y_below_cm, int64_t* below);

// The second half kick of grains [b, e), their forces in (fx, fy) plus
// (cfx, cfy) (g cm/s²): a = g + (fx + cfx)/m, written to (fx, fy), and
// v += ½Δt a (half = ½Δt, s; (gx, gy) cm/s²); (cfx, cfy) cleared.
void gather_kick_range(size_t b, size_t e, double half, double gx, double gy, double* fx,
                       double* fy, double* cfx, double* cfy, const double* inv_m, double* vx,
                       double* vy);

// The second half kick of grains [b, e) as gather_kick_range, then at once
// the next step's half kick and drift as kick_drift_range (dt = 2 half):
// the same operations on each grain, in the same order, in one pass. The
// accelerations are not written: (fx, fy) keep the force sums, for a force
// phase that sets them anew before anything reads them.
double gather_kick_drift_range(size_t b, size_t e, double dt, double gx, double gy,
                               const double* fx, const double* fy, double* cfx, double* cfy,
                               const double* inv_m, double* vx, double* vy, double* x, double* y,
                               const double* xr, const double* yr, double y_below_cm,
                               int64_t* below);

// The same pass, without the moves from (xr, yr): it returns the largest
// squared drift velocity of the grains, (cm/s)², and sets *max_abs_cm to the
// largest |x| or |y| after the drift, cm (NaN not counted in either), from
// which a bound on the move of the step follows (MoveBound).
double gather_kick_drift_speed_range(size_t b, size_t e, double dt, double gx, double gy,
                                     const double* fx, const double* fy, double* cfx,
                                     double* cfy, const double* inv_m, double* vx, double* vy,
                                     double* x, double* y, double y_below_cm, int64_t* below,
                                     double* max_abs_cm);

// The largest squared move of grains [b, e) from (xr, yr), cm² (NaN not
// counted), as kick_drift_range returns it.
double max_moved_range(size_t b, size_t e, const double* x, const double* y, const double* xr,
                       const double* yr);

// A bound, in cm, on how far any grain of a set has moved since the list's
// build, kept from step to step without reading where they were then. A
// step's drift x += Δt u moves a grain by at most Δt |u| (1 + 2⁻⁵²) plus
// half an ulp of each coordinate it lands on (2⁻⁵³ max(|x|, |y|) each); a
// move computed as kick_drift_range computes it is within a relative
// 2⁻⁵¹ of the true one. The bound takes those with a wide margin (2⁻⁴⁰
// relative, 2⁻⁵⁰ of the largest coordinate a step) and its sums rounded
// up, so that it stays above every true move, and its square above every
// squared move kick_drift_range would compute, however many steps it
// spans.
struct MoveBound {
  double cm = 0;
  // a move computed as kick_drift_range does (its square, cm²)
  void set_computed(double max_d2_cm2) { cm = std::sqrt(max_d2_cm2) * (1.0 + 0x1p-40); }
  // a drift of Δt (s) whose largest squared speed was max_u2 ((cm/s)²),
  // the grains landing at most max_abs_cm from the origin in x or y
  void add_drift(double dt_s, double max_u2, double max_abs_cm) {
    // (the sum rounded up: the next double above the nearest)
    cm = std::nextafter(cm + (dt_s * std::sqrt(max_u2) * (1.0 + 0x1p-40) + max_abs_cm * 0x1p-50),
                        HUGE_VAL);
  }
};

// The same for the spins of grains [b, e) (rotation on): the torque is
// ½d (rtq + ctq) (row and column sums of F_t, g cm/s²) plus the wall
// torque already in alpha (g cm²/s²); α = torque/I, written to alpha
// (rad/s²), ω += ½Δt α; ctq cleared.
void spin_kick_range(size_t b, size_t e, double half, const double* rtq, double* ctq,
                     const double* d, const double* inv_I, double* alpha, double* omega);

// The passes above from one copy of the grains' state into another, for a
// team's batch (Simulation::batch_steps): the force phase reads one copy
// while the threads' gathers write the other, so that no thread writes
// what another thread's forces read. The velocities and positions are read
// from (vx0, vy0, x0, y0) and written to (vx, vy, x, y), the spins from
// omega0 into omega, by the same operations, in the same order, as the
// passes in place; gather_kick_to_range copies the positions.
void gather_kick_to_range(size_t b, size_t e, double half, double gx, double gy, double* fx,
                          double* fy, double* cfx, double* cfy, const double* inv_m,
                          const double* vx0, const double* vy0, const double* x0,
                          const double* y0, double* vx, double* vy, double* x, double* y);
double gather_kick_drift_to_range(size_t b, size_t e, double dt, double gx, double gy,
                                  const double* fx, const double* fy, double* cfx, double* cfy,
                                  const double* inv_m, const double* vx0, const double* vy0,
                                  const double* x0, const double* y0, double* vx, double* vy,
                                  double* x, double* y, const double* xr, const double* yr,
                                  double y_below_cm, int64_t* below);
double gather_kick_drift_speed_to_range(size_t b, size_t e, double dt, double gx, double gy,
                                        const double* fx, const double* fy, double* cfx,
                                        double* cfy, const double* inv_m, const double* vx0,
                                        const double* vy0, const double* x0, const double* y0,
                                        double* vx, double* vy, double* x, double* y,
                                        double y_below_cm, int64_t* below, double* max_abs_cm);
// spin_kick_range from omega0 into omega; with `twice`, the next step's
// first half kick ω += ½Δt α as well (the batch's steps but its last)
void spin_kick_to_range(size_t b, size_t e, double half, const double* rtq, double* ctq,
                        const double* d, const double* inv_I, double* alpha, const double* omega0,
                        double* omega, bool twice);

}  // namespace hopper
