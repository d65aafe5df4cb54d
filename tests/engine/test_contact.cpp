// The contact law against closed forms: restitution and contact time of a
// head-on collision, the friction threshold on a tilted wall, and energy
// conservation without dissipation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "engine/contact_batch.h"
#include "engine/rng.h"
#include "engine/simulation.h"
#include "tests/engine/lattice_scene.h"

using namespace hopper;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kD = 0.1;  // cm

// tolerance of the comparison with the analytic spring-dashpot solution: the
// time step is t_c/200, so the integration error is far below it
constexpr double kRestitutionTol = 0.01;

struct Collision {
  double e;          // |v_rel after| / |v_rel before|
  double t_force_s;  // time with a non-zero contact force
};

double mass(double d) { return 2.5 * kPi / 6.0 * d * d * d; }

Collision collide(double gamma, bool clamp, double* tc_out = nullptr) {
  Params p;
  p.contact.gamma_hz = gamma;
  p.contact.mu = 0;
  p.contact.clamp_normal = clamp;
  const double m_eff = 0.5 * mass(kD);
  const double tc = collision_time_s(p.contact, m_eff);
  if (tc_out) *tc_out = tc;
  p.run.dt_s = tc / 200;
  const double v0 = 10.0;  // cm/s, each grain
  Scene s;
  s.grains.push_back({-0.5 * kD - 0.01, 0.0, v0, 0.0, kD});
  s.grains.push_back({0.5 * kD + 0.01, 0.0, -v0, 0.0, kD});
  Simulation sim(p, s);
  int64_t force_steps = 0;
  for (int k = 0; k < 200000; ++k) {
    sim.step();
    const auto& g = sim.grains();
    if (g.ax[0] != 0.0) ++force_steps;
    const double gap = std::fabs(g.x[1] - g.x[0]) - kD;
    if (gap > 0.005 && g.vx[0] < 0) break;  // separated and moving apart
  }
  const auto& g = sim.grains();
  Collision c;
  c.e = std::fabs(g.vx[1] - g.vx[0]) / (2 * v0);
  c.t_force_s = static_cast<double>(force_steps) * p.run.dt_s;
  return c;
}

}  // namespace

TEST(Contact, RestitutionAndDurationMatchLinearSpringDashpot) {
  const double m_eff = 0.5 * mass(kD);
  for (double gamma : {0.0, 500.0, 5000.0, 20000.0}) {
    double tc;
    Collision c = collide(gamma, /*clamp=*/false, &tc);
    const double e = std::exp(-0.5 * gamma * tc);
    EXPECT_NEAR(c.e, e, kRestitutionTol * e) << "gamma " << gamma;
    EXPECT_NEAR(c.t_force_s, tc, kRestitutionTol * tc) << "gamma " << gamma;
    (void)m_eff;
  }
}

TEST(Contact, ClampedNormalForceEndsTheContactEarlier) {
  // with F_n >= 0 the force vanishes while the grains still overlap, at
  // tan(ω t) = −2βω / (ω0² − 2β²), β = γ/2; the grains leave with the
  // velocity they have then
  const double m_eff = 0.5 * mass(kD);
  Params p;
  for (double gamma : {500.0, 5000.0, 20000.0}) {
    const double w0sq = p.contact.Y_g_s2 / m_eff, beta = 0.5 * gamma;
    const double w = std::sqrt(w0sq - beta * beta);
    const double t_end = (kPi - std::atan2(2 * beta * w, w0sq - 2 * beta * beta)) / w;
    const double e = -std::exp(-beta * t_end) * (w * std::cos(w * t_end) - beta * std::sin(w * t_end)) / w;
    Collision c = collide(gamma, /*clamp=*/true);
    EXPECT_NEAR(c.e, e, kRestitutionTol * e) << "gamma " << gamma;
    EXPECT_NEAR(c.t_force_s, t_end, kRestitutionTol * t_end) << "gamma " << gamma;
    // and the clamp makes the collision more elastic than the unclamped law
    Collision u = collide(gamma, false);
    EXPECT_GT(c.e, u.e) << "gamma " << gamma;
  }
}

namespace {
// a grain resting on top of one large wall grain (locally a flat wall), with
// gravity tilted by `tilt_deg`: returns how far it moved along the wall, cm
double slide_distance(double tilt_deg, double mu, double time_s) {
  Params p;
  p.contact.mu = mu;
  p.contact.gamma_hz = 500;
  p.contact.gamma_s_hz = 250;
  p.contact.k_s_g_s2 = 1000;
  const double Dw = 40 * kD;
  Scene s;
  s.walls.push_back({0.0, -0.5 * Dw, Dw});
  // resting overlap m g / Y, so that it starts at equilibrium
  const double g = 1000.0, a = tilt_deg * kPi / 180.0;
  const double xi = mass(kD) * g * std::cos(a) / p.contact.Y_g_s2;
  s.grains.push_back({0.0, 0.5 * kD - xi, 0.0, 0.0, kD});
  s.gravity_x = g * std::sin(a);
  s.gravity_y = -g * std::cos(a);
  Simulation sim(p, s);
  sim.run(static_cast<int64_t>(time_s / p.run.dt_s));
  return std::fabs(sim.grains().x[0]);
}
}  // namespace

TEST(Contact, StaticFrictionHoldsBelowTheCoulombAngle) {
  const double mu = 0.5;  // atan(0.5) = 26.57°
  // the spring deflects by m g sin(α)/k_s and holds
  const double held = slide_distance(20.0, mu, 0.1);
  EXPECT_LT(held, 0.02 * kD) << "moved " << held / kD << " d0 below the friction angle";
  // above it the grain slides: x = ½ g (sin α − μ cos α) t²
  const double slid = slide_distance(35.0, mu, 0.05);
  const double a = 35.0 * kPi / 180.0;
  const double expect = 0.5 * 1000.0 * (std::sin(a) - mu * std::cos(a)) * 0.05 * 0.05;
  EXPECT_GT(slid, 0.5 * expect);
  EXPECT_LT(slid, 1.5 * expect);
  // without friction it slides at any tilt
  EXPECT_GT(slide_distance(5.0, 0.0, 0.05), 0.5 * 0.5 * 1000.0 * std::sin(5.0 * kPi / 180.0) * 0.0025);
}

TEST(Contact, EnergyIsConservedWithoutDissipation) {
  Params p;
  // Δt = t_c/80: velocity Verlet leaves an O(Δt²) energy error in every
  // collision (the force has a kink at first touch), which adds up like a
  // random walk; at the paper's t_c/24 it reaches ~1e-3 over 1e5 steps
  p.run.dt_s = 1e-6;
  p.contact.gamma_hz = 0;
  p.contact.gamma_s_hz = 0;
  p.contact.mu = 0;
  // a closed box of wall grains, 20 d0 a side, holding a dense gas
  Scene s;
  const double L = 20 * kD;
  for (int k = 0; k <= 20; ++k) {
    double t = k * kD;
    s.walls.push_back({t, 0.0, kD});
    s.walls.push_back({t, L, kD});
    if (k > 0 && k < 20) {
      s.walls.push_back({0.0, t, kD});
      s.walls.push_back({L, t, kD});
    }
  }
  Rng rng(7);
  for (int i = 0; i < 14; ++i) {
    for (int j = 0; j < 14; ++j) {
      double x = (1.6 + 1.3 * i) * kD, y = (1.6 + 1.3 * j) * kD;
      s.grains.push_back({x, y, rng.uniform(-20, 20), rng.uniform(-20, 20), kD * rng.uniform(0.9, 1.1)});
    }
  }
  Simulation sim(p, s);
  auto energy = [&] { return sim.kinetic_energy_erg() + sim.elastic_energy_erg(); };
  // the drift between the mean energy of the first and of the last 1000
  // steps (the Verlet energy error oscillates during each contact; its mean
  // over many contacts is what must not drift)
  const int steps = 100000, window = 1000;
  double e_start = 0, e_end = 0, worst = 0;
  const double e0 = energy();
  int64_t contacts = 0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    if (k < window) e_start += energy();
    if (k >= steps - window) e_end += energy();
    if (k % 1000 == 0) {
      contacts += sim.contact_count();
      worst = std::max(worst, std::fabs(energy() - e0) / e0);
    }
  }
  EXPECT_LT(worst, 5e-4) << "largest excursion of the total energy";
  EXPECT_GT(contacts, 100) << "the gas must collide";
  const double drift = std::fabs(e_end - e_start) / e_start;
  EXPECT_LT(drift, 1e-4) << "relative energy drift over 1e5 steps";
}

TEST(Contact, FastClassroomModeKeepsRestitutionAndFriction) {
  // softer contacts (s = 0.01): the collision lasts 10 times longer, the
  // restitution is the same
  Params p;
  p.contact.gamma_hz = 5000;
  p.contact.mu = 0;
  const double v0 = 10.0;
  auto collide_with = [&](double s, double& t_contact) {
    Params q = p;
    q.run.stiffness_scale = s;
    q.run.dt_s = 1e-7;
    Scene sc;
    sc.grains.push_back({-0.5 * kD - 0.01, 0.0, v0, 0.0, kD});
    sc.grains.push_back({0.5 * kD + 0.01, 0.0, -v0, 0.0, kD});
    Simulation sim(q, sc);
    int64_t force_steps = 0;
    for (int k = 0; k < 2000000; ++k) {
      sim.step();
      if (sim.grains().ax[0] != 0.0) ++force_steps;
      if (std::fabs(sim.grains().x[1] - sim.grains().x[0]) - kD > 0.005 && sim.grains().vx[0] < 0) break;
    }
    t_contact = static_cast<double>(force_steps) * sim.params().run.dt_s;
    EXPECT_DOUBLE_EQ(sim.params().contact.Y_g_s2, s * p.contact.Y_g_s2);
    return std::fabs(sim.grains().vx[1] - sim.grains().vx[0]) / (2 * v0);
  };
  double t1, t2;
  const double e1 = collide_with(1.0, t1);
  const double e2 = collide_with(0.01, t2);
  EXPECT_NEAR(e2, e1, kRestitutionTol * e1);
  EXPECT_NEAR(t2 / t1, 10.0, 10.0 * kRestitutionTol);
  // and the friction threshold is the same: μ is not scaled
  Params q;
  q.run.stiffness_scale = 0.01;
  EXPECT_DOUBLE_EQ(effective_params(q).contact.mu, q.contact.mu);
  EXPECT_DOUBLE_EQ(effective_params(q).run.dt_s, q.run.dt_s * 10.0);
}

// The batch kernel the engine runs (contact_batch.h) is the law of
// contact_law.h to the bit: random contacts, touching and apart, sticking
// and slipping, on top of each other, with and without spin, for every
// switch of the law (μ = 0, k_s = 0, the clamp), and batch sizes that are
// not multiples of the vector width.
TEST(Contact, BatchKernelIsTheScalarLawBitForBit) {
  Rng rng(99, 1);
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int law = 0; law < 6; ++law) {
    ContactCoeffs c;
    c.Y = 1e6;
    c.gamma = law == 1 ? 0.0 : 500;
    c.gamma_s = law == 2 ? 0.0 : 250;
    c.k_s = law == 3 ? 0.0 : 1000;
    c.mu = law == 4 ? 0.0 : 0.5;
    c.dt = 3.3e-6;
    c.clamp = law != 5;
    c = c.with_inverses();
    for (bool spin : {false, true}) {
      for (size_t n : {size_t{1}, size_t{3}, size_t{17}, kContactBatch}) {
        ContactBatch b;
        double R[kContactBatch], m[kContactBatch];
        double ds[kContactBatch], ds_ref[kContactBatch];
        for (size_t q = 0; q < n; ++q) {
          R[q] = rng.uniform(0.07, 0.13);
          const double r = q % 7 == 0 ? 0.0 : R[q] * rng.uniform(0.9, 1.2);   // some on top of each other
          const double a = rng.uniform(0.0, 6.283185307179586);
          b.dx[q] = r * std::cos(a);
          b.dy[q] = r * std::sin(a);
          b.dvx[q] = rng.uniform(-50.0, 50.0);
          b.dvy[q] = rng.uniform(-50.0, 50.0);
          m[q] = rng.uniform(2e-4, 1e-3);
          b.spin[q] = rng.uniform(-20.0, 20.0);
          // springs from sticking (small) to far beyond the cone (large)
          ds[q] = ds_ref[q] = rng.uniform(-1.0, 1.0) * (q % 2 ? 1e-5 : 20.0);
        }
        double fx[kContactBatch], fy[kContactBatch], ft[kContactBatch];
        contact_forces_batch(b, R, m, n, spin, c, ds, fx, fy, ft);
        int touching = 0, slipping = 0;
        for (size_t q = 0; q < n; ++q) {
          double rfx, rfy, rft;
          const double s0 = ds_ref[q];
          const double xi = contact_force(b.dx[q], b.dy[q], b.dvx[q], b.dvy[q], R[q], m[q],
                                          spin ? b.spin[q] : 0.0, c, ds_ref[q], rfx, rfy, rft);
          touching += xi > 0;
          // a spring beyond the cone slips back by far more than v_t Δt
          slipping += xi > 0 && std::fabs(ds_ref[q] - s0) > 1e-2;
          ASSERT_TRUE(same(ds[q], ds_ref[q]) && same(fx[q], rfx) && same(fy[q], rfy) &&
                      same(ft[q], rft))
              << "law " << law << " spin " << spin << " n " << n << " entry " << q << ": batch ("
              << ds[q] << ", " << fx[q] << ", " << fy[q] << ", " << ft[q] << ") scalar ("
              << ds_ref[q] << ", " << rfx << ", " << rfy << ", " << rft << ")";
        }
        if (n == kContactBatch) {
          EXPECT_GT(touching, 20) << "law " << law;
          EXPECT_LT(touching, static_cast<int>(n)) << "law " << law;
          if (c.k_s > 0 && c.mu > 0) {
            EXPECT_GT(slipping, 5) << "law " << law;
          }
        }
      }
    }
  }
}

TEST(Contact, AGasOfManyBlocksKeepsItsMomentumOnAnyTeam) {
  // Every pair force goes to both grains, F and −F: to both at once within a
  // block of slots, and across blocks through the partner's column sum or,
  // on a team, the list's entries. A force lost, counted twice or left over
  // for the next step moves the total momentum; summed in any order the two
  // halves cancel to rounding. A lattice 104 x 120 grains, wider and taller
  // than a tile of cells, compressed a little, with random velocities; no
  // gravity, no walls, no rotation.
  for (int threads : {1, 2, 3}) {
    Params p;
    p.run.threads = threads;
    p.contact.gamma_hz = 0;
    Simulation sim(p, test::compressed_lattice(120, 104, kD, 23, 4));
    sim.set_adaptive_team(false);   // every step on the team
    const auto momentum = [&](double& px, double& py, double& scale) {
      const Grains& g = sim.grains();
      px = py = scale = 0;
      for (size_t i = 0; i < g.size(); ++i) {
        px += g.m[i] * g.vx[i];
        py += g.m[i] * g.vy[i];
        scale += g.m[i] * (std::fabs(g.vx[i]) + std::fabs(g.vy[i]));
      }
    };
    double px0, py0, s0;
    momentum(px0, py0, s0);
    sim.run(300);
    double px, py, s;
    momentum(px, py, s);
    EXPECT_GT(sim.contact_count(), 5000) << threads;
    EXPECT_GT(s, 0.5 * s0);
    EXPECT_NEAR(px, px0, 1e-12 * s0) << threads << " threads";
    EXPECT_NEAR(py, py0, 1e-12 * s0) << threads << " threads";
  }
}

TEST(Contact, EveryPairApartAfterAStepHoldsNoSpring) {
  // The force phase reads and clears only the springs its entries' held
  // bits mark (pair_scan.h): a contact that ends must still leave its
  // spring at +0, or the pair's next contact would start with the last
  // one's. The compressed gas, with friction, on one thread and on a team:
  // after every few steps every entry apart holds +0, every touching
  // entry's bit is set, and contacts have ended and begun since the check
  // before.
  for (int threads : {1, 2}) {
    Params p;
    p.run.threads = threads;
    Simulation sim(p, test::compressed_lattice(60, 70, kD, 31, 2));
    sim.set_adaptive_team(false);
    std::vector<uint8_t> was;   // by entry, of the same list: touching at the check before
    int64_t builds = -1, ended = 0, begun = 0, springs = 0;
    for (int check = 0; check < 40; ++check) {
      sim.run(7);
      const Grains& g = sim.grains();
      const NeighborList& L = sim.neighbors();
      ASSERT_EQ(L.held.size(), (L.col.size() + 63) / 64);
      std::vector<uint8_t> now(L.col.size());
      for (size_t k = 0; k < L.col.size(); ++k) {
        const uint32_t i = L.owner[k], j = L.col[k];
        const double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
        now[k] = !(dx * dx + dy * dy >= L.R[k] * L.R[k]);
        if (!now[k]) {
          EXPECT_EQ(L.ds[k], 0.0) << threads << " threads, check " << check << ", entry " << k;
          EXPECT_FALSE(std::signbit(L.ds[k])) << "entry " << k;
        } else {
          springs += L.ds[k] != 0.0;
          EXPECT_TRUE((L.held[k / 64] >> (k % 64)) & 1u)
              << "entry " << k << " touches, its bit says +0";
        }
      }
      if (builds == L.builds && was.size() == now.size())
        for (size_t k = 0; k < now.size(); ++k) {
          ended += was[k] && !now[k];
          begun += !was[k] && now[k];
        }
      builds = L.builds;
      was = std::move(now);
    }
    EXPECT_GT(ended, 100) << threads << " threads";
    EXPECT_GT(begun, 100) << threads << " threads";
    EXPECT_GT(springs, 1000) << threads << " threads";
  }
}
