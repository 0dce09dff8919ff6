#include "granular_analysis/homogeneous/cell_green_kubo.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "granular_analysis/core/common.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/green_kubo.hpp"
#include "granular_analysis/homogeneous/diffusion.hpp"

namespace granular_analysis {

CellVelocities cell_fluctuation_velocity(const Trajectory& trajectory) {
  const auto F = static_cast<Eigen::Index>(trajectory.frames());
  const auto N = static_cast<Eigen::Index>(trajectory.particles());
  // The first frame is read (and checked: a declared size beyond what the file stores is refused
  // there) before the series are allocated.
  ParticleVectors peculiar = peculiar_velocity(trajectory, 0);
  CellVelocities out{std::vector<FrameSeries>(3, FrameSeries(F, N)), std::vector<double>(trajectory.frames())};
  for (Eigen::Index f = 0; f < F; ++f) {
    if (f > 0) peculiar = peculiar_velocity(trajectory, static_cast<std::size_t>(f));
    out.T[static_cast<std::size_t>(f)] = frame_temperature(peculiar);
    for (int c = 0; c < 3; ++c) out.v[static_cast<std::size_t>(c)].row(f) = peculiar.col(c).transpose();
  }
  return out;
}

namespace {
constexpr const char* method_text =
    "D = int_0^t C(s) ds, C the autocorrelation of a particle's fluctuation velocity (peculiar, minus the frame's "
    "mean) over the pairs of frames of the window; the running integral (trapezoid rule) from the fine frames "
    "(velocity_frames, their C scaled to the run's C(0)) up to the run's frame interval, from the run's frames "
    "beyond; D is its mean over the MSD "
    "fit's lags; ci95 from the blocks (fine block b with run block b)";
}  // namespace

nlohmann::json cell_green_kubo(const Trajectory& coarse, const CellVelocities& velocities, const Trajectory* fine,
                               std::size_t lag_min, std::size_t lag_max, std::size_t stride, const FrameBlocks& blocks,
                               const nlohmann::json& msd_D) {
  const std::vector<FrameSeries>& v = velocities.v;
  const LabelSeries one_label = LabelSeries::Zero(v[0].rows(), v[0].cols());
  std::vector<std::size_t> fit_lags;
  for (std::size_t k = lag_min; k <= lag_max; k += stride) fit_lags.push_back(k);
  std::vector<FrameSeries> v_fine;
  FrameBlocks fine_blocks;
  std::size_t m = 0;
  if (fine) {
    check_fine_frames(coarse, *fine);
    v_fine = cell_fluctuation_velocity(*fine).v;
    fine_blocks = split_frames(fine->frames(), blocks.count());
    m = fine_max_lag(fine->frames(), coarse.frame_interval(), fine->frame_interval());
  }
  nlohmann::json out = {{"method", method_text},
                        {"plateau_lags", {{"frames_min", lag_min}, {"frames_max", lag_max}, {"stride", stride}}},
                        {"frame_interval", coarse.frame_interval()}};
  out["velocity_frames"] = fine ? nlohmann::json{{"file", fine->path().string()},
                                                 {"frame_interval", fine->frame_interval()},
                                                 {"frames", fine->frames()},
                                                 {"seed", fine->parameters().seed}}
                                : nlohmann::json(nullptr);
  const char* names[3] = {"xx", "yy", "zz"};
  for (std::size_t c = 0; c < 3; ++c) {
    const VelocityCorrelation coarse_C = velocity_correlation(v[c], one_label, 1, lag_max, blocks);
    VelocityCorrelation fine_C;
    if (fine) {
      const LabelSeries fine_label = LabelSeries::Zero(v_fine[c].rows(), v_fine[c].cols());
      fine_C = velocity_correlation(v_fine[c], fine_label, 1, m, fine_blocks);
    }
    const GreenKuboEstimate e = green_kubo_estimate(fine ? &fine_C : nullptr, fine ? fine->frame_interval() : 0.0,
                                                    coarse_C, coarse.frame_interval(), 0, fit_lags);
    nlohmann::json comp = green_kubo_json(e, msd_D.contains(names[c]) ? msd_D[names[c]] : nlohmann::json());
    comp["running_at_lag_max"] = e.running.size() > lag_max ? finite_or_null(e.running[lag_max]) : nlohmann::json(nullptr);
    out[names[c]] = comp;
  }
  return out;
}

}  // namespace granular_analysis
