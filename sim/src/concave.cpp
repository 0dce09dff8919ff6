#include "granular_sim/concave.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace granular {

void BodyForce::apply(Particles& p) const {
  for (std::size_t i = 0; i < p.n; ++i)
    if (p.species[i] == species_flowing) p.f[3 * i + 2] += p.mass[i] * g * (p.x[3 * i + 2] > z0 ? 1.0 : -1.0);
}

double BodyForce::add_potential(double energy, const Particles& p) const {
  for (std::size_t i = 0; i < p.n; ++i)
    if (p.species[i] == species_flowing) energy -= p.mass[i] * g * std::abs(p.x[3 * i + 2] - z0);
  return energy;
}

void BodyForce::install(System& s) const {
  const BodyForce force = *this;
  s.external_force = [force](Particles& p) { force.apply(p); };
}

namespace {

// Steps between samples of the layer contact stress: five per contact time t_c.
std::int64_t layer_stress_every(const Scene& scene) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(0.2 / scene.dt_over_tc)));
}

// Adds the contact stress of the pairs recorded on this step to s.stress.layer_contact, layer by
// layer (`layers` layers of thickness h in z).
void accumulate_layer_stress(System& s, double h, std::size_t layers) {
  StressSums& stress = s.stress;
  if (stress.layer_contact.size() != 9 * layers) stress.layer_contact.assign(9 * layers, 0.0);
  const double inv_v = 1.0 / (s.cell.L[0] * s.cell.L[1] * h);
  ++stress.layer_steps;
  const auto layer_of = [&](double z) {
    return static_cast<std::size_t>(std::clamp(std::floor(z / h), 0.0, static_cast<double>(layers - 1)));
  };
  s.for_each_recorded_pair([&](const System::RecordedPair& c) {
    const double* b = c.b;  // x_i - x_j
    const double z_i = s.p.x[3 * c.i + 2], z_j = z_i - b[2];
    const double lo = std::min(z_i, z_j), hi = std::max(z_i, z_j);
    const std::size_t l_lo = layer_of(lo), l_hi = layer_of(hi);
    for (std::size_t l = l_lo; l <= l_hi; ++l) {
      // Share of the branch vector inside layer l (all of it when the branch lies in one layer).
      const double share = l_lo == l_hi ? 1.0
                                        : (std::min(hi, (static_cast<double>(l) + 1.0) * h) -
                                           std::max(lo, static_cast<double>(l) * h)) / (hi - lo);
      double* out = &stress.layer_contact[9 * l];
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < 3; ++k) out[3 * a + k] += share * b[a] * c.f[k] * inv_v;
    }
  });
}

}  // namespace

BodyForce body_force_of(const Scene& scene) { return {scene.g, 0.5 * scene.cell_size[2]}; }

std::int64_t species_at_height(double z, const Scene& scene) {
  const double Lz = scene.cell_size[2];
  return z < scene.wall_thickness ? species_bottom_wall
                                  : (z >= Lz - scene.wall_thickness ? species_top_wall : species_flowing);
}

void switch_to_concave(System& s, const Scene& scene, bool assign_walls) {
  const double V = scene.wall_velocity();
  for (std::size_t i = 0; i < s.p.n; ++i) {
    std::int64_t species = s.p.species[i];
    if (assign_walls) species = species_at_height(s.p.x[3 * i + 2], scene);
    if (species == species_bottom_wall) s.p.make_wall(i, species_bottom_wall, -V);
    if (species == species_top_wall) s.p.make_wall(i, species_top_wall, V);
    if (assign_walls)  // positions are counted from the switch on
      for (int d = 0; d < 3; ++d) s.p.image[3 * i + d] = 0;
  }
  s.cell.shear_rate = 0.0;
  s.cell.offset = 0.0;
  s.cell.periodic_z = false;
  const BodyForce body_force = body_force_of(scene);
  if (body_force.g != 0.0)
    body_force.install(s);
  else
    s.external_force = nullptr;
  const double h = scene.layer_thickness;
  const std::size_t layers = layer_count(scene);
  s.record_pairs_every = layer_stress_every(scene);
  s.pair_observer = [h, layers](System& system) { accumulate_layer_stress(system, h, layers); };
}

std::size_t layer_count(const Scene& scene) {
  return scene.flow == Flow::concave
             ? static_cast<std::size_t>(std::llround(scene.cell_size[2] / scene.layer_thickness))
             : 0;
}

double central_solid_fraction(const System& s, double z0) {
  double volume = 0.0;
  for (std::size_t i = 0; i < s.p.n; ++i)
    if (s.p.species[i] == species_flowing && std::abs(s.p.x[3 * i + 2] - z0) < 1.0) volume += 4.0 / 3.0 * std::numbers::pi * std::pow(s.p.radius[i], 3);
  return volume / (2.0 * s.cell.L[0] * s.cell.L[1]);
}

}  // namespace granular
