#include "granular_analysis/homogeneous/layer_control.hpp"
#include "granular_analysis/core/provenance.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/homogeneous/diffusion.hpp"
#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/fit.hpp"
#include "granular_analysis/core/msd.hpp"
#include "granular_analysis/core/output.hpp"
#include "granular_analysis/concave/profiles.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis {

namespace {


// x in the Lees-Edwards frame is wrapped into [0, Lx): made continuous frame to frame by the
// nearest periodic image of each step. A crossing of the z boundary also shifts x (by the
// Lees-Edwards offset), but it ends the particle's piece, so the shift never enters a
// displacement.
FrameSeries continuous_x(const FrameSeries& x, double Lx) {
  FrameSeries out = x;
  for (Eigen::Index f = 1; f < x.rows(); ++f)
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      out(f, i) = out(f - 1, i) + std::remainder(x(f, i) - x(f - 1, i), Lx);
  return out;
}

// One fitted MSD component as written in layer_control.json.
nlohmann::json component_json(const MsdFit& fit, std::size_t blocks) {
  const auto ci = [&](const std::vector<double>& v) {
    return v.size() == blocks ? nlohmann::json(ci95_of_blocks(v)) : nlohmann::json(nullptr);
  };
  return {{"D", {{"value", fit.D}, {"ci95", ci(fit.D_blocks)}}},
          {"alpha", {{"value", fit.alpha}, {"ci95", ci(fit.alpha_blocks)}}},
          {"intercept_form",
           {{"value", fit.D_intercept_form}, {"ci95", ci(fit.D_intercept_form_blocks)}}}};
}

nlohmann::json difference_json(const nlohmann::json& layer, const nlohmann::json& whole) {
  const double D = layer["D"]["value"].get<double>() - whole["D"]["value"].get<double>();
  const double D_ci =
      std::hypot(layer["D"]["ci95"].get<double>(), whole["D"]["ci95"].get<double>());
  const double alpha =
      layer["alpha"]["value"].get<double>() - whole["alpha"]["value"].get<double>();
  const double reference = whole["D"]["value"].get<double>();
  return {{"D", {{"value", D}, {"ci95", D_ci}}},
          {"D_relative", {{"value", D / reference}, {"ci95", D_ci / reference}}},
          {"alpha", alpha}};
}

// The homogeneous cell's height cut into layers of thickness h (no wall layers).
LayerGeometry control_layer_geometry(const Trajectory& trajectory, double h) {
  const Eigen::Vector3d& box = trajectory.box();
  const double layers_real = std::round(box.z() / h);
  if (layers_real < 2.0 || std::abs(layers_real * h - box.z()) > 1e-9 * box.z())
    throw InputError(trajectory.path(),
                     fmt::format("layer thickness {} does not divide Lz = {}", h, box.z()));
  LayerGeometry geometry;
  geometry.Lx = box.x();
  geometry.Ly = box.y();
  geometry.Lz = box.z();
  geometry.h = h;
  geometry.count = static_cast<std::size_t>(layers_real);
  geometry.z0 = box.z() / 2.0;
  return geometry;
}

// Heights wrapped into the cell [0, Lz).
FrameSeries wrapped_heights(const FrameSeries& z, double Lz) {
  FrameSeries z_cell = z;
  for (Eigen::Index f = 0; f < z.rows(); ++f)
    for (Eigen::Index i = 0; i < z.cols(); ++i) z_cell(f, i) = wrap(z(f, i), Lz);
  return z_cell;
}

// Layer means of v_x (lab frame, the wrapped image's velocity) per frame and over the window,
// as the mean-flow profiles of the layer pieces.
MeanFlow measured_mean_flow(const FrameSeries& z_cell, const FrameSeries& vx,
                            const LayerGeometry& geometry, std::size_t F, double dt) {
  const std::size_t L = geometry.count;
  std::vector<std::vector<double>> layer_u(F, std::vector<double>(L, 0.0));
  std::vector<std::vector<double>> counts(F, std::vector<double>(L, 0.0));
  std::vector<double> u_sum(L, 0.0), n_sum(L, 0.0);
  for (std::size_t f = 0; f < F; ++f) {
    for (Eigen::Index i = 0; i < z_cell.cols(); ++i) {
      const std::size_t l = geometry.index(z_cell(static_cast<Eigen::Index>(f), i));
      layer_u[f][l] += vx(static_cast<Eigen::Index>(f), i);
      counts[f][l] += 1.0;
    }
    for (std::size_t l = 0; l < L; ++l) {
      u_sum[l] += layer_u[f][l];
      n_sum[l] += counts[f][l];
      layer_u[f][l] = counts[f][l] > 0.0 ? layer_u[f][l] / counts[f][l] : std::nan("");
    }
  }
  std::vector<double> u_mean(L);
  for (std::size_t l = 0; l < L; ++l) u_mean[l] = n_sum[l] > 0.0 ? u_sum[l] / n_sum[l] : std::nan("");
  return mean_flow(layer_u, counts, u_mean, geometry, dt);
}

struct ControlLags {
  std::vector<std::size_t> lags;  // frames
  std::string limited_by;
};

// Lags from tau_min while tau <= tau_max, lag <= window/4 and the pooled pieces hold
// min_segments independent segments.
ControlLags control_fit_lags(const Trajectory& trajectory, const LayerTracks& tracks,
                             double frames_per_tau, std::size_t intervals,
                             const LayerControlOptions& options) {
  const std::size_t lag_lo =
      static_cast<std::size_t>(std::max(1.0, std::ceil(options.tau_min * frames_per_tau)));
  const std::size_t lag_hi =
      std::min(static_cast<std::size_t>(std::floor(options.tau_max * frames_per_tau)),
               intervals / min_intervals_per_lag);
  if (lag_hi < lag_lo + min_fit_lags - 1)
    throw InputError(trajectory.path(),
                     fmt::format("window too short for the layer control: lags {} .. {} frames",
                                 lag_lo, lag_hi));
  const std::size_t stride = std::max<std::size_t>(1, (lag_hi - lag_lo + 1) / options.max_lags);
  const std::vector<std::vector<std::size_t>> pieces = layer_pieces(tracks);
  ControlLags result;
  std::vector<std::size_t>& lags = result.lags;
  result.limited_by = "tau_max or window/4";
  for (std::size_t lag = lag_lo; lag <= lag_hi; lag += stride) {
    double segments = 0.0;
    for (const auto& layer_pieces_l : pieces) segments += independent_segments(layer_pieces_l, lag);
    if (segments < static_cast<double>(options.min_segments)) {
      result.limited_by = "independent segments";
      break;
    }
    lags.push_back(lag);
  }
  if (lags.size() < min_fit_lags)
    throw InputError(trajectory.path(),
                     fmt::format("the layer pieces hold {} lag(s) with {} independent segments, "
                                 "{} needed",
                                 lags.size(), options.min_segments, min_fit_lags));
  return result;
}

// The layer-piece sums pooled over the layers: [lag * (B + 1) + slot], slot 0 the window.
std::vector<MsdSums> pooled_layer_sums(const LayerPieceMsd& msd, std::size_t L, std::size_t lags,
                                       std::size_t B) {
  std::vector<MsdSums> pooled(lags * (B + 1));
  for (std::size_t l = 0; l < L; ++l)
    for (std::size_t j = 0; j < lags; ++j)
      for (std::size_t slot = 0; slot <= B; ++slot)
        pooled[j * (B + 1) + slot] += msd.at(l, j, slot);
  return pooled;
}

// The number of leading lags at which every block has pairs.
std::size_t lags_with_pairs_in_every_block(const std::vector<MsdSums>& pooled, std::size_t lags,
                                           std::size_t B) {
  std::size_t fitted = 0;
  while (fitted < lags) {
    bool covered = true;
    for (std::size_t b = 0; b < B; ++b) covered = covered && pooled[fitted * (B + 1) + 1 + b].count > 0.0;
    if (!covered) break;
    ++fitted;
  }
  return fitted;
}

// One pooled layer-piece MSD component fitted over the lags, window and blocks.
nlohmann::json fit_pooled_component(const std::vector<MsdSums>& pooled,
                                    const std::vector<double>& lag_times, std::size_t B,
                                    double MsdSums::*member) {
  std::vector<double> whole;
  std::vector<std::vector<double>> per_block(B);
  for (std::size_t j = 0; j < lag_times.size(); ++j) {
    const MsdSums& all = pooled[j * (B + 1)];
    whole.push_back(all.*member / all.count);
    for (std::size_t b = 0; b < B; ++b) {
      const MsdSums& block = pooled[j * (B + 1) + 1 + b];
      per_block[b].push_back(block.*member / block.count);
    }
  }
  return component_json(fit_msd(lag_times, whole, per_block, true), B);
}

// The whole-cell MSD of one coordinate series fitted over the same lags and blocks.
nlohmann::json fit_whole_cell_component(const FrameSeries& series, const std::vector<std::size_t>& lags,
                                        const std::vector<double>& lag_times,
                                        const FrameBlocks& blocks) {
  const DisplacementCorrelation c = displacement_correlation(series, series, lags, blocks);
  std::vector<std::size_t> rows(lags.size());
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  return component_json(fit_component(c, rows, lag_times, true), blocks.count());
}

// Whole cell, with the instantaneous correction: the non-affine displacement minus the
// integral along the path of the frame's measured profile (as for the layer pieces) less the
// imposed one, whole trajectories and every time origin, no layer pieces.
FrameSeries instantaneous_nonaffine(const FrameSeries& nonaffine, const FrameSeries& z_cell,
                                    const MeanFlow& flow, double gdot, double Lz, std::size_t F,
                                    double dt) {
  FrameSeries nonaffine_instantaneous = nonaffine;
  for (Eigen::Index i = 0; i < nonaffine.cols(); ++i) {
    double integral = 0.0, previous = 0.0;
    for (std::size_t f = 0; f < F; ++f) {
      const auto r = static_cast<Eigen::Index>(f);
      const double zc = z_cell(r, i);
      const double deviation = flow.instantaneous[f](zc) - gdot * (zc - Lz / 2.0);
      if (f > 0) integral += dt * (previous + deviation) / 2.0;
      previous = deviation;
      nonaffine_instantaneous(r, i) -= integral;
    }
  }
  return nonaffine_instantaneous;
}

// The whole-cell fits (x from the non-affine displacement, without and with the instantaneous
// correction; y), the pooled layer-piece fits and their differences.
void add_control_fits(nlohmann::json& s, const FrameSeries& nonaffine,
                      const FrameSeries& nonaffine_instantaneous, const FrameSeries& y,
                      const std::vector<MsdSums>& pooled, const std::vector<std::size_t>& lags,
                      const std::vector<double>& lag_times, const FrameBlocks& blocks) {
  const std::size_t B = blocks.count();
  const nlohmann::json whole_xx = fit_whole_cell_component(nonaffine, lags, lag_times, blocks);
  const nlohmann::json whole_xx_instantaneous =
      fit_whole_cell_component(nonaffine_instantaneous, lags, lag_times, blocks);
  const nlohmann::json whole_yy = fit_whole_cell_component(y, lags, lag_times, blocks);
  s["whole_cell"] = {
      {"xx", whole_xx}, {"xx_instantaneous", whole_xx_instantaneous}, {"yy", whole_yy}};
  nlohmann::json layer = nlohmann::json::object();
  nlohmann::json difference = nlohmann::json::object();
  for (const auto& [name, member] :
       {std::pair{"xx_instantaneous", &MsdSums::xx_instantaneous},
        std::pair{"xx_time_averaged", &MsdSums::xx_time_averaged},
        std::pair{"xx_plug", &MsdSums::xx_plug}, std::pair{"yy", &MsdSums::yy}}) {
    layer[name] = fit_pooled_component(pooled, lag_times, B, member);
    // Each layer measurement against the whole-cell one with the same mean flow removed.
    const std::string key = name;
    difference[name] = difference_json(
        layer[name], key == "yy" ? whole_yy
                                 : (key == "xx_instantaneous" ? whole_xx_instantaneous : whole_xx));
  }
  s["layer_pieces"] = layer;
  s["difference"] = difference;
}

// The pooled layer-piece MSD at every fitted lag, window and blocks: layer_control_msd.dat,
// from which the like-for-like reference of the concave layers is refitted over any window of
// rescaled lags (granular-analysis scaling; its columns in analysis/README.md).
void write_lag_table(const std::filesystem::path& file, const std::vector<MsdSums>& pooled,
                     const std::vector<std::size_t>& lags, const std::vector<double>& lag_times,
                     std::size_t B, double T, double gdot) {
  write_atomically(file, [&](std::ostream& o) {
    o << fmt::format("# granular-analysis layer-control: pooled layer-piece MSD per lag (B = {} blocks), "
                     "T = {:.10g}, shear_rate = {:.10g}\n",
                     B, T, gdot);
    o << "# lag_frames lag_time tau pairs  xx_instantaneous: window block_1..block_B  "
         "xx_time_averaged: window blocks  yy: window blocks\n";
    for (std::size_t j = 0; j < lags.size(); ++j) {
      const MsdSums& all = pooled[j * (B + 1)];
      o << fmt::format("{} {:.10g} {:.10g} {:.0f}", lags[j], lag_times[j], lag_times[j] * std::sqrt(T) / d,
                       all.count);
      for (double MsdSums::*member : {&MsdSums::xx_instantaneous, &MsdSums::xx_time_averaged, &MsdSums::yy})
        for (std::size_t slot = 0; slot <= B; ++slot) {
          const MsdSums& sums = pooled[j * (B + 1) + slot];
          o << fmt::format(" {:.10g}", sums.*member / sums.count);
        }
      o << '\n';
    }
  });
}

constexpr const char* layer_control_definition =
    "whole_cell: every particle and time origin, x from nonaffine_displacement (the engine's "
    "integral of v_x - gdot (z - Lz/2) at every step: the time-averaged profile, known "
    "exactly); whole_cell.xx_instantaneous: the same minus the integral along the path of the "
    "frame's measured profile less the imposed one; layer_pieces: the concave flow's "
    "layer-piece MSD (pieces inside 1 d layers of the wrapped height, ended at a crossing of "
    "the periodic boundary; mean-flow profiles from the measured layer means of v_x, "
    "interpolated at each particle's height and integrated along its path), pooled over the "
    "layers; difference: layer_pieces - whole_cell with the same mean flow removed "
    "(xx_instantaneous against whole_cell.xx_instantaneous, xx_time_averaged and xx_plug "
    "against whole_cell.xx, yy against whole_cell.yy), ci95 combined in quadrature (the two "
    "share the trajectory, so the combined interval is conservative)";

}  // namespace

nlohmann::json analyse_layer_control(const Trajectory& trajectory,
                                     const LayerControlOptions& options) {
  const RunInfo& run = trajectory.parameters();
  if (run.flow != "homogeneous_shear")
    throw InputError(trajectory.path(),
                     fmt::format("the layer control needs a homogeneous-shear trajectory, this "
                                 "is \"{}\"",
                                 run.flow));
  const Eigen::Vector3d& box = trajectory.box();
  const double h = options.layer_thickness;
  const LayerGeometry geometry = control_layer_geometry(trajectory, h);
  const std::size_t L = geometry.count;

  const std::size_t F = trajectory.frames();
  const std::size_t intervals = F - 1;
  const double dt = trajectory.frame_interval();
  const double gdot = run.shear_rate;
  const double T = mean(granular_temperature(trajectory));
  if (!(T > 0.0)) throw InputError(trajectory.path(), "granular temperature is zero");
  const double frames_per_tau = d / (dt * std::sqrt(T));

  const FrameSeries x = continuous_x(trajectory.vector_component("position", 0), box.x());
  const FrameSeries y = trajectory.vector_component("position", 1);
  const FrameSeries z = trajectory.vector_component("position", 2);
  const FrameSeries vx = trajectory.vector_component("velocity", 0);
  const FrameSeries z_cell = wrapped_heights(z, box.z());
  const LayerTracks tracks = periodic_tracks(z, h, L);
  const MeanFlow flow = measured_mean_flow(z_cell, vx, geometry, F, dt);

  ControlLags fit_lags = control_fit_lags(trajectory, tracks, frames_per_tau, intervals, options);
  std::vector<std::size_t>& lags = fit_lags.lags;
  const std::size_t B = std::min(options.max_blocks, intervals / lags.back());
  if (B < 2) throw InputError(trajectory.path(), "window too short for two blocks");
  const FrameBlocks blocks = split_frames(F, B);

  const LayerPieceMsd msd = layer_piece_msd(x, y, z_cell, tracks, flow, dt, lags, blocks);
  // Pooled over the layers; the fit ends at the first lag some block lacks.
  const std::vector<MsdSums> pooled = pooled_layer_sums(msd, L, lags.size(), B);
  const std::size_t fitted = lags_with_pairs_in_every_block(pooled, lags.size(), B);
  if (fitted < min_fit_lags)
    throw InputError(trajectory.path(), "fewer than 3 lags have pairs in every block");
  lags.resize(fitted);

  std::vector<double> lag_times;
  for (const std::size_t lag : lags) lag_times.push_back(static_cast<double>(lag) * dt);
  const FrameSeries nonaffine = trajectory.scalar_series("nonaffine_displacement");
  const FrameSeries nonaffine_instantaneous =
      instantaneous_nonaffine(nonaffine, z_cell, flow, gdot, box.z(), F, dt);

  nlohmann::json s = provenance(trajectory);
  s["T"] = T;
  add_control_fits(s, nonaffine, nonaffine_instantaneous, y, pooled, lags, lag_times, blocks);
  if (!options.lag_table.empty()) {
    write_lag_table(options.lag_table, pooled, lags, lag_times, B, T, gdot);
    s["lag_table"] = options.lag_table.filename().string();
  }
  std::size_t n_pieces = 0;
  for (const std::size_t p : msd.pieces) n_pieces += p;
  s["fit"] = {
      {"lags_frames", lags},
      {"tau_first", lag_times.front() * std::sqrt(T) / d},
      {"tau_last", lag_times.back() * std::sqrt(T) / d},
      {"strain_last", lag_times.back() * gdot},
      {"limited_by", fit_lags.limited_by},
      {"blocks", B},
      {"layers", L},
      {"layer_thickness", h},
      {"pieces", n_pieces},
      {"form", "D from msd = 2 D lag (through the origin); alpha: log-log slope; the same lags "
               "and blocks for the whole cell and the pooled layer pieces"}};
  s["definition"] = layer_control_definition;
  return s;
}

}  // namespace granular_analysis
