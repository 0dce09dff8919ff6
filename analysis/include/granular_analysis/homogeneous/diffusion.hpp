#pragma once
// Self-diffusion in homogeneous shear: whole-cell MSD tensor (xx non-affine, yy, zz, xz),
// granular temperature, stresses and their scalings, with block confidence intervals.
#include <cstddef>
#include <iosfwd>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/core/fit.hpp"
#include "granular_analysis/core/msd.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

// msd = a + 2 D t over the lags of `fit_rows` (rows of the correlation), for the whole window and
// for each block of the correlation.
MsdFit fit_component(const DisplacementCorrelation& correlation, const std::vector<std::size_t>& fit_rows,
                     const std::vector<double>& lag_times, bool diagonal);

struct DiffusionOptions {
  // Fit range in rescaled lag tau = lag sqrt(T) / d; the paper's 1 < tau < 15.
  double tau_min = 1.0;
  double tau_max = 15.0;
  // Upper bound on the number of blocks; the window rule may force fewer (never below 4).
  std::size_t max_blocks = 8;
  // Beyond this many lags in the fit window, lags are taken every few frames: neighbouring lags
  // carry almost the same information and the MSD cost grows with the number of lags.
  std::size_t max_fit_lags = 100;
  // A short run of the same flow with frames a few timesteps apart: the short lags of the
  // Green-Kubo estimate (cell_green_kubo.hpp). Empty: the run's own frames alone.
  std::filesystem::path velocity_frames;
};

struct MsdRow {
  double lag_time = 0.0;
  double lag_strain = 0.0;
  double rescaled_lag = 0.0;  // lag sqrt(T) / d
  double xx = 0.0;            // non-affine streamwise
  double yy = 0.0;
  double zz = 0.0;
  double xz = 0.0;
  std::size_t origins = 0;
};

struct HomogeneousDiffusion {
  nlohmann::json summary;  // the content of diffusion.json (keys in analysis/README.md)
  std::vector<MsdRow> msd;
};

// Throws InputError for a flow other than homogeneous shear, missing data, or a measuring
// window too short for the fit range.
HomogeneousDiffusion analyse_homogeneous_diffusion(const Trajectory& trajectory,
                                                   const DiffusionOptions& options);

// Per frame sum |v - u(z)|^2 / (3 (N - 1)) about the imposed linear profile
// u = gdot (z_w - Lz/2) + c, with the intercept c and the mean y and z velocities measured in
// each frame, so that a drift of the mean velocity does not count as agitation (the definition
// of the concave layers' T, with the whole cell as the set).
std::vector<double> granular_temperature(const Trajectory& trajectory);
// Frame f's v - u(z) as above, minus its frame mean (every component), one row per particle.
ParticleVectors peculiar_velocity(const Trajectory& trajectory, std::size_t frame);
// T_f of those velocities.
double frame_temperature(const ParticleVectors& peculiar);

// msd.dat: a '#' header naming the columns, then one row per lag.
void write_msd_table(std::ostream& out, const std::vector<MsdRow>& rows,
                     const std::string& trajectory_path);

}  // namespace granular_analysis
