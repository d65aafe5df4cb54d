#include "engine/contact_batch.h"

#include <cmath>

#include "engine/target_clones.h"

namespace hopper {
namespace {

// contact_force() of contact_law.h, operation for operation, with every
// branch turned into a select; the coefficients' switches (μ > 0, k_s > 0,
// the clamp) are the same for every pair and decided outside the loop.
template <bool kSpin, bool kFriction, bool kSpring, bool kClamp>
[[gnu::always_inline]] inline void batch(const ContactBatch& b, const double* __restrict bR,
                                         const double* __restrict bm, size_t n, const ContactCoeffs& c,
                  double* __restrict ds, double* __restrict fx, double* __restrict fy,
                  double* __restrict ft) {
  const double Y = c.Y, gamma = c.gamma, gamma_s = c.gamma_s, k_s = c.k_s, mu = c.mu, dt = c.dt;
  const double inv_k_s = c.inv_k_s;
  const double* __restrict bdx = b.dx;
  const double* __restrict bdy = b.dy;
  const double* __restrict bdvx = b.dvx;
  const double* __restrict bdvy = b.dvy;
  const double* __restrict bspin = b.spin;
  for (size_t q = 0; q < n; ++q) {
    const double dx = bdx[q], dy = bdy[q], dvx = bdvx[q], dvy = bdvy[q], R = bR[q];
    const double m_eff = bm[q];
    const double r2 = dx * dx + dy * dy;
    const bool touch = !(r2 >= R * R);   // as contact_force(), NaN included
    const double r = std::sqrt(r2);
    const bool apart = r > 0.0;
    const double inv = 1.0 / (apart ? r : 1.0);
    const double nx = apart ? dx * inv : 1.0;
    const double ny = apart ? dy * inv : 0.0;
    const double xi = R - r;
    const double vn = dvx * nx + dvy * ny;
    double fn = Y * xi + gamma * m_eff * vn;
    if (kClamp) fn = fn < 0.0 ? 0.0 : fn;
    const double vt = dvy * nx - dvx * ny + (kSpin ? bspin[q] : 0.0);
    double f_t = 0.0, s = 0.0;
    if (kFriction) {
      s = kSpring ? ds[q] + vt * dt : 0.0;
      const double trial = -(k_s * s + gamma_s * m_eff * vt);
      const double cap = mu * (fn > 0.0 ? fn : 0.0);
      const bool slip = std::fabs(trial) > cap;
      f_t = slip ? std::copysign(cap, trial) : trial;
      if (kSpring) {
        const double back = -(f_t + gamma_s * m_eff * vt) * inv_k_s;
        s = slip ? back : s;
      }
    }
    ds[q] = touch ? s : 0.0;
    fx[q] = touch ? -fn * nx - f_t * ny : 0.0;
    fy[q] = touch ? -fn * ny + f_t * nx : 0.0;
    ft[q] = touch ? f_t : 0.0;
  }
}

template <bool kSpin, bool kFriction, bool kSpring>
[[gnu::always_inline]] inline void batch_clamp(const ContactBatch& b, const double* R, const double* m, size_t n, const ContactCoeffs& c, double* ds,
                        double* fx, double* fy, double* ft) {
  if (c.clamp) batch<kSpin, kFriction, kSpring, true>(b, R, m, n, c, ds, fx, fy, ft);
  else batch<kSpin, kFriction, kSpring, false>(b, R, m, n, c, ds, fx, fy, ft);
}

template <bool kSpin>
[[gnu::always_inline]] inline void batch_law(const ContactBatch& b, const double* R, const double* m, size_t n, const ContactCoeffs& c, double* ds,
                      double* fx, double* fy, double* ft) {
  if (!(c.mu > 0.0)) batch_clamp<kSpin, false, false>(b, R, m, n, c, ds, fx, fy, ft);
  else if (c.k_s > 0.0) batch_clamp<kSpin, true, true>(b, R, m, n, c, ds, fx, fy, ft);
  else batch_clamp<kSpin, true, false>(b, R, m, n, c, ds, fx, fy, ft);
}

}  // namespace

HOPPER_CLONES
void contact_forces_batch(const ContactBatch& b, const double* R, const double* m, size_t n,
                          bool with_spin, const ContactCoeffs& c, double* ds, double* fx,
                          double* fy, double* ft) {
  if (with_spin) batch_law<true>(b, R, m, n, c, ds, fx, fy, ft);
  else batch_law<false>(b, R, m, n, c, ds, fx, fy, ft);
}

}  // namespace hopper
