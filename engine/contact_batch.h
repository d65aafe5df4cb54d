// The contact law (contact_law.h) over a batch of contacts at once.
//
// The step gathers the relative positions and velocities of up to
// kContactBatch listed pairs into a ContactBatch (structure of arrays), then
// runs contact_forces_batch over it: one loop without branches, which the
// compiler vectorises, computing every listed pair as if it touched and
// selecting at the end (pairs apart get zero force and a reset spring).
// Every result is the same bits as contact_force() on the same inputs (the
// same operations in the same order; tests/engine/test_contact.cpp checks
// it on random and edge-case inputs), so the batch is only a faster way to
// evaluate the one law.
#pragma once

#include <cstddef>

#include "engine/contact_law.h"

namespace hopper {

constexpr size_t kContactBatch = 128;

struct ContactBatch {
  // dx, dy = r_j − r_i (cm); dvx, dvy = v_i − v_j (cm/s); spin =
  // ω_i R_i + ω_j R_j (cm/s; read only with_spin)
  alignas(64) double dx[kContactBatch];
  alignas(64) double dy[kContactBatch];
  alignas(64) double dvx[kContactBatch];
  alignas(64) double dvy[kContactBatch];
  alignas(64) double spin[kContactBatch];
};

// n ≤ kContactBatch contacts of `b`, whose sums of radii R (cm) and
// effective masses m (g: m_i m_j/(m_i + m_j), m_i on a wall grain) are
// R[0..n) and m[0..n) (the pair list keeps both): updates the springs
// ds[0..n), writes
// the forces on i (fx, fy, g cm/s²) and F_t (ft). `c` comes with its
// inverses (ContactCoeffs::with_inverses). Without spin, v_t has 0.0 added
// in its place, as contact_force() with spin = 0.
void contact_forces_batch(const ContactBatch& b, const double* R, const double* m, size_t n,
                          bool with_spin, const ContactCoeffs& c, double* ds, double* fx,
                          double* fy, double* ft);

}  // namespace hopper
