#pragma once
// Concave flow: the Green-Kubo diffusivity of every layer (core/green_kubo.hpp) beside the
// layer-piece MSD's, over the same pieces and lags (paper/methods.md, "Green-Kubo"): v_y, and v_x
// minus profile (i) or profile (ii) at the particle's height, whose integrals along the path are
// the displacements of the MSDs yy, xx_instantaneous and xx_time_averaged.
#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <vector>

#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/core/green_kubo.hpp"

namespace granular_analysis {

inline constexpr std::array<const char*, 3> green_kubo_components = {"yy", "xx_instantaneous", "xx_time_averaged"};

// The fluctuation velocities of the window frames (frames x particles), in the order of
// green_kubo_components, with the labels (layers) of the tracks.
struct LayerVelocitySeries {
  std::array<FrameSeries, 3> v;
  LabelSeries label;
  std::vector<bool> counted;
  std::size_t layers = 0;
  double frame_interval = 0.0;
};
// v: the window's lab-frame velocity components and z its heights (frames x particles); flow:
// profiles (i) and (ii) of these frames; frame_interval their spacing.
LayerVelocitySeries layer_velocity_series(const std::array<FrameSeries, 3>& v, const FrameSeries& z,
                                          const LayerTracks& tracks, const MeanFlow& flow, double frame_interval);

class LayerGreenKubo {
 public:
  // max_lag: the longest fit lag of any layer (run frames); fine: the short run's series, or nullptr.
  LayerGreenKubo(const LayerVelocitySeries& run, const FrameBlocks& blocks, std::size_t max_lag,
                 const LayerVelocitySeries* fine, std::size_t fine_frames);
  // diffusion.json "green_kubo" of layer l: per component the plateau D over fit_lags with its
  // interval, the MSD's D (and intercept form) beside it, the resolution of the short lags.
  nlohmann::json layer_json(std::size_t l, const std::vector<std::size_t>& fit_lags, const nlohmann::json& D) const;
  static nlohmann::json method();

 private:
  std::array<VelocityCorrelation, 3> run_, fine_;
  bool has_fine_ = false;
  double dt_run_ = 0.0, dt_fine_ = 0.0;
};

// diffusion.json "green_kubo_agreement": per component, over the layers with both estimates, the
// mean and the largest magnitude of (Green-Kubo - MSD intercept form) / its combined interval,
// and the mean relative difference.
nlohmann::json green_kubo_agreement(const nlohmann::json& layers);

}  // namespace granular_analysis
