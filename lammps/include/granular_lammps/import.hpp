#pragma once
// Conversion of LAMMPS output (text dumps of the homogeneous-shear deck in lammps/decks/, and of
// the decks written by granular-sim export-lammps, homogeneous or concave)
// into this package's trajectory.h5 layout (trajectory/TRAJECTORY.md), so that every analysis runs
// unchanged on data produced by the reference engine.
#include <filesystem>
#include <vector>

namespace granular_lammps {

struct ImportLammpsOptions {
  std::vector<std::filesystem::path> dumps;  // text dumps, frames in time order
  std::filesystem::path stress;              // fix ave/time output with the stress tensor parts
  std::filesystem::path deck;                // the LAMMPS input deck (recorded as the scene)
  std::filesystem::path layer_stress;        // concave flow: per-layer summed per-atom virials
  std::filesystem::path out_dir;             // writes out_dir/trajectory.h5
};

// Throws granular::InputError (a std::runtime_error) with a one-line message naming the file on
// malformed input.
// A single dump that is a folder is the folder of an exported deck (granular-sim export-lammps,
// run there): its dump.meas.lammpstrj, and stress.txt, in.lammps and layer_stress.txt (when
// present) unless given.
void import_lammps(const ImportLammpsOptions& options);

}  // namespace granular_lammps
