#include "granular/particles.hpp"

#include "granular/units.hpp"

namespace granular {

void Particles::resize(std::size_t count) {
  n = count;
  for (auto* a : {&x, &v, &w, &f, &torque}) a->assign(3 * n, 0.0);
  image.assign(3 * n, 0);
  species.assign(n, 0);
  walls.clear();
  nonaffine_dx.assign(n, 0.0);
  for (auto* a : {&radius, &mass, &inertia, &inv_mass, &inv_inertia}) a->assign(n, 0.0);
}

void Particles::set_radius(std::size_t i, double r) {
  radius[i] = r;
  mass[i] = sphere_mass(2.0 * r);
  inertia[i] = 0.4 * mass[i] * r * r;
  inv_mass[i] = 1.0 / mass[i];
  inv_inertia[i] = 1.0 / inertia[i];
}

void Particles::make_wall(std::size_t i, std::int64_t wall_species, double vx) {
  if (inv_mass[i] != 0.0) walls.push_back(static_cast<std::uint32_t>(i));  // not yet a wall
  species[i] = wall_species;
  inv_mass[i] = 0.0;
  inv_inertia[i] = 0.0;
  v[3 * i] = vx;
  v[3 * i + 1] = v[3 * i + 2] = 0.0;
  w[3 * i] = w[3 * i + 1] = w[3 * i + 2] = 0.0;
}

}  // namespace granular
