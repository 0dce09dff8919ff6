#pragma once
// A scene as a LAMMPS input deck and data file (granular-sim export-lammps): the same particles,
// contact law, boundaries, protocol and sampling, for runs of the paper's size with LAMMPS + MPI.
// The outputs of the deck are read by `granular-analysis import-lammps` (analysis/README.md).
#include <cstdint>
#include <filesystem>
#include <string>

#include "granular_sim/scene.hpp"

namespace granular_lammps {

struct LammpsDeck {
  std::string deck;  // in.lammps
  std::string data;  // data.lammps
  std::int64_t particles = 0;
};

// Builds the deck and the data file of `scene`. Throws SceneError (one line naming the scene
// file and key) for what LAMMPS gran/hooke/history cannot express: contact.damping = "exact",
// and a concave scene without an initial.from state.
LammpsDeck make_lammps_deck(const granular::Scene& scene);

// Writes out_dir/in.lammps and out_dir/data.lammps (each written to a temporary name first and
// renamed, so a failed export leaves no deck that looks complete).
void write_lammps_deck(const LammpsDeck& deck, const std::filesystem::path& out_dir);

}  // namespace granular_lammps
