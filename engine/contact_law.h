// The contact law of one pair (PHYSICS.md §2; docs/model.md derives it).
//
// normal force = Hookean spring on the overlap + damping of the normal
// relative velocity (eqs. 1a, 1b); tangential force = Cundall-Strack spring
// δs grown by v_t·Δt, plus damping of v_t, capped by Coulomb's μ·F_n, where
// the spring slips back onto the cap (eqs. 2a, 2b and 2c in one law):
//   k_s = 0, γ_s > 0  -> eq. 2c, dynamic friction min(γ_s m v_t, μ F_n)
//   γ_s = 0           -> eq. 2b, pure static friction min(k_s δs, μ F_n)
//   μ = 0             -> no tangential force
//
// Sign convention: n points from grain i to grain j, t is n rotated by +90°
// (counter-clockwise), v_ij = v_i − v_j, v_n = v_ij·n > 0 while approaching,
// angular velocities ω are counter-clockwise positive. The relative velocity
// of the contact points along t is v_t = v_ij·t + ω_i R_i + ω_j R_j: the
// contact point of i moves by ω_i R_i t, that of j (on the far side of j's
// centre) by −ω_j R_j t. Force on i: −F_n n + F_t t; on j the opposite;
// torque on i: R_i F_t, on j: R_j F_t. PHYSICS.md writes the spin term with a
// minus sign for clockwise-positive ω; with ω counter-clockwise it is a plus.
// PHYSICS.md also writes F_n = Y ξ − γ m_eff v_n; with v_n > 0 approaching
// that would feed energy into every collision, so the damping here opposes
// the normal relative velocity, as eq. 1b of the paper has it.
#pragma once

#include <cmath>

namespace hopper {

struct ContactCoeffs {
  double Y = 0;         // g/s²
  double gamma = 0;     // 1/s
  double gamma_s = 0;   // 1/s
  double k_s = 0;       // g/s²
  double inv_k_s = 0;   // s²/g: 1/k_s (0 when k_s = 0), set by with_inverses()
  double mu = 0;
  double dt = 0;        // s
  bool clamp = true;    // F_n ≥ 0

  // the coefficients with inv_k_s filled in
  ContactCoeffs with_inverses() const {
    ContactCoeffs c = *this;
    c.inv_k_s = k_s > 0.0 ? 1.0 / k_s : 0.0;
    return c;
  }
};

// One contact. dx, dy = r_j − r_i (cm); dvx, dvy = v_i − v_j (cm/s); R = sum
// of radii (cm); spin = ω_i R_i + ω_j R_j (cm/s, 0 without rotation). Updates
// the spring ds (cm), writes the force on i (g cm/s²) and F_t. Returns the
// overlap (cm), ≤ 0 when the grains do not touch (then ds is reset). `c`
// comes with its inverses (ContactCoeffs::with_inverses).
inline double contact_force(double dx, double dy, double dvx, double dvy, double R, double m_eff,
                            double spin, const ContactCoeffs& c, double& ds, double& fx,
                            double& fy, double& ft) {
  const double r2 = dx * dx + dy * dy;
  if (r2 >= R * R) {
    ds = 0.0;
    fx = fy = ft = 0.0;
    return 0.0;
  }
  // normal force = Hookean contact + normal velocity damping
  const double r = std::sqrt(r2);
  double nx = 1.0, ny = 0.0;
  if (r > 0.0) {
    const double inv = 1.0 / r;
    nx = dx * inv;
    ny = dy * inv;
  }
  const double xi = R - r;
  const double vn = dvx * nx + dvy * ny;
  double fn = c.Y * xi + c.gamma * m_eff * vn;
  if (c.clamp && fn < 0.0) fn = 0.0;

  // shear history: the spring grows with the tangential slip
  const double vt = dvy * nx - dvx * ny + spin;
  double f_t = 0.0;
  if (c.mu > 0.0) {
    double s = c.k_s > 0.0 ? ds + vt * c.dt : 0.0;
    f_t = -(c.k_s * s + c.gamma_s * m_eff * vt);
    // Coulomb cap: the spring slips back onto the cone
    const double cap = c.mu * (fn > 0.0 ? fn : 0.0);
    if (std::fabs(f_t) > cap) {
      f_t = std::copysign(cap, f_t);
      if (c.k_s > 0.0) s = -(f_t + c.gamma_s * m_eff * vt) * c.inv_k_s;
    }
    ds = s;
  } else {
    ds = 0.0;
  }
  fx = -fn * nx - f_t * ny;
  fy = -fn * ny + f_t * nx;
  ft = f_t;
  return xi;
}

}  // namespace hopper
