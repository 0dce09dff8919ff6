#pragma once
// Concave flow: self-diffusion per layer from the pieces of trajectories that stay in one layer
// (paper/methods.md, "Layer diffusivities"): MSD components xx (the mean-flow advection at the
// particle's own height removed along its path, with the instantaneous or the time-averaged
// profile), yy and xy, D with block 95% intervals, alpha, scalings.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"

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
  // A short run of the same flow with frames a few timesteps apart, for the short lags of the
  // Green-Kubo estimate (layer_green_kubo.hpp); empty: the run's own frames alone.
  std::filesystem::path velocity_frames;
};

// The mean streamwise velocity as a function of height, from one value per layer taken at the
// layer's centre: linear between the centres of neighbouring layers that both have a value;
// beyond the outermost such centre, and next to a layer without a value, the layer's value
// extended with its one-sided gradient (the gradient expansion u_l + gdot_l (z - z_l)). A layer
// without a value takes the extension of the nearest layer that has one. Exact for a profile
// linear in z; continuous wherever both neighbours have values.
class LayerProfileInterpolation {
 public:
  LayerProfileInterpolation() = default;
  // values[l]: NaN where the layer has no value. Throws std::invalid_argument if no layer has one.
  LayerProfileInterpolation(const std::vector<double>& values, const LayerGeometry& geometry);
  double operator()(double z) const;

 private:
  double h_ = 1.0;
  std::vector<double> centre_value_;  // per layer, at its anchor's centre
  std::vector<double> anchor_z_;      // centre of the layer whose value is extended
  std::vector<double> slope_below_;   // used for z below the anchor's centre
  std::vector<double> slope_above_;
  std::vector<std::size_t> anchor_;
};

// The mean-flow profiles removed from the streamwise displacements, per window frame:
// (i) instantaneous: frame f's own layer means of v_x (a layer with fewer than
//     min_particles_instantaneous flowing particles in that frame takes its window mean);
// (ii) time-averaged: the window's layer means. Both interpolated in z as above.
// plug: frame f's mean of each layer, applied to every particle of the layer whatever its height
// (a diagnostic: it leaves the shear inside the layer in the displacement).
struct MeanFlow {
  std::vector<LayerProfileInterpolation> instantaneous;  // [window frame]
  LayerProfileInterpolation time_averaged;
  Eigen::MatrixXd plug_advection;  // frames x layers: cumulative integral of the layer means
};

inline constexpr std::size_t min_particles_instantaneous = 5;
// Whether a frame's layer mean stands for the layer (profile (i), the layer-mean fluctuation):
// enough flowing particles, and a value.
inline bool has_instantaneous_mean(double count, double u) {
  return count >= static_cast<double>(min_particles_instantaneous) && std::isfinite(u);
}

// layer_u[f][l]: the frame's layer mean (NaN where empty), counts[f][l] its flowing particles;
// u_mean[l] the window mean (NaN where the layer never holds a flowing particle).
MeanFlow mean_flow(const std::vector<std::vector<double>>& layer_u,
                   const std::vector<std::vector<double>>& counts,
                   const std::vector<double>& u_mean, const LayerGeometry& geometry,
                   double frame_interval);

// Which layer a particle is in at each frame, and where its pieces end: a piece is a maximal run
// of frames with equal labels. Concave flow: the label is the layer. Lees-Edwards cell: the label
// counts layers in the unwrapped height, so that a crossing of the periodic boundary ends a piece
// even between two frames in the same layer.
struct LayerTracks {
  std::size_t layers = 0;
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> label;
  std::vector<bool> counted;  // per particle (flowing particles only)

  std::size_t layer(std::int64_t l) const {
    const auto L = static_cast<std::int64_t>(layers);
    return static_cast<std::size_t>(((l % L) + L) % L);
  }
};

LayerTracks concave_tracks(const FrameSeries& z, const std::vector<bool>& flowing,
                           const LayerGeometry& geometry);
// z unwrapped; layers of thickness h over a periodic height of layers * h.
LayerTracks periodic_tracks(const FrameSeries& z, double h, std::size_t layers);

// Sums over the pairs of frames (f1 < f2) of every piece of every counted particle.
struct MsdSums {
  double count = 0.0;
  double xx_instantaneous = 0.0;  // (dx - integral along the path of profile (i))^2
  double xx_time_averaged = 0.0;  // (dx - integral along the path of profile (ii))^2
  double xx_plug = 0.0;           // (dx - integral of the particle's layer mean)^2, diagnostic
  double yy = 0.0;
  double xy = 0.0;  // (dx - integral of profile (i)) dy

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

// Lengths (in frames, >= 2) of the pieces of every counted particle, per layer: [layer][piece].
std::vector<std::vector<std::size_t>> layer_pieces(const LayerTracks& tracks);

// Non-overlapping segments of `lag` frames in pieces of these lengths: sum of
// floor((length - 1) / lag).
double independent_segments(const std::vector<std::size_t>& lengths, std::size_t lag);

// x, y: window frames x particles, continuous within a piece (unwrapped); z: the height at which
// the profiles are evaluated (inside the cell). The advection of particle i over a lag is the
// trapezoid-rule integral, frame to frame, of the profile at its own height at each frame.
// Lags in 1 .. frames - 1.
LayerPieceMsd layer_piece_msd(const FrameSeries& x, const FrameSeries& y, const FrameSeries& z,
                              const LayerTracks& tracks, const MeanFlow& flow,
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
  double xx_plug = 0.0;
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
  std::size_t fitted_layers = 0;
  std::string no_fit_reason;  // when no layer could be fitted
};

// Throws InputError for missing data or a window that leaves no layer a fit range (frames too
// sparse, window too short). A flow split into two solid blocks is returned with
// split_into_blocks set and no layers analysed; one whose layers all lack the statistics for a fit
// with fitted_layers = 0 and no_fit_reason (each layer says why in diffusion.json).
ConcaveDiffusion analyse_concave_diffusion(const Trajectory& trajectory,
                                           const ConcaveDiffusionOptions& options);

// msd_layers.dat: '#' header, then per layer (blocks separated by two blank lines, gnuplot
// `index`) one row per lag with pairs.
void write_layer_msd_table(std::ostream& out, const std::vector<LayerMsdRow>& rows,
                           const std::string& trajectory_path);

}  // namespace granular_analysis
