#pragma once
// A dense, sheared, overlapping packing for the tests of the force loop: random loose insertion
// at phi 0.3, squeezed affinely to `phi`, with Gaussian velocities on top of the shear profile
// and Gaussian spins.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "granular_sim/packing.hpp"
#include "granular_sim/system.hpp"
#include "granular_sim/units.hpp"

namespace granular::testing {

// Largest |a_k| (0 for an empty vector).
inline double max_abs(const std::vector<double>& a) {
  double m = 0.0;
  for (double x : a) m = std::max(m, std::abs(x));
  return m;
}

struct DenseSpec {
  double edge = 14.0;  // cell edge at phi 0.3
  double shear_rate = 1e-3;
  double offset = 0.0;  // Lees-Edwards offset
  bool periodic_z = true;
  double phi = 0.52;
  std::array<double, 2> diameters{0.9, 1.1};
  std::uint64_t packing_seed = 7, velocity_seed = 11;
  double velocity_sd = 0.01;
  double skin = 0.1;
  DampingConvention damping = DampingConvention::lammps;
};

inline System dense_system(const DenseSpec& d) {
  System s;
  s.contact = make_contact_params(1.0, 2.0 / 7.0, 0.5, 0.7, d.damping);
  s.cell = {{d.edge, d.edge, d.edge}, d.shear_rate, d.offset, d.periodic_z};
  InsertionSpec spec;
  spec.target_cell = s.cell.L;
  spec.phi = 0.3;
  spec.phi_insert = 0.3;
  spec.diameter_range = d.diameters;
  spec.seed = d.packing_seed;
  insert_random(s, spec);
  s.rescale(std::cbrt(0.3 / d.phi));
  std::mt19937_64 rng(d.velocity_seed);
  std::normal_distribution<double> gauss(0.0, d.velocity_sd);
  for (double& v : s.p.v) v += gauss(rng);
  for (double& w : s.p.w) w = gauss(rng);
  s.dt = 0.02 * contact_time(1.0, 0.5, s.contact.gamma_n_reference);
  s.neighbours.skin = d.skin;
  return s;
}

}  // namespace granular::testing
