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
  // 0 flowing; 1, 2 bottom and top wall: moved rigidly at a prescribed velocity, which the
  // integrator keeps because their inverse mass and inertia are zero.
  std::vector<std::int64_t> species;
  std::vector<std::uint32_t> walls;  // indices with species != 0, for the loops that need only them

  void resize(std::size_t count);
  void set_radius(std::size_t i, double radius);
  // Makes particle i part of a rigid wall moving at velocity (vx, 0, 0) without rotation.
  void make_wall(std::size_t i, std::int64_t wall_species, double vx);
};

}  // namespace granular
