#pragma once
// Structure-of-arrays particle state. Index i is the particle id; the order never changes, so
// trajectories and contact histories can be keyed by index.
#include <cstdint>
#include <vector>

namespace granular {

struct Particles {
  std::size_t n = 0;
  // 3n arrays, x0 y0 z0 x1 ...
  std::vector<double> x;       // position: x wrapped (Lees-Edwards frame), y z wrapped
  std::vector<double> v;       // lab-frame velocity
  std::vector<double> w;       // angular velocity
  std::vector<double> f;       // force
  std::vector<double> torque;
  std::vector<std::int64_t> image;  // 3n image counters (the x entry is unused)
  std::vector<double> nonaffine_dx;  // integral of v_x - u(z)
  std::vector<double> radius, mass, inertia, inv_mass, inv_inertia;

  void resize(std::size_t count);
  void set_radius(std::size_t i, double radius);
};

}  // namespace granular
