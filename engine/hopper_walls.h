// HopperWalls: the container as lines of fixed wall grains.
//
// Each wall is a chain of touching wall grains whose centres lie on a
// polyline: from the outlet edge up the wedge at θ/2 from the vertical until
// the container is W wide, then straight up to the height H. Grain k of a
// chain sits at arc length s_k = s_{k-1} + (d_{k-1} + d_k)/2 from the outlet,
// so that when θ, D or r change, every grain moves continuously and grains
// appear or vanish only at the top of the walls, far from the material. The
// large/small pattern of the rough wall is drawn once per chain index from
// the seed and kept through every change. The optional gate is a row of wall
// grains across the outlet, slid in when it closes. The container is closed
// at the top by a lid: a fixed row of wall grains across the whole width at
// the height H, so that no grain bouncing up (elastic grains in a
// recirculating hopper can) ever leaves it.
//
// Coordinates: the outlet's centre is the origin, y up, cm.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/params.h"

namespace hopper {

// the part of the geometry that can change while the simulation runs
struct WallShape {
  double theta_deg = 30;   // full opening angle
  double outlet_cm = 0.8;  // free gap D
  double roughness = 0.5;  // r
  double gate = 0;         // 0 = open, 1 = closed (fraction of full gate grain size)
};

// wall grains, chain by chain (left, right, gate, lid)
struct WallGrains {
  std::vector<double> x, y, d;   // cm
  std::vector<uint32_t> id;      // chain << 24 | index along the chain
  size_t size() const { return x.size(); }
  void clear() { x.clear(); y.clear(); d.clear(); id.clear(); }
};

class HopperWalls {
 public:
  HopperWalls() = default;
  explicit HopperWalls(const Params& p);

  WallShape shape_from(const Params& p) const;

  // lays out every wall grain for `shape`
  void layout(const WallShape& shape, WallGrains& out) const;

  // centre-line x of the right wall at height y (the left is its mirror);
  // below the outlet it is the outlet edge
  double wall_x(const WallShape& shape, double y_cm) const;
  // x of the first (innermost) right-wall grain's centre
  double outlet_edge_x(const WallShape& shape) const;
  // area inside the walls' centre lines between the outlet and height y, cm²
  double area_below(const WallShape& shape, double y_cm) const;

  double width_cm() const { return width_cm_; }
  double height_cm() const { return height_cm_; }
  double wall_d_cm() const { return wall_d_cm_; }

  static constexpr uint32_t kLeft = 0, kRight = 1, kGate = 2, kLid = 3;

 private:
  friend struct CheckpointAccess;  // engine/checkpoint.cpp saves and restores the fields
  double grain_d(int chain, size_t k, double roughness) const;
  void lay_chain(int chain, const WallShape& s, WallGrains& out) const;

  double width_cm_ = 0, height_cm_ = 0, wall_d_cm_ = 0;
  std::vector<uint8_t> small_[2];  // per chain index: 1 = a small grain
};

}  // namespace hopper
