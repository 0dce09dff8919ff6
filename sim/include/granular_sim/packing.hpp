#pragma once
// Random loose insertion: diameters drawn uniformly (number-based) until their volume fills
// `phi` of the target cell, then placed at random without overlap in the enlarged cell that
// has solid fraction `phi_insert`. The compression to the target cell is done by the run
// protocol (sim/src/run.cpp) while shearing, so the packing does not jam statically.
#include <array>
#include <cstdint>

#include "granular_sim/system.hpp"

namespace granular {

struct InsertionSpec {
  std::array<double, 3> target_cell{};
  double phi = 0.0;
  double phi_insert = 0.0;
  std::array<double, 2> diameter_range{};
  std::uint64_t seed = 0;
};

// The particles insert_random draws for `spec` (the same draws), without placing them: their
// count and their solid fraction in the target cell, which the count's rounding may keep off
// the target (a few large particles in a small cell).
struct InsertionCount {
  std::size_t particles = 0;
  double phi = 0.0;
};
InsertionCount count_insertion(const InsertionSpec& spec);

// Fills s.p and s.cell.L (enlarged cell); velocities are the streaming profile of s.cell.
// Throws std::runtime_error if the particles cannot be placed.
void insert_random(System& s, const InsertionSpec& spec);

// Solid fraction of the particles in the current cell.
double solid_fraction(const System& s);

}  // namespace granular
