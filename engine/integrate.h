// The grain-wise loops of the velocity Verlet step, as plain loops over
// arrays that the compiler vectorises (AVX-512 and AVX2 clones beside the
// baseline; the same bits on each).
#pragma once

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
// the same operations on each grain, in the same order, in one pass.
double gather_kick_drift_range(size_t b, size_t e, double dt, double gx, double gy, double* fx,
                               double* fy, double* cfx, double* cfy, const double* inv_m,
                               double* vx, double* vy, double* x, double* y, const double* xr,
                               const double* yr, double y_below_cm, int64_t* below);

// The same for the spins of grains [b, e) (rotation on): the torque is
// ½d (rtq + ctq) (row and column sums of F_t, g cm/s²) plus the wall
// torque already in alpha (g cm²/s²); α = torque/I, written to alpha
// (rad/s²), ω += ½Δt α; ctq cleared.
void spin_kick_range(size_t b, size_t e, double half, const double* rtq, double* ctq,
                     const double* d, const double* inv_I, double* alpha, double* omega);

}  // namespace hopper
