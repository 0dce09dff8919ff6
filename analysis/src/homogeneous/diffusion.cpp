#include "granular_analysis/homogeneous/diffusion.hpp"
#include "granular_analysis/core/provenance.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <ostream>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/fit.hpp"
#include "granular_analysis/core/msd.hpp"
#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/homogeneous/cell_green_kubo.hpp"

namespace granular_analysis {

namespace {


constexpr const char* window_rule =
    "lags k (frames) with tau_min <= k dt sqrt(T)/d <= tau_max and k dt <= window_time/4, "
    "so that the window holds at least 4 non-overlapping intervals of every fitted lag; "
    "if more than max_fit_lags lags qualify, every stride-th lag is used";

struct LagWindow {
  std::size_t lag_min = 0;  // frames, first fitted lag
  std::size_t lag_max = 0;  // frames, last fitted lag
  std::size_t stride = 1;
  std::size_t table_max = 0;  // last lag written to msd.dat
};

LagWindow choose_lag_window(const Trajectory& trajectory, double sqrt_T,
                            const DiffusionOptions& options) {
  const double dt = trajectory.frame_interval();
  const double gdot = trajectory.parameters().shear_rate;
  const std::size_t intervals = trajectory.frames() - 1;
  // Lags in frames per unit of rescaled lag.
  const double frames_per_tau = d / (dt * sqrt_T);
  // Clamped before the conversion: lags beyond the window are meaningless and a huge tau would
  // not fit an integer.
  const auto to_lag = [&](double lag) {
    return static_cast<std::size_t>(std::clamp(lag, 1.0, static_cast<double>(intervals + 1)));
  };
  const std::size_t lag_lo = to_lag(std::ceil(options.tau_min * frames_per_tau));
  const std::size_t lag_hi_tau = to_lag(std::floor(options.tau_max * frames_per_tau));
  const std::size_t lag_hi_window = intervals / min_intervals_per_lag;

  // In floating point: the clamped lags above cannot tell a coarse frame interval from a short
  // window.
  const double first_lag = std::max(1.0, std::ceil(options.tau_min * frames_per_tau));
  const double lags_in_tau_range = std::floor(options.tau_max * frames_per_tau) - first_lag + 1;
  if (lags_in_tau_range < static_cast<double>(min_fit_lags))
    throw InputError(
        trajectory.path(),
        fmt::format(
            "frames too sparse for the fit range {} <= tau <= {}: the frame interval {:.4g} "
            "(rescaled {:.4g}) leaves fewer than {} lags; it must be at most {:.4g}",
            options.tau_min, options.tau_max, dt, dt * sqrt_T / d, min_fit_lags,
            (options.tau_max - options.tau_min) * d / (sqrt_T * (min_fit_lags - 1))));
  if (lag_hi_window < lag_lo + min_fit_lags - 1) {
    const double needed = static_cast<double>(min_intervals_per_lag) *
                          (first_lag + static_cast<double>(min_fit_lags - 1)) * dt;
    const double have = trajectory.window_time();
    throw InputError(
        trajectory.path(),
        fmt::format("measuring window too short: {:.4g} time units ({:.4g} strain, {} frames); "
                    "{} lags from tau = {} with lag <= window/{} need {:.4g} ({:.4g} strain), "
                    "{:.4g} strain more",
                    have, have * gdot, trajectory.frames(), min_fit_lags, options.tau_min,
                    min_intervals_per_lag, needed, needed * gdot, (needed - have) * gdot));
  }

  LagWindow window;
  window.lag_max = std::min(lag_hi_tau, lag_hi_window);
  const std::size_t candidates = window.lag_max - lag_lo + 1;
  window.stride = (candidates + options.max_fit_lags - 1) / options.max_fit_lags;
  window.lag_min = (lag_lo + window.stride - 1) / window.stride * window.stride;
  window.lag_max = window.lag_max / window.stride * window.stride;
  // Twice the fit range shows where the MSD leaves the fitted line, within the same
  // independence limit.
  window.table_max = std::min(lag_hi_window, 2 * lag_hi_tau) / window.stride * window.stride;
  return window;
}


}  // namespace

// msd = a + 2 D t over the fit lags, for the whole window and for each block.
MsdFit fit_component(const DisplacementCorrelation& correlation,
                     const std::vector<std::size_t>& fit_rows,
                     const std::vector<double>& lag_times, bool diagonal) {
  std::vector<double> msd;
  msd.reserve(fit_rows.size());
  for (const std::size_t row : fit_rows) msd.push_back(correlation.mean[row]);
  std::vector<std::vector<double>> block_msd(static_cast<std::size_t>(correlation.block_mean.cols()));
  for (std::size_t block = 0; block < block_msd.size(); ++block)
    for (const std::size_t row : fit_rows)
      block_msd[block].push_back(correlation.block_mean(static_cast<Eigen::Index>(row),
                                                        static_cast<Eigen::Index>(block)));
  return fit_msd(lag_times, msd, block_msd, diagonal);
}

ParticleVectors peculiar_velocity(const Trajectory& trajectory, std::size_t frame) {
  const double gdot = trajectory.parameters().shear_rate;
  const double Lz = trajectory.box().z();
  const ParticleVectors position = trajectory.frame_vectors("position", frame);
  ParticleVectors peculiar = trajectory.frame_vectors("velocity", frame);
  for (Eigen::Index i = 0; i < peculiar.rows(); ++i) peculiar(i, 0) -= gdot * (wrap(position(i, 2), Lz) - Lz / 2.0);
  peculiar.rowwise() -= peculiar.colwise().mean();
  return peculiar;
}

double frame_temperature(const ParticleVectors& peculiar) {
  // The frame's mean takes one degree of freedom per component (as for the layers' T).
  return peculiar.squaredNorm() / (3.0 * static_cast<double>(peculiar.rows() - 1));
}

std::vector<double> granular_temperature(const Trajectory& trajectory) {
  std::vector<double> T(trajectory.frames());
  for (std::size_t f = 0; f < trajectory.frames(); ++f) T[f] = frame_temperature(peculiar_velocity(trajectory, f));
  return T;
}

namespace {

// The whole cell's stress over the window: frame means, and the blocks' means for the intervals.
// Compressive positive, so P_xz < 0 for gdot > 0 and mu = -P_xz / P_zz > 0.
struct CellStress {
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double pressure = 0.0, mu = 0.0, kinetic_fraction = 0.0;
  std::vector<double> pressure_blocks, mu_blocks;
};

CellStress cell_stress(const Trajectory& trajectory, const FrameBlocks& blocks) {
  const std::vector<Eigen::Matrix3d> contact = trajectory.observable_tensor("stress_contact");
  const std::vector<Eigen::Matrix3d> kinetic = trajectory.observable_tensor("stress_kinetic");
  std::vector<double> pressure_frames(trajectory.frames());
  std::vector<double> kinetic_pressure_frames(trajectory.frames());
  std::vector<double> P_xz_frames(trajectory.frames());
  std::vector<double> P_zz_frames(trajectory.frames());
  CellStress out;
  for (std::size_t f = 0; f < trajectory.frames(); ++f) {
    const Eigen::Matrix3d total = contact[f] + kinetic[f];
    pressure_frames[f] = total.trace() / 3.0;
    kinetic_pressure_frames[f] = kinetic[f].trace() / 3.0;
    P_xz_frames[f] = total(0, 2);
    P_zz_frames[f] = total(2, 2);
    out.sigma += total;
  }
  out.sigma /= static_cast<double>(trajectory.frames());
  out.pressure = mean(pressure_frames);
  out.mu = -mean(P_xz_frames) / mean(P_zz_frames);
  out.kinetic_fraction = mean(kinetic_pressure_frames) / out.pressure;
  out.pressure_blocks = block_means(pressure_frames, blocks);
  const std::vector<double> P_xz_blocks = block_means(P_xz_frames, blocks);
  const std::vector<double> P_zz_blocks = block_means(P_zz_frames, blocks);
  out.mu_blocks.resize(P_xz_blocks.size());
  for (std::size_t b = 0; b < P_xz_blocks.size(); ++b) out.mu_blocks[b] = -P_xz_blocks[b] / P_zz_blocks[b];
  return out;
}

}  // namespace

HomogeneousDiffusion analyse_homogeneous_diffusion(const Trajectory& trajectory,
                                                   const DiffusionOptions& options) {
  const RunInfo& run = trajectory.parameters();
  if (run.flow != "homogeneous_shear")
    throw InputError(trajectory.path(),
                     fmt::format("diffusion for flow \"{}\" is not supported yet (only "
                                 "homogeneous_shear)",
                                 run.flow));
  const double gdot = run.shear_rate;
  if (!(gdot > 0.0))
    throw InputError(trajectory.path(),
                     fmt::format("/parameters attribute shear_rate = {} is not positive", gdot));

  // The peculiar velocities of every frame: T, and the Green-Kubo estimate below.
  const CellVelocities velocities = cell_fluctuation_velocity(trajectory);
  const std::vector<double>& T_frames = velocities.T;
  const double T = mean(T_frames);
  if (!(T > 0.0)) throw InputError(trajectory.path(), "granular temperature is zero");
  const double sqrt_T = std::sqrt(T);

  const LagWindow window = choose_lag_window(trajectory, sqrt_T, options);
  const std::size_t intervals = trajectory.frames() - 1;
  const std::size_t B = std::min(options.max_blocks, intervals / window.lag_max);
  const FrameBlocks blocks = split_frames(trajectory.frames(), B);
  const std::vector<double> T_blocks = block_means(T_frames, blocks);

  const CellStress stress = cell_stress(trajectory, blocks);

  // Displacements: x has the mean-flow advection removed (non-affine), y and z are unwrapped.
  const FrameSeries x_na = trajectory.scalar_series("nonaffine_displacement");
  const FrameSeries y = trajectory.vector_component("position", 1);
  const FrameSeries z = trajectory.vector_component("position", 2);
  std::vector<std::size_t> lags;
  for (std::size_t lag = window.stride; lag <= window.table_max; lag += window.stride)
    lags.push_back(lag);
  const DisplacementCorrelation msd_xx = displacement_correlation(x_na, x_na, lags, blocks);
  const DisplacementCorrelation msd_yy = displacement_correlation(y, y, lags, blocks);
  const DisplacementCorrelation msd_zz = displacement_correlation(z, z, lags, blocks);
  const DisplacementCorrelation msd_xz = displacement_correlation(x_na, z, lags, blocks);

  const double dt = trajectory.frame_interval();
  std::vector<std::size_t> fit_rows;
  std::vector<double> fit_lag_times;
  for (std::size_t row = 0; row < lags.size(); ++row)
    if (lags[row] >= window.lag_min && lags[row] <= window.lag_max) {
      fit_rows.push_back(row);
      fit_lag_times.push_back(static_cast<double>(lags[row]) * dt);
    }

  const double t_quantile = student_t_975(B - 1);
  nlohmann::json D_json;
  const auto add_component = [&](const char* name, const DisplacementCorrelation& correlation,
                                 bool diagonal, const char* source) {
    const MsdFit fit = fit_component(correlation, fit_rows, fit_lag_times, diagonal);
    std::vector<double> scaled_T_blocks(B);
    for (std::size_t b = 0; b < B; ++b)
      scaled_T_blocks[b] = fit.D_blocks[b] / (d * std::sqrt(T_blocks[b]));
    const double ci95 = ci95_of_blocks(fit.D_blocks);
    nlohmann::json component = {
        {"value", fit.D},
        {"ci95", ci95},
        {"intercept_form",
         {{"value", fit.D_intercept_form},
          {"ci95", ci95_of_blocks(fit.D_intercept_form_blocks)},
          {"intercept", fit.intercept}}},
        {"source", source},
        {"D_over_gdot_d2", estimate(fit.D / (gdot * d * d), ci95 / (gdot * d * d))},
        {"D_over_d_sqrtT", estimate(fit.D / (d * sqrt_T), ci95_of_blocks(scaled_T_blocks))}};
    component["alpha"] = diagonal ? nlohmann::json(fit.alpha) : nlohmann::json(nullptr);
    component["alpha_ci95"] = diagonal && fit.alpha_blocks.size() == B
                                  ? nlohmann::json(ci95_of_blocks(fit.alpha_blocks))
                                  : nlohmann::json(nullptr);
    D_json[name] = component;
  };
  add_component("xx", msd_xx, true, "nonaffine_displacement");
  add_component("yy", msd_yy, true, "position y (unwrapped)");
  add_component("zz", msd_zz, true, "position z (unwrapped)");
  add_component("xz", msd_xz, false, "nonaffine_displacement x position z");

  const auto lag_json = [&](std::size_t lag) {
    const double time = static_cast<double>(lag) * dt;
    return nlohmann::json{
        {"frames", lag}, {"time", time}, {"strain", time * gdot}, {"rescaled", time * sqrt_T / d}};
  };

  HomogeneousDiffusion result;
  nlohmann::json& s = result.summary;
  s = provenance(trajectory);
  s["frames"] = trajectory.frames();
  s["frame_interval"] = dt;
  s["window_time"] = trajectory.window_time();
  s["window_strain"] = trajectory.window_time() * gdot;
  s["T"] = T;
  s["T_ci95"] = ci95_of_blocks(T_blocks);
  s["T_over_gdot2_d2"] = T / (gdot * d * gdot * d);
  const Eigen::Matrix3d& sigma = stress.sigma;
  s["pressure"] = stress.pressure;
  s["pressure_ci95"] = ci95_of_blocks(stress.pressure_blocks);
  s["sigma"] = {{"xx", sigma(0, 0)}, {"yy", sigma(1, 1)}, {"zz", sigma(2, 2)}, {"xz", sigma(0, 2)}};
  s["mu"] = stress.mu;
  s["mu_ci95"] = ci95_of_blocks(stress.mu_blocks);
  s["pressure_kinetic_fraction"] = stress.kinetic_fraction;
  s["inertial_number"] = gdot * d / std::sqrt(stress.pressure / rho);
  s["D"] = D_json;
  {
    std::optional<Trajectory> fine;
    if (!options.velocity_frames.empty()) fine.emplace(options.velocity_frames);
    s["green_kubo"] = cell_green_kubo(trajectory, velocities, fine ? &*fine : nullptr, window.lag_min,
                                      window.lag_max, window.stride, blocks, D_json);
  }
  s["fit_window"] = {{"rule", window_rule},
                     {"form",
                      "D from msd = 2 D lag over the fitted lags (least squares through the "
                      "origin, the paper's Eq. 2); intercept_form: msd = a + 2 D lag; alpha: "
                      "log-log slope over the same lags"},
                     {"tau_min", options.tau_min},
                     {"tau_max", options.tau_max},
                     {"max_fit_lags", options.max_fit_lags},
                     {"stride", window.stride},
                     {"lag_min", lag_json(window.lag_min)},
                     {"lag_max", lag_json(window.lag_max)},
                     {"n_lags", fit_rows.size()}};
  s["statistics"] = {
      {"method",
       "B contiguous non-overlapping blocks of frames; per block: frame means (T, pressure, mu "
       "as a ratio of block means) and MSDs from the intervals inside the block, fitted like "
       "the whole window; ci95 = t_{B-1,0.975} sd_blocks / sqrt(B)"},
      {"blocks", B},
      {"block_intervals", intervals / B},
      {"student_t", t_quantile}};

  result.msd.reserve(lags.size());
  for (std::size_t row = 0; row < lags.size(); ++row) {
    const double time = static_cast<double>(lags[row]) * dt;
    result.msd.push_back({time, time * gdot, time * sqrt_T / d, msd_xx.mean[row], msd_yy.mean[row],
                          msd_zz.mean[row], msd_xz.mean[row], msd_xx.origins[row]});
  }
  return result;
}

void write_msd_table(std::ostream& out, const std::vector<MsdRow>& rows,
                     const std::string& trajectory_path) {
  out << "# granular-analysis diffusion " << GRANULAR_VERSION << ": whole-cell displacement "
      << "moments of " << trajectory_path << "\n"
      << "# msd_xx from the non-affine streamwise displacement; rescaled_lag = lag_time sqrt(T)/d\n"
      << "# lag_time lag_strain rescaled_lag msd_xx msd_yy msd_zz msd_xz origins\n";
  for (const MsdRow& row : rows)
    out << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {}\n", row.lag_time,
                       row.lag_strain, row.rescaled_lag, row.xx, row.yy, row.zz, row.xz,
                       row.origins);
}

}  // namespace granular_analysis
