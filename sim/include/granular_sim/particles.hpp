#pragma once
// Structure-of-arrays particle state. Slot i holds the particle with identity id[i]; the engine
// renumbers the slots now and then (System::sort_particles) so that neighbours in space stay
// neighbours in memory, and every output is written in id order.
#include <array>
#include <cstdint>
#include <vector>

namespace granular {

// Species of a particle (/particles/all/species of trajectory.h5): flowing, or part of the bottom
// or top wall of the concave flow.
inline constexpr std::int64_t species_flowing = 0;
inline constexpr std::int64_t species_bottom_wall = 1;
inline constexpr std::int64_t species_top_wall = 2;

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
  // species_flowing, or species_bottom_wall / species_top_wall: moved rigidly at a prescribed
  // velocity, which the integrator keeps because their inverse mass and inertia are zero.
  std::vector<std::int64_t> species;
  std::vector<std::uint32_t> walls;  // indices of wall particles, for the loops that need only them
  std::vector<std::uint32_t> id;     // identity of the particle in each slot (a permutation of 0..n-1)

  void resize(std::size_t count);
  void set_radius(std::size_t i, double radius);
  // Makes particle i part of a rigid wall moving at velocity (vx, 0, 0) without rotation.
  void make_wall(std::size_t i, std::int64_t wall_species, double vx);
  // Renumbers the slots: new slot k takes what was in slot order[k].
  void permute(const std::vector<std::uint32_t>& order);
  // values (count per particle) from slot order to id order.
  template <class T>
  void to_id_order(const std::vector<T>& values, int count, std::vector<T>& out) const {
    out.resize(values.size());
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < count; ++c) out[count * id[i] + c] = values[count * i + c];
  }
};

// Slot order that numbers the particles bin by bin (bins of edge about `bin`, z slowest, then y,
// x), ties by slot: order[k] is the slot that goes to position k.
std::vector<std::uint32_t> spatial_order(const Particles& p, const std::array<double, 3>& L, double bin = 1.5);

}  // namespace granular
