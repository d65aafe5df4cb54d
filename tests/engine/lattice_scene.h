// A lattice of grains, `rows` x `cols`, a little compressed (rows 0.82 d
// apart, grains 0.93 d apart in a row), of diameters 0.9–1 d, with random
// velocities of up to 10 cm/s each way: a gas over many blocks of slots
// and tiles of cells, for the tests that run it on a team.
#pragma once

#include <cstdint>

#include "engine/rng.h"
#include "engine/simulation.h"

namespace hopper::test {

inline Scene compressed_lattice(int rows, int cols, double d_cm, uint64_t seed, uint64_t stream) {
  Scene scene;
  Rng rng(seed, stream);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      Scene::Grain g;
      g.d = d_cm * rng.uniform(0.9, 1.0);
      g.x = (c + 0.5 * (r % 2)) * 0.93 * d_cm;
      g.y = r * 0.82 * d_cm;
      g.vx = rng.uniform(-10.0, 10.0);
      g.vy = rng.uniform(-10.0, 10.0);
      scene.grains.push_back(g);
    }
  return scene;
}

}  // namespace hopper::test
