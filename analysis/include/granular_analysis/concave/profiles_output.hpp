#pragma once
// Files of `granular-analysis profiles`: the per-layer table (profiles.dat), the same arrays
// as HDF5 datasets (profiles.h5), a ParaView polyline along z (profiles.vtp) and particle
// snapshots (snapshots/frame_NNNNN.vtp with snapshots.pvd). Every file is written under a
// temporary name and renamed (output.hpp).
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

// '#' header (provenance, column names), then one row per layer; value columns are followed
// by their <name>_ci95 where they have one. NaN is written as "nan".
void write_profiles_table(std::ostream& out, const std::vector<ProfileColumn>& columns,
                          const std::string& trajectory_path);

// One double[L] dataset per column (and <name>_ci95), attribute "description" on each; root
// attributes trajectory, analysis_version and summary_json (the profiles.json text).
void write_profiles_h5(const std::filesystem::path& target,
                       const std::vector<ProfileColumn>& columns, const nlohmann::json& summary);

// vtkPolyData: one point per layer at (Lx/2, Ly/2, z_l) joined by a single polyline; every
// column (and <name>_ci95) as double point data.
void write_profiles_vtp(const std::filesystem::path& target,
                        const std::vector<ProfileColumn>& columns, const LayerGeometry& geometry);

struct SnapshotEntry {
  std::size_t frame = 0;  // trajectory frame index
  double time = 0.0;
  double strain = 0.0;
  std::string file;       // relative to the directory of the .pvd
};

// Default spacing: about 20 snapshots over the window.
std::size_t default_snapshot_every(std::size_t window_frames);

// Writes dir/snapshots/frame_NNNNN.vtp (NNNNN the trajectory frame) for every `every`-th frame
// of the window, then dir/snapshots.pvd listing them with their times. Points: x and y wrapped
// into the cell, z as is; point data radius, velocity, angular_velocity, peculiar_velocity
// (v minus the window's gradient-expanded local mean for flowing particles, minus the wall
// velocity for wall particles), species, wall (0/1), id.
std::vector<SnapshotEntry> write_particle_snapshots(const Trajectory& trajectory,
                                                    const LayerSamples& samples,
                                                    const Profile& profile,
                                                    const std::filesystem::path& dir,
                                                    std::size_t every);

}  // namespace granular_analysis
