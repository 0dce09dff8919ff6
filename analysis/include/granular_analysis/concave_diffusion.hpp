#pragma once
// Concave flow: self-diffusion per layer from the pieces of trajectories that stay in one layer
// (PHYSICS.md "Measurements"): MSD components xx (advection removed with the instantaneous or
// the time-averaged layer velocity), yy and xy, D with block 95% intervals, alpha, scalings.
#include <Eigen/Core>
#include <cstddef>
#include <iosfwd>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/profiles.hpp"
#include "granular_analysis/statistics.hpp"
#include "granular_analysis/trajectory.hpp"

namespace granular_analysis {

struct ConcaveDiffusionOptions {
  // Rescaled lag tau = lag sqrt(T_l) / d, per layer; the paper's 1 < tau < 15.
  double tau_min = 1.0;
  double tau_max = 15.0;
  std::size_t max_blocks = 8;
  // A lag is fitted only while the layer holds at least this many independent (non-overlapping)
  // piece segments of that length: the MSD at the lag then has a relative standard error of
  // about sqrt(2 / min_segments), 5% for 800. The slope of an MSD fitted with an intercept
  // over lags k_min .. k_max has roughly that error times k_max / (k_max - k_min), whatever the
  // amount of data, so this sets the precision of D (about 15% at 95% for 800; 200 would give
  // about 30%, at the limit of the used_for_scalings rule).
  std::size_t min_segments = 800;
  // Lags computed: every frame up to the largest needed, or every stride-th beyond this many.
  std::size_t max_lags = 200;
  // used_for_scalings needs ci95(D_yy) / D_yy below this.
  double max_relative_ci = 0.3;
  double from_strain = -std::numeric_limits<double>::infinity();
  ProfilesOptions profiles;
};

// Sums over the pairs of frames (f1 < f2) of every piece: a piece is a maximal run of
// consecutive frames in which a flowing particle's centre stays in one layer.
struct MsdSums {
  double count = 0.0;
  double xx_instantaneous = 0.0;  // (dx - integral of u_l(t) dt)^2
  double xx_time_averaged = 0.0;  // (dx - u_l lag)^2
  double yy = 0.0;
  double xy = 0.0;  // (dx - integral of u_l(t) dt) dy

  MsdSums& operator+=(const MsdSums& other);
};

struct LayerPieceMsd {
  std::size_t layers = 0;
  std::size_t blocks = 0;
  std::vector<std::size_t> lags;  // frames
  // sums[index(layer, lag, slot)]: slot 0 = whole window; slot 1 + b = the pairs of block b,
  // i.e. of the pieces cut at the block boundaries.
  std::vector<MsdSums> sums;
  // [layer * lags + lag]: sum over pieces of floor((piece frames - 1) / lag), the number of
  // non-overlapping segments of that lag.
  std::vector<double> segments;
  std::vector<std::size_t> pieces;  // [layer]: pieces of two frames or more

  std::size_t index(std::size_t layer, std::size_t lag, std::size_t slot) const {
    return (layer * lags.size() + lag) * (blocks + 1) + slot;
  }
  const MsdSums& at(std::size_t layer, std::size_t lag, std::size_t slot) const {
    return sums[index(layer, lag, slot)];
  }
};

// Lengths (in frames, >= 2) of the pieces of every flowing particle, per layer: [layer][piece].
std::vector<std::vector<std::size_t>> layer_pieces(const FrameSeries& z,
                                                   const std::vector<bool>& flowing,
                                                   const LayerGeometry& geometry);

// Non-overlapping segments of `lag` frames in pieces of these lengths: sum of
// floor((length - 1) / lag).
double independent_segments(const std::vector<std::size_t>& lengths, std::size_t lag);

// x, y, z: window frames x particles (x and y unwrapped). advection(f, l): cumulative
// integral of the layer's instantaneous mean velocity from window frame 0 to f; u_mean[l]: the
// time-and-space average. Lags in 1 .. frames - 1.
LayerPieceMsd layer_piece_msd(const FrameSeries& x, const FrameSeries& y, const FrameSeries& z,
                              const std::vector<bool>& flowing, const LayerGeometry& geometry,
                              const Eigen::MatrixXd& advection, const std::vector<double>& u_mean,
                              double frame_interval, const std::vector<std::size_t>& lags,
                              const FrameBlocks& blocks);

// Trapezoid-rule cumulative integral (frames x layers) of u_instant[frame][layer]; a frame in
// which a layer is empty (NaN) uses u_mean[layer].
Eigen::MatrixXd advection_integral(const std::vector<std::vector<double>>& u_instant,
                                   const std::vector<double>& u_mean, double frame_interval);

struct LayerMsdRow {
  std::size_t layer = 0;
  double z = 0.0;
  std::size_t lag_frames = 0;
  double lag_time = 0.0;
  double tau = 0.0;  // lag sqrt(T_l) / d
  double xx_instantaneous = 0.0;
  double xx_time_averaged = 0.0;
  double yy = 0.0;
  double xy = 0.0;
  double count = 0.0;     // pairs of frames
  double segments = 0.0;  // independent segments
};

struct ConcaveDiffusion {
  nlohmann::json summary;  // diffusion.json (keys in analysis/README.md)
  std::vector<LayerMsdRow> msd;
  bool split_into_blocks = false;
  double centre_phi = 0.0;
  bool stationary = true;
  std::string stationarity_summary;
};

// Throws InputError for missing data or a window that leaves no layer a fit range. A flow split
// into two solid blocks is returned with split_into_blocks set and no layers analysed.
ConcaveDiffusion analyse_concave_diffusion(const Trajectory& trajectory,
                                           const ConcaveDiffusionOptions& options);

// msd_layers.dat: '#' header, then per layer (blocks separated by two blank lines, gnuplot
// `index`) one row per lag with pairs.
void write_layer_msd_table(std::ostream& out, const std::vector<LayerMsdRow>& rows,
                           const std::string& trajectory_path);

}  // namespace granular_analysis
