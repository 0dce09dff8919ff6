#include "granular_sim/particles.hpp"

#include "granular_sim/units.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

namespace granular {

void Particles::resize(std::size_t count) {
  n = count;
  for (auto* a : {&x, &v, &w, &f, &torque}) a->assign(3 * n, 0.0);
  image.assign(3 * n, 0);
  species.assign(n, species_flowing);
  walls.clear();
  id.resize(n);
  std::iota(id.begin(), id.end(), 0U);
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

namespace {
template <class T>
void permute_array(std::vector<T>& a, const std::vector<std::uint32_t>& order, std::size_t count) {
  std::vector<T> old = a;
  for (std::size_t k = 0; k < order.size(); ++k)
    for (std::size_t c = 0; c < count; ++c) a[count * k + c] = old[count * order[k] + c];
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  for (auto* a : {&x, &v, &w, &f, &torque}) permute_array(*a, order, 3);
  permute_array(image, order, 3);
  permute_array(species, order, 1);
  permute_array(nonaffine_dx, order, 1);
  for (auto* a : {&radius, &mass, &inertia, &inv_mass, &inv_inertia}) permute_array(*a, order, 1);
  permute_array(id, order, 1);
  walls.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (inv_mass[i] == 0.0) walls.push_back(static_cast<std::uint32_t>(i));
}

std::vector<std::uint32_t> spatial_order(const Particles& p, const std::array<double, 3>& L, double bin) {
  std::array<long, 3> nb{};
  for (int d = 0; d < 3; ++d) nb[d] = std::max(1L, static_cast<long>(L[d] / bin));
  std::vector<std::pair<long, std::uint32_t>> key(p.n);
  for (std::size_t i = 0; i < p.n; ++i) {
    std::array<long, 3> b{};
    for (int d = 0; d < 3; ++d)
      b[d] = std::clamp(static_cast<long>(p.x[3 * i + d] / L[d] * static_cast<double>(nb[d])), 0L, nb[d] - 1);
    key[i] = {(b[2] * nb[1] + b[1]) * nb[0] + b[0], static_cast<std::uint32_t>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<std::uint32_t> order(p.n);
  for (std::size_t k = 0; k < p.n; ++k) order[k] = key[k].second;
  return order;
}

}  // namespace granular
