// State: what evolves during a run, as structure-of-arrays.
//
// Hot per-grain data is in contiguous arrays indexed by the grain's current
// slot; slots are re-ordered by cell now and then for cache locality, while
// `id` stays with the grain for its whole life (0..N-1) and keys the contact
// history and every output. Who writes what: the integrator writes x, y, vx,
// vy, omega; the force phase writes ax, ay, alpha; the neighbour list writes
// x_ref, y_ref (positions at the last list build); the outflow writes
// nothing here but removes or re-inserts whole grains.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/big_vector.h"

namespace hopper {

struct Grains {
  BigVector<double> x, y;         // cm, centre
  BigVector<double> vx, vy;       // cm/s
  BigVector<double> ax, ay;       // cm/s², at the last force evaluation
  BigVector<double> omega;        // rad/s, counter-clockwise (rotation on)
  BigVector<double> alpha;        // rad/s²
  BigVector<double> d;            // cm, diameter
  BigVector<double> m;            // g, mass ρ·(π/6)·d³
  BigVector<double> inv_m;        // 1/g
  BigVector<double> inv_I;        // 1/(g cm²), I = (2/5)·m·(d/2)²
  BigVector<double> x_ref, y_ref;  // cm, position at the last list build
  BigVector<float> layer;         // initial height, cm (for colouring by layer)
  BigVector<uint32_t> id;         // stable identity, 0..N-1

  size_t size() const { return x.size(); }
};

}  // namespace hopper
