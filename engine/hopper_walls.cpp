#include "engine/hopper_walls.h"

#include <algorithm>
#include <cmath>

#include "engine/rng.h"

namespace hopper {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

HopperWalls::HopperWalls(const Params& p)
    : width_cm_(container_width_cm(p)),
      height_cm_(container_height_cm(p)),
      wall_d_cm_(p.hopper.wall_d0 * p.d0_cm()) {
  // enough pattern entries for the longest chain any live θ can make: the
  // arc from the outlet to the top is at most H/cos(5°) + W, grains at least
  // d_w·(1−0.8) apart
  double longest = height_cm_ / std::cos(5.0 * kPi / 180.0) + width_cm_;
  size_t n = static_cast<size_t>(longest / (0.2 * wall_d_cm_)) + 16;
  for (int c = 0; c < 2; ++c) {
    Rng rng(static_cast<uint64_t>(p.particles.seed), 1000 + c);
    small_[c].resize(n);
    for (auto& s : small_[c]) s = rng.coin() ? 1 : 0;
  }
}

WallShape HopperWalls::shape_from(const Params& p) const {
  WallShape s;
  s.theta_deg = p.hopper.theta_deg;
  s.outlet_cm = p.hopper.outlet_d0 * p.d0_cm();
  s.roughness = p.hopper.roughness;
  s.gate = p.hopper.gate_closed ? 1.0 : 0.0;
  return s;
}

double HopperWalls::grain_d(int chain, size_t k, double roughness) const {
  const auto& pat = small_[chain];
  bool small = k < pat.size() ? pat[k] != 0 : false;
  return small ? wall_d_cm_ * (1.0 - roughness) : wall_d_cm_;
}

double HopperWalls::outlet_edge_x(const WallShape& s) const {
  // the innermost grains are the first of each chain; the gap between their
  // surfaces is D (take the larger of the two first grains, so that the free
  // gap is never below D)
  double d_first = std::max(grain_d(0, 0, s.roughness), grain_d(1, 0, s.roughness));
  return 0.5 * s.outlet_cm + 0.5 * d_first;
}

double HopperWalls::wall_x(const WallShape& s, double y) const {
  double x0 = outlet_edge_x(s);
  if (y <= 0) return x0;
  double half = 0.5 * s.theta_deg * kPi / 180.0;
  double xw = 0.5 * width_cm_;
  if (s.theta_deg >= 180.0) return xw;
  double x = x0 + y * std::tan(half);
  return std::min(x, xw);
}

double HopperWalls::area_below(const WallShape& s, double y) const {
  if (y <= 0) return 0;
  // integrate 2·wall_x(y) dy; wall_x is piecewise linear, so a fine midpoint
  // sum is exact enough for sizing
  const int n = 2000;
  double a = 0, h = y / n;
  for (int i = 0; i < n; ++i) a += 2.0 * wall_x(s, (i + 0.5) * h) * h;
  return a;
}

void HopperWalls::lay_chain(int chain, const WallShape& s, WallGrains& out) const {
  const double sign = chain == kLeft ? -1.0 : 1.0;
  const double x0 = outlet_edge_x(s);
  const double xw = 0.5 * width_cm_;
  const double half = 0.5 * std::clamp(s.theta_deg, 10.0, 180.0) * kPi / 180.0;
  const double ux = std::sin(half), uy = std::cos(half);
  // the wedge segment ends at the container width or at the top
  double L1;
  if (xw <= x0) {
    L1 = 0;
  } else {
    L1 = (xw - x0) / ux;
    if (uy > 1e-12) L1 = std::min(L1, height_cm_ / uy);
  }
  const double xc = x0 + L1 * ux, yc = L1 * uy;
  const double L2 = std::max(0.0, height_cm_ - yc);  // vertical part
  const double total = L1 + L2;

  double s_k = 0, d_prev = 0;
  for (size_t k = 0;; ++k) {
    double d = grain_d(chain, k, s.roughness);
    if (k > 0) s_k += 0.5 * (d_prev + d);
    if (s_k > total + 1e-12) break;
    double x, y;
    if (s_k <= L1) {
      x = x0 + s_k * ux;
      y = s_k * uy;
    } else {
      x = xc;
      y = yc + (s_k - L1);
    }
    out.x.push_back(sign * x);
    out.y.push_back(y);
    out.d.push_back(d);
    out.id.push_back((static_cast<uint32_t>(chain) << 24) | static_cast<uint32_t>(k));
    d_prev = d;
  }
}

void HopperWalls::layout(const WallShape& s, WallGrains& out) const {
  out.clear();
  lay_chain(kLeft, s, out);
  lay_chain(kRight, s, out);
  // the lid: overlapping wall grains (no gap a grain could pass) from wall
  // to wall at y = H, the same whatever the shape below
  {
    const double dl = wall_d_cm_;
    const int n = static_cast<int>(std::ceil(width_cm_ / (0.8 * dl)));
    for (int k = 0; k <= n; ++k) {
      out.x.push_back(-0.5 * width_cm_ + width_cm_ * k / n);
      out.y.push_back(height_cm_);
      out.d.push_back(dl);
      out.id.push_back((kLid << 24) | static_cast<uint32_t>(k));
    }
  }
  if (s.gate > 0) {
    // a sliding gate: full-size wall grains, overlapping so that no gap
    // opens, whose closed places span the outlet on y = 0; while it closes
    // (s.gate from 0 to 1) each half slides in from beneath its wall, from
    // outside the hopper, so that it pushes the grains in its way gradually
    const double x0 = outlet_edge_x(s);
    const double dg = wall_d_cm_;
    const double span = 2.0 * x0;
    const int n = std::max(1, static_cast<int>(std::ceil(span / (0.8 * dg))) - 1);
    const double start = x0 + dg;
    for (int k = 1; k <= n; ++k) {
      const double closed = -x0 + span * k / (n + 1);
      const double from = closed <= 0 ? -start : start;
      out.x.push_back(from + s.gate * (closed - from));
      out.y.push_back(0.0);
      out.d.push_back(dg);
      out.id.push_back((kGate << 24) | static_cast<uint32_t>(k));
    }
  }
}

}  // namespace hopper
