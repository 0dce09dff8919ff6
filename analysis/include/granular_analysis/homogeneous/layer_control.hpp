#pragma once
#include <filesystem>
// The control of the layer diffusivities: the layer-piece measurement of the concave flow
// (concave_diffusion.hpp: pieces of trajectories inside 1 d layers, the mean-flow advection at
// each particle's height removed along its path) run on a homogeneous-shear trajectory, where
// every layer is equivalent and the whole-cell MSD of the non-affine displacement (integrated by
// the engine at every step with the exact Lees-Edwards profile) gives the answer independently.
// Both are fitted over the same lags and blocks; the layer pieces are pooled over the layers.
#include <cstddef>
#include <nlohmann/json.hpp>

#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

struct LayerControlOptions {
  double layer_thickness = 1.0;
  double tau_min = 1.0;
  double tau_max = 15.0;
  // Independent piece segments (pooled over the layers) a lag needs to be fitted.
  std::size_t min_segments = 800;
  std::size_t max_blocks = 8;
  std::size_t max_lags = 100;
  // Where to write the per-lag table of the pooled layer pieces (none when empty).
  std::filesystem::path lag_table;
};

// layer_control.json (keys in analysis/README.md). InputError for a flow other than homogeneous
// shear, or a window that leaves fewer than 3 fitted lags.
nlohmann::json analyse_layer_control(const Trajectory& trajectory,
                                     const LayerControlOptions& options);

}  // namespace granular_analysis
