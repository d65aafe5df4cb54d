#include "engine/params.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/memory_estimate.h"
#include "engine/param_table.h"

namespace hopper {

namespace {
constexpr double kPi = 3.14159265358979323846;
// packing fraction of a dense random packing of disks, for sizing only
constexpr double kDensePacking = 0.82;

// area of the dense packing of the N grains, in d0²
double dense_area_d0(const Params& p) {
  double w = p.particles.polydispersity;
  return static_cast<double>(p.particles.count) * kPi / 4.0 * (1.0 + w * w) / kDensePacking;
}

// centre-line half width of the right wall at height y (in d0) for angle θ
double half_width_d0(const Params& p, double theta_deg, double width_d0, double y) {
  double x0 = 0.5 * p.hopper.outlet_d0 + 0.5 * p.hopper.wall_d0;
  if (theta_deg >= 180) return 0.5 * width_d0;
  return std::min(x0 + y * std::tan(0.5 * theta_deg * kPi / 180.0), 0.5 * width_d0);
}
}  // namespace

const char* to_string(Outflow o) {
  return o == Outflow::Discharge ? "discharge" : "recirculate";
}

Params effective_params(const Params& p) {
  Params e = p;
  const double s = p.run.stiffness_scale;
  if (s == 1.0) return e;
  const double r = std::sqrt(s);
  e.contact.Y_g_s2 = s * p.contact.Y_g_s2;
  e.contact.k_s_g_s2 = s * p.contact.k_s_g_s2;
  e.contact.gamma_hz = r * p.contact.gamma_hz;
  e.contact.gamma_s_hz = r * p.contact.gamma_s_hz;
  e.run.dt_s = p.run.dt_s / r;
  return e;
}

double container_width_cm(const Params& p) {
  double w = p.hopper.width_d0;
  if (w <= 0) {
    // wide enough that the dense pile is about as high as wide, and never
    // narrower than the outlet and its wall grains with room beside
    w = std::max(std::ceil(std::sqrt(dense_area_d0(p))),
                 std::ceil(p.hopper.outlet_d0 + 2 * p.hopper.wall_d0 + 6));
  }
  return w * p.d0_cm();
}

double container_height_cm(const Params& p) {
  double h = p.hopper.height_d0;
  if (h <= 0) {
    double W = container_width_cm(p) / p.d0_cm();
    // the height whose area holds the initial loose fill, with room to spare
    double need = p.particles.fill_factor * dense_area_d0(p);
    double y = 0, area = 0, dy = 0.05;
    while (area < need) {
      const double half = half_width_d0(p, p.hopper.theta_deg, W, y + 0.5 * dy);
      if (half >= 0.5 * W && need - area > 1e6 * W * dy) {
        // above the wedge the container is a rectangle: a million steps and
        // more of the same area (a narrow container for many grains) are
        // taken at once
        y += (need - area) / W;
        break;
      }
      area += 2.0 * half * dy;
      y += dy;
    }
    // and tall enough that narrowing θ live to 10° keeps the wedge inside
    double x0 = 0.5 * p.hopper.outlet_d0 + 0.5 * p.hopper.wall_d0;
    double wedge10 = std::max(0.0, 0.5 * W - x0) / std::tan(5.0 * kPi / 180.0);
    h = std::ceil(std::max(1.15 * y + 2.0, wedge10 + 2.0));
  }
  return h * p.d0_cm();
}

void validate(const Params& p) {
  // every field against its range in the table
  for (const FieldSpec& f : param_table()) {
    if (f.kind != FieldKind::Real && f.kind != FieldKind::Integer) continue;
    double v = field_value(p, f);
    if (!std::isfinite(v) || v < f.min || v > f.max) {
      std::ostringstream m;
      m << f.key << " = " << field_to_string(p, f) << ": out of range; allowed: "
        << range_text(f);
      throw ParamError(m.str());
    }
  }
  // and the fields against each other
  const double d0 = p.d0_cm();
  const double W = container_width_cm(p) / d0;
  const double H = container_height_cm(p) / d0;
  if (p.hopper.outlet_d0 + 2 * p.hopper.wall_d0 > W) {
    std::ostringstream m;
    m << "hopper.outlet_d0 = " << p.hopper.outlet_d0 << " d0: the outlet and its wall grains ("
      << p.hopper.outlet_d0 + 2 * p.hopper.wall_d0 << " d0) do not fit the container width "
      << "hopper.width_d0 = " << W << " d0; allowed: outlet_d0 <= width_d0 - 2 wall_d0";
    throw ParamError(m.str());
  }
  if (p.hopper.width_d0 > 0 || p.hopper.height_d0 > 0) {
    // a given size must hold the initial fill
    Params q = p;
    q.hopper.height_d0 = 0;
    q.hopper.width_d0 = W;
    double need = container_height_cm(q) / d0;
    // the auto height also reserves room for θ = 10°; a user-given height
    // need only hold the fill at the given θ
    double fill_need = 0, area = 0, dy = 0.05;
    double target = p.particles.fill_factor * dense_area_d0(p);
    while (area < target && fill_need < 1e7) {
      area += 2.0 * half_width_d0(p, p.hopper.theta_deg, W, fill_need + 0.5 * dy) * dy;
      fill_need += dy;
    }
    (void)need;
    if (H < fill_need) {
      std::ostringstream m;
      m << "hopper.height_d0 = " << H << " d0: too low to hold the initial fill of "
        << p.particles.count << " grains at particles.fill_factor = " << p.particles.fill_factor
        << "; allowed: height_d0 >= " << std::ceil(fill_need) << " d0 (or 0 = sized from N)";
      throw ParamError(m.str());
    }
  }
  if (p.run.remove_below_d0 * d0 < 0) throw ParamError("run.remove_below_d0 must be >= 0");
  // the neighbour grid and the density boxes within their documented limits
  check_size_limits(p);
}

}  // namespace hopper
