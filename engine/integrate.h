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

}  // namespace hopper
