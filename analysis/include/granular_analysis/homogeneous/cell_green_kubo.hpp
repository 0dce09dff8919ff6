#pragma once
// Homogeneous shear: the whole cell's Green-Kubo diffusivities (core/green_kubo.hpp) beside the
// MSD fit's, over the same lags (paper/methods.md, "Green-Kubo"). The fluctuation velocity is the
// peculiar one, v - gdot (z - Lz/2) e_x, minus the frame's mean (the definition of T), whose time
// integral is the non-affine displacement the MSD uses.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <vector>

#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

// Per frame and particle, the three components of the fluctuation velocity (diffusion.hpp's
// peculiar_velocity), and each frame's T from them.
struct CellVelocities {
  std::vector<FrameSeries> v;
  std::vector<double> T;
};
CellVelocities cell_fluctuation_velocity(const Trajectory& trajectory);

// diffusion.json "green_kubo" of a homogeneous run: per diagonal component the plateau D (the
// mean of the running integral over the fit lags lag_min .. lag_max, every stride-th frame) with
// its block interval, the MSD's D beside it, and the resolution of the short lags. fine: the
// short run with dense frames, or nullptr (the coarse frames alone: resolved only if their
// first lag keeps half of C(0)).
// velocities: coarse's cell_fluctuation_velocity.
nlohmann::json cell_green_kubo(const Trajectory& coarse, const CellVelocities& velocities, const Trajectory* fine,
                               std::size_t lag_min,
                               std::size_t lag_max, std::size_t stride, const FrameBlocks& blocks,
                               const nlohmann::json& msd_D);

}  // namespace granular_analysis
