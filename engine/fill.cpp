#include "engine/fill.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/rng.h"

namespace hopper {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDensePacking = 0.82;
}  // namespace

void resize_grains(Grains& g, size_t n) {
  for (auto* v : {&g.x, &g.y, &g.vx, &g.vy, &g.ax, &g.ay, &g.omega, &g.alpha, &g.d, &g.m,
                  &g.inv_m, &g.inv_I, &g.x_ref, &g.y_ref})
    v->assign(n, 0.0);
  g.layer.assign(n, 0.0f);
  g.id.resize(n);
  for (size_t i = 0; i < n; ++i) g.id[i] = static_cast<uint32_t>(i);
}

std::vector<double> draw_diameters(const Params& p) {
  const double d0 = p.d0_cm();
  const double w = p.particles.polydispersity;
  std::vector<double> d(static_cast<size_t>(p.particles.count), d0);
  if (w > 0) {
    Rng rng(static_cast<uint64_t>(p.particles.seed), 1);
    for (double& di : d) {
      double z;
      do {
        z = rng.normal();
      } while (std::fabs(z) > 3.0 || 1.0 + w * z < 0.5);
      di = d0 * (1.0 + w * z);
    }
  }
  return d;
}

void set_mass_properties(const Params& p, Grains& g) {
  const double rho = p.particles.density_g_cm3;
  for (size_t i = 0; i < g.size(); ++i) {
    double d = g.d[i];
    g.m[i] = rho * kPi / 6.0 * d * d * d;
    g.inv_m[i] = 1.0 / g.m[i];
    double I = 0.4 * g.m[i] * 0.25 * d * d;
    g.inv_I[i] = 1.0 / I;
  }
}

double fill_height_cm(const Params& p, const HopperWalls& walls, const WallShape& shape) {
  const double d0 = p.d0_cm();
  const double w = p.particles.polydispersity;
  const double dense = static_cast<double>(p.particles.count) * kPi / 4.0 * d0 * d0 *
                       (1.0 + w * w) / kDensePacking;
  const double need = p.particles.fill_factor * dense;
  double lo = 0, hi = walls.height_cm();
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (walls.area_below(shape, mid) < need ? lo : hi) = mid;
  }
  return hi;
}

void random_fill(const Params& p, const HopperWalls& walls, const WallShape& shape,
                 const WallGrains& wg, Grains& g) {
  std::vector<double> diam = draw_diameters(p);
  const size_t n = diam.size();
  resize_grains(g, n);
  double d_max = 0;
  for (double d : diam) d_max = std::max(d_max, d);
  double dw_max = 0;
  for (double d : wg.d) dw_max = std::max(dw_max, d);

  const double H = walls.height_cm();
  // below the lid's grains at H
  const double h_fill =
      std::min(fill_height_cm(p, walls, shape), H - 0.5 * walls.wall_d_cm() - 0.5 * d_max);
  const double W = walls.width_cm();

  // occupancy grid: a cell holds the grains and wall grains whose centres lie
  // in it; checking the 5x5 block around a cell covers every possible overlap
  const double cell = 0.5 * std::max(d_max, dw_max);
  const double x_min = -0.5 * W - 2 * dw_max, y_min = -2 * dw_max;
  const int nx = static_cast<int>(std::ceil((W + 4 * dw_max) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((H + 4 * dw_max) / cell)) + 1;
  std::vector<std::vector<uint32_t>> cells(static_cast<size_t>(nx) * ny);
  auto cell_xy = [&](double x, double y, int& cx, int& cy) {
    cx = std::clamp(static_cast<int>((x - x_min) / cell), 0, nx - 1);
    cy = std::clamp(static_cast<int>((y - y_min) / cell), 0, ny - 1);
  };
  // wall grains are stored with the high bit set
  constexpr uint32_t kWallBit = 0x80000000u;
  for (size_t k = 0; k < wg.size(); ++k) {
    int cx, cy;
    cell_xy(wg.x[k], wg.y[k], cx, cy);
    cells[static_cast<size_t>(cy) * nx + cx].push_back(static_cast<uint32_t>(k) | kWallBit);
  }

  Rng rng(static_cast<uint64_t>(p.particles.seed), 2);
  const int reach = static_cast<int>(std::ceil(std::max(d_max, 0.5 * (d_max + dw_max)) / cell));
  for (size_t i = 0; i < n; ++i) {
    const double r = 0.5 * diam[i];
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      double y = rng.uniform(r, h_fill);
      double half = walls.wall_x(shape, y);
      double x = rng.uniform(-half, half);
      int cx, cy;
      cell_xy(x, y, cx, cy);
      bool ok = true;
      for (int yy = std::max(0, cy - reach); ok && yy <= std::min(ny - 1, cy + reach); ++yy) {
        for (int xx = std::max(0, cx - reach); ok && xx <= std::min(nx - 1, cx + reach); ++xx) {
          for (uint32_t q : cells[static_cast<size_t>(yy) * nx + xx]) {
            double ox, oy, od;
            if (q & kWallBit) {
              uint32_t k = q & ~kWallBit;
              ox = wg.x[k];
              oy = wg.y[k];
              od = wg.d[k];
            } else {
              ox = g.x[q];
              oy = g.y[q];
              od = g.d[q];
            }
            double dx = x - ox, dy = y - oy, c = r + 0.5 * od;
            if (dx * dx + dy * dy < c * c) {
              ok = false;
              break;
            }
          }
        }
      }
      // and inside the walls' centre lines with room for the wall grains
      if (ok && std::fabs(x) > walls.wall_x(shape, y) - 0.5 * dw_max - r) ok = false;
      if (!ok) continue;
      g.x[i] = x;
      g.y[i] = y;
      g.d[i] = diam[i];
      g.layer[i] = static_cast<float>(y);
      cells[static_cast<size_t>(cy) * nx + cx].push_back(static_cast<uint32_t>(i));
      placed = true;
    }
    if (!placed) {
      std::ostringstream m;
      m << "particles.count = " << p.particles.count << ": could not place grain " << i
        << " without overlap below the fill height " << h_fill / p.d0_cm()
        << " d0; raise particles.fill_factor or hopper.height_d0";
      throw ParamError(m.str());
    }
  }
  set_mass_properties(p, g);
}

}  // namespace hopper
