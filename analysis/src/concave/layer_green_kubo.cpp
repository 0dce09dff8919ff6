#include "granular_analysis/concave/layer_green_kubo.hpp"

#include <algorithm>
#include <cmath>

#include "granular_analysis/core/common.hpp"

namespace granular_analysis {

LayerVelocitySeries layer_velocity_series(const std::array<FrameSeries, 3>& v, const FrameSeries& z,
                                          const LayerTracks& tracks, const MeanFlow& flow, double frame_interval) {
  LayerVelocitySeries out;
  for (FrameSeries& series : out.v) series.resize(z.rows(), z.cols());
  for (Eigen::Index k = 0; k < z.rows(); ++k) {
    const LayerProfileInterpolation& instantaneous = flow.instantaneous[static_cast<std::size_t>(k)];
    for (Eigen::Index i = 0; i < z.cols(); ++i) {
      out.v[0](k, i) = v[1](k, i);
      out.v[1](k, i) = v[0](k, i) - instantaneous(z(k, i));
      out.v[2](k, i) = v[0](k, i) - flow.time_averaged(z(k, i));
    }
  }
  out.label = tracks.label;
  out.counted = tracks.counted;
  out.layers = tracks.layers;
  out.frame_interval = frame_interval;
  return out;
}

LayerGreenKubo::LayerGreenKubo(const LayerVelocitySeries& run, const FrameBlocks& blocks, std::size_t max_lag,
                               const LayerVelocitySeries* fine, std::size_t fine_frames)
    : has_fine_(fine != nullptr), dt_run_(run.frame_interval) {
  const std::size_t L = run.layers;
  for (std::size_t c = 0; c < 3; ++c) run_[c] = velocity_correlation(run.v[c], run.label, L, max_lag, blocks, run.counted);
  if (!fine) return;
  dt_fine_ = fine->frame_interval;
  const FrameBlocks fine_blocks = split_frames(fine_frames, blocks.count());
  const std::size_t m = fine_max_lag(fine_frames, dt_run_, dt_fine_);
  for (std::size_t c = 0; c < 3; ++c)
    fine_[c] = velocity_correlation(fine->v[c], fine->label, L, m, fine_blocks, fine->counted);
}

nlohmann::json LayerGreenKubo::layer_json(std::size_t l, const std::vector<std::size_t>& fit_lags,
                                          const nlohmann::json& D) const {
  nlohmann::json out;
  for (std::size_t c = 0; c < 3; ++c) {
    const GreenKuboEstimate e =
        green_kubo_estimate(has_fine_ ? &fine_[c] : nullptr, dt_fine_, run_[c], dt_run_, l, fit_lags);
    const nlohmann::json comp = green_kubo_json(e, D[green_kubo_components[c]]);
    out[green_kubo_components[c]] = comp;
  }
  return out;
}

nlohmann::json LayerGreenKubo::method() {
  return "per layer and component (yy; xx with profile (i); xx with profile (ii)): D = int_0^t C(s) ds, C the "
         "autocorrelation of the fluctuation velocity over the pairs of frames of the layer pieces (those of the MSDs); "
         "the running integral (trapezoid rule) from the fine frames (velocity_frames: their own profile (i), the run's "
         "window profile as (ii), their C scaled to the run's C(0)) up to the run's frame interval, from the run's "
         "frames beyond; D is its mean over the layer's fit lags; ci95 from the blocks (fine block b with run block b)";
}

nlohmann::json green_kubo_agreement(const nlohmann::json& layers) {
  nlohmann::json out;
  for (const char* c : green_kubo_components) {
    double sum_z = 0.0, max_z = 0.0, sum_rel = 0.0;
    std::size_t n = 0;
    for (const nlohmann::json& layer : layers) {
      const nlohmann::json gk = layer.value("green_kubo", nlohmann::json());
      if (!gk.is_object()) continue;
      const nlohmann::json& a = gk[c]["against_msd_intercept_form"];
      if (!a["over_ci95"].is_number() || !a["relative"].is_number()) continue;
      const double z = a["over_ci95"].get<double>();
      sum_z += z;
      max_z = std::max(max_z, std::abs(z));
      sum_rel += a["relative"].get<double>();
      ++n;
    }
    const double count = static_cast<double>(n);
    out[c] = {{"layers", n},
              {"mean_over_ci95", n ? nlohmann::json(sum_z / count) : nlohmann::json(nullptr)},
              {"max_abs_over_ci95", n ? nlohmann::json(max_z) : nlohmann::json(nullptr)},
              {"mean_relative", n ? nlohmann::json(sum_rel / count) : nlohmann::json(nullptr)}};
  }
  return out;
}

}  // namespace granular_analysis
