#pragma once
// The physics of the concave flow (Artoni et al., second configuration), composed by run.cpp on
// top of the engine: the walls (particles of the bottom and top wall_thickness moved rigidly at
// -V and +V), the body force m g sign(z - z0) e_z on the flowing particles with its potential,
// and the contact stress per layer from the touching pairs the force loop records. Homogeneous
// shear uses none of it; the force loop itself does not branch on the scene.
#include <cstddef>
#include <cstdint>

#include "granular_sim/particles.hpp"
#include "granular_sim/scene.hpp"
#include "granular_sim/system.hpp"

namespace granular {

// Body force m g sign(z - z0) e_z on every flowing particle (walls do not respond: zero inverse
// mass), and its potential -m g |z - z0|: the one place of both.
struct BodyForce {
  double g = 0.0;
  double z0 = 0.0;
  // Adds the force to p.f (called by the engine after the pair forces of every step).
  void apply(Particles& p) const;
  // energy minus the sum over the flowing particles of m g |z - z0|, subtracted in index order.
  double add_potential(double energy, const Particles& p) const;
  // Makes the engine apply it on every step (System::external_force).
  void install(System& s) const;
};

// The concave scene's body force: g of the scene, z0 the mid-plane.
BodyForce body_force_of(const Scene& scene);

// The species of a particle at height z when the walls are assigned: bottom wall below
// wall_thickness, top wall from Lz - wall_thickness, flowing between.
std::int64_t species_at_height(double z, const Scene& scene);

// Layers of thickness flow.layer_thickness across the cell height of a concave scene; 0 for
// homogeneous shear.
std::size_t layer_count(const Scene& scene);

// Concave flow boundaries: particles in the bottom / top wall_thickness become rigid walls at
// -V / +V (when assign_walls; a resumed run has its species already), z is no longer periodic,
// and the body force and the layer stresses are installed in the engine. The layer stress is
// sampled five times per contact time t_c from the pairs the force loop records; a pair whose
// branch vector crosses layers is shared by the length inside each.
void switch_to_concave(System& s, const Scene& scene, bool assign_walls);

// Solid fraction of the flowing particles within 1 d of the height z0 (the two-block detection).
double central_solid_fraction(const System& s, double z0);

}  // namespace granular
