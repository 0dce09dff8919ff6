#pragma once
// The physics of the concave flow (Artoni et al., second configuration), composed by run.cpp on
// top of the engine: the walls (particles of the bottom and top wall_thickness moved rigidly at
// -V and +V), the body force m g sign(z - z0) e_z on the flowing particles with its potential,
// and the contact stress per layer from the touching pairs the force loop records. Homogeneous
// shear uses none of it; the force loop itself does not branch on the scene.
#include <cstdint>

#include "granular/particles.hpp"
#include "granular/scene.hpp"
#include "granular/system.hpp"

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
};

// The concave scene's body force: g of the scene, z0 the mid-plane.
BodyForce body_force_of(const Scene& scene);

// Steps between samples of the layer contact stress: five per contact time t_c.
std::int64_t layer_stress_every(const Scene& scene);

// Adds the contact stress of the pairs the force loop recorded on this step to
// s.stress.layer_contact, layer by layer (layers of thickness h in z; a pair whose branch vector
// crosses layers is shared by the length inside each).
void accumulate_layer_stress(System& s, double h);

// Concave flow boundaries: particles in the bottom / top wall_thickness become rigid walls at
// -V / +V (when assign_walls; a resumed run has its species already), z is no longer periodic,
// and the body force and the layer stresses are installed in the engine.
void switch_to_concave(System& s, const Scene& scene, bool assign_walls);

// Solid fraction of the flowing particles within 1 d of the height z0 (the two-block detection).
double central_solid_fraction(const System& s, double z0);

}  // namespace granular
