#include "granular_analysis/concave/concave_diffusion.hpp"
#include "granular_analysis/core/provenance.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <stdexcept>

#include "granular_analysis/core/error.hpp"
#include "granular_analysis/core/fit.hpp"
#include <array>
#include <optional>

#include "granular_analysis/concave/eddies.hpp"
#include "granular_analysis/concave/layer_green_kubo.hpp"
#include "granular_analysis/concave/layer_fluctuation.hpp"

namespace granular_analysis {

namespace {


// The 95% half-width of per-block values, NaN unless every block has one.
double ci95_or_nan(const std::vector<double>& values, std::size_t blocks) {
  return values.size() == blocks ? ci95_of_finite_blocks(values) : nan;
}

// Calls piece(start, end, label) for every maximal run start..end (inclusive) of equal labels.
template <typename Labels, typename Piece>
void for_each_piece(const Labels& label, std::size_t frames, Piece&& piece) {
  std::size_t start = 0;
  while (start < frames) {
    std::size_t end = start;
    while (end + 1 < frames && label(end + 1) == label(start)) ++end;
    piece(start, end, label(start));
    start = end + 1;
  }
}

// The MSD component of every sum, with how it is written in diffusion.json.
struct Component {
  const char* name;
  double MsdSums::*member;
  bool diagonal;
  const char* source;
};

const std::vector<Component>& components() {
  static const std::vector<Component> list = {
      {"xx_instantaneous", &MsdSums::xx_instantaneous, true,
       "position x (unwrapped) minus the integral along the particle's path of the frame's "
       "mean-flow profile at its own height (layer means of the frame, linear between layer "
       "centres; trapezoid rule between frames)"},
      {"xx_time_averaged", &MsdSums::xx_time_averaged, true,
       "position x (unwrapped) minus the integral along the particle's path of the window's "
       "mean-flow profile at its own height (linear between layer centres)"},
      {"xx_plug", &MsdSums::xx_plug, true,
       "diagnostic: position x minus the integral of the frame's mean v_x of the particle's "
       "layer, whatever its height in the layer (keeps the shear inside the layer)"},
      {"yy", &MsdSums::yy, true, "position y (unwrapped)"},
      {"xy", &MsdSums::xy, false, "instantaneous-corrected x times y displacement"}};
  return list;
}

// Which lags a layer fits and why the window ends where it does.
struct LayerWindow {
  bool eligible = false;
  std::string reason;  // when not eligible or too few lags
  std::size_t lag_lo = 0;  // frames, from tau_min
  std::size_t lag_hi = 0;  // frames, from tau_max and window/4
  std::vector<std::size_t> rows;  // indices into the lag list
  std::string limited_by;
};

// Candidate lag ranges per layer from the rescaled-lag range and window/4. `lag_needed` is the
// largest candidate lag of any layer (0 if none).
std::vector<LayerWindow> candidate_windows(const Profile& profile, const LayerGeometry& geometry,
                                           double dt, std::size_t intervals,
                                           const ConcaveDiffusionOptions& options,
                                           std::size_t& lag_needed, std::string& sparse_reason) {
  std::vector<LayerWindow> windows(geometry.count);
  lag_needed = 0;
  for (std::size_t l = 0; l < geometry.count; ++l) {
    LayerWindow& w = windows[l];
    if (geometry.wall(l)) {
      w.reason = "wall layer";
      continue;
    }
    const double T = profile.T[l];
    if (!(profile.population[l] > 0.0) || !(T > 0.0)) {
      w.reason = "no flowing particles or no temperature";
      continue;
    }
    const double frames_per_tau = d / (dt * std::sqrt(T));
    const double lo = std::max(1.0, std::ceil(options.tau_min * frames_per_tau));
    const double hi_tau = std::floor(options.tau_max * frames_per_tau);
    const double hi_window = static_cast<double>(intervals / min_intervals_per_lag);
    if (hi_tau - lo + 1.0 < static_cast<double>(min_fit_lags)) {
      w.reason = fmt::format(
          "frames too sparse: the frame interval {:.4g} is {:.4g} in rescaled lag, fewer than "
          "{} lags in {} <= tau <= {}",
          dt, dt * std::sqrt(T) / d, min_fit_lags, options.tau_min, options.tau_max);
      sparse_reason = w.reason;
      continue;
    }
    if (hi_window - lo + 1.0 < static_cast<double>(min_fit_lags)) {
      w.reason = fmt::format(
          "window too short: tau = {} is {:.0f} frames, {} lags need a window of {:.4g} time "
          "units, it is {:.4g}",
          options.tau_min, lo, min_fit_lags,
          static_cast<double>(min_intervals_per_lag) * (lo + min_fit_lags - 1) * dt,
          static_cast<double>(intervals) * dt);
      sparse_reason = w.reason;
      continue;
    }
    w.eligible = true;
    w.lag_lo = static_cast<std::size_t>(lo);
    w.lag_hi = static_cast<std::size_t>(std::min(hi_tau, hi_window));
    w.limited_by = hi_tau <= hi_window ? "tau_max" : "window/4";
    lag_needed = std::max(lag_needed, w.lag_hi);
  }
  return windows;
}

// Fit lags from the whole-window pieces: from tau_min upwards while tau <= tau_max,
// lag <= window/4 and the layer holds min_segments independent segments. Returns the longest
// fitted lag of any layer (0 if none); `statistics_reason` says why the last layer failed.
std::size_t select_fit_lags(std::vector<LayerWindow>& windows,
                            const std::vector<std::vector<std::size_t>>& pieces,
                            const std::vector<std::size_t>& lags, std::size_t min_segments,
                            std::string& statistics_reason) {
  std::size_t lag_fit_max = 0;
  for (std::size_t l = 0; l < windows.size(); ++l) {
    LayerWindow& w = windows[l];
    if (!w.eligible) continue;
    for (std::size_t j = 0; j < lags.size(); ++j) {
      if (lags[j] < w.lag_lo) continue;
      if (lags[j] > w.lag_hi) break;
      const double segments = independent_segments(pieces[l], lags[j]);
      if (segments < static_cast<double>(min_segments)) {
        w.limited_by = "independent segments";
        if (w.rows.empty())
          w.reason = fmt::format("{} independent segments of lag {} frames (tau >= the fit "
                                 "minimum), {} needed",
                                 segments, lags[j], min_segments);
        break;
      }
      w.rows.push_back(j);
    }
    if (w.rows.size() < min_fit_lags) {
      if (w.reason.empty())
        w.reason = fmt::format("{} lag(s) with at least {} independent segments, {} needed",
                               w.rows.size(), min_segments, min_fit_lags);
      statistics_reason = w.reason;
      continue;
    }
    lag_fit_max = std::max(lag_fit_max, lags[w.rows.back()]);
  }
  return lag_fit_max;
}

// Every block must hold pairs at every fitted lag: the rows end at the first lag some block
// lacks.
void keep_covered_lags(LayerWindow& w, const LayerPieceMsd& msd, std::size_t layer) {
  if (!w.eligible || w.rows.size() < min_fit_lags) return;
  std::size_t keep = 0;
  while (keep < w.rows.size()) {
    bool covered = true;
    for (std::size_t b = 0; b < msd.blocks; ++b)
      covered = covered && msd.at(layer, w.rows[keep], 1 + b).count > 0.0;
    if (!covered) break;
    ++keep;
  }
  if (keep < w.rows.size()) {
    w.rows.resize(keep);
    w.limited_by = "block coverage";
    if (keep < min_fit_lags)
      w.reason = fmt::format("{} lag(s) with pairs in every block, {} needed", keep, min_fit_lags);
  }
}

// Per component name, the D of every block of one layer (for the mean over layers).
using BlockValues = std::map<std::string, std::vector<double>>;

// The fitted diffusivities of one layer, every component (diffusion.json "D").
nlohmann::json layer_D_json(const LayerPieceMsd& msd, std::size_t l, const LayerWindow& w,
                            const std::vector<std::size_t>& lags, double dt, const Profile& profile,
                            const std::vector<Profile>& block_profiles, BlockValues& blocks_out) {
  const std::size_t B = msd.blocks;
  const double T = profile.T[l];
  const double gdot = profile.shear_rate[l];
  std::vector<double> lag_times;
  for (const std::size_t j : w.rows) lag_times.push_back(static_cast<double>(lags[j]) * dt);
  nlohmann::json D = nlohmann::json::object();
  for (const Component& component : components()) {
    std::vector<double> whole;
    std::vector<std::vector<double>> per_block(B);
    for (const std::size_t j : w.rows) {
      const MsdSums& sums = msd.at(l, j, 0);
      whole.push_back(sums.*(component.member) / sums.count);
      for (std::size_t b = 0; b < B; ++b) {
        const MsdSums& block = msd.at(l, j, 1 + b);
        per_block[b].push_back(block.*(component.member) / block.count);
      }
    }
    const MsdFit fit = fit_msd(lag_times, whole, per_block, component.diagonal);
    blocks_out[component.name] = fit.D_blocks;
    const double ci95 = ci95_or_nan(fit.D_blocks, B);
    std::vector<double> over_gdot(B), over_sqrtT(B);
    for (std::size_t b = 0; b < B; ++b) {
      over_gdot[b] = fit.D_blocks[b] / (std::abs(block_profiles[b].shear_rate[l]) * d * d);
      over_sqrtT[b] = fit.D_blocks[b] / (d * std::sqrt(block_profiles[b].T[l]));
    }
    nlohmann::json c = {
        {"value", fit.D},
        {"ci95", finite_or_null(ci95)},
        {"intercept_form",
         {{"value", fit.D_intercept_form},
          {"ci95", finite_or_null(ci95_or_nan(fit.D_intercept_form_blocks, B))},
          {"intercept", fit.intercept}}},
        {"source", component.source},
        {"D_over_gdot_d2", estimate(fit.D / (std::abs(gdot) * d * d), ci95_or_nan(over_gdot, B))},
        {"D_over_d_sqrtT", estimate(fit.D / (d * std::sqrt(T)), ci95_or_nan(over_sqrtT, B))}};
    c["alpha"] = component.diagonal ? finite_or_null(fit.alpha) : nlohmann::json(nullptr);
    c["alpha_ci95"] = component.diagonal ? finite_or_null(ci95_or_nan(fit.alpha_blocks, B))
                                         : nlohmann::json(nullptr);
    D[component.name] = c;
  }
  return D;
}

// The layer-mean fluctuation of layer l (layer_fluctuation.hpp) and, for a fitted layer, the
// difference of its two streamwise diffusivities it predicts against the measured one, and the
// alpha_xx it predicts for the time-averaged correction (diffusion.json "layer_mean_fluctuation").
nlohmann::json layer_fluctuation_json(const std::vector<std::vector<double>>& layer_u,
                                      const std::vector<std::vector<double>>& counts, double u_mean,
                                      std::size_t l, const LayerPieceMsd& msd, const LayerWindow& w,
                                      bool fitted, const std::vector<std::size_t>& lags, double dt,
                                      const FrameBlocks& blocks, const BlockValues& D_blocks,
                                      const nlohmann::json& D, double gdot_global) {
  if (!std::isfinite(u_mean)) return nullptr;
  const std::size_t F = layer_u.size(), B = blocks.count();
  std::vector<double> delta_u(F, 0.0);
  for (std::size_t f = 0; f < F; ++f)
    if (has_instantaneous_mean(counts[f][l], layer_u[f][l])) delta_u[f] = layer_u[f][l] - u_mean;
  std::vector<std::size_t> fit_lags;
  std::vector<double> lag_times;
  if (fitted)
    for (const std::size_t j : w.rows) {
      fit_lags.push_back(lags[j]);
      lag_times.push_back(static_cast<double>(lags[j]) * dt);
    }
  const LayerFluctuation fl = layer_fluctuation(delta_u, dt, fit_lags, blocks, (F - 1) / min_intervals_per_lag);
  nlohmann::json out = {
      {"variance", estimate(fl.variance, ci95_or_nan(fl.variance_blocks, B))},
      {"rms", finite_or_null(std::sqrt(fl.variance))},
      {"correlation_time", finite_or_null(fl.correlation_time)},
      {"correlation_strain", finite_or_null(fl.correlation_time * gdot_global)}};
  if (!fitted) return out;
  const MsdFit predicted = fit_msd(lag_times, fl.msd_difference, fl.msd_difference_blocks, false);
  const auto& ta = D_blocks.at("xx_time_averaged");
  const auto& inst = D_blocks.at("xx_instantaneous");
  std::vector<double> measured_blocks(B), residual_blocks(B);
  for (std::size_t b = 0; b < B; ++b) {
    measured_blocks[b] = ta[b] - inst[b];
    residual_blocks[b] = measured_blocks[b] - predicted.D_blocks[b];
  }
  const double measured =
      D["xx_time_averaged"]["value"].get<double>() - D["xx_instantaneous"]["value"].get<double>();
  // The time-averaged MSD as the instantaneous one plus the predicted difference.
  std::vector<double> sum_whole;
  std::vector<std::vector<double>> sum_blocks(B);
  for (std::size_t r = 0; r < w.rows.size(); ++r) {
    const MsdSums& whole = msd.at(l, w.rows[r], 0);
    sum_whole.push_back(whole.xx_instantaneous / whole.count + fl.msd_difference[r]);
    for (std::size_t b = 0; b < B; ++b) {
      const MsdSums& s = msd.at(l, w.rows[r], 1 + b);
      sum_blocks[b].push_back(s.xx_instantaneous / s.count + fl.msd_difference_blocks[b][r]);
    }
  }
  const MsdFit with_difference = fit_msd(lag_times, sum_whole, sum_blocks, true);
  out["D_xx_excess"] = {
      {"measured", estimate(measured, ci95_or_nan(measured_blocks, B))},
      {"predicted", estimate(predicted.D, ci95_or_nan(predicted.D_blocks, B))},
      {"measured_minus_predicted", estimate(measured - predicted.D, ci95_or_nan(residual_blocks, B))}};
  out["alpha_xx_time_averaged_predicted"] =
      estimate(with_difference.alpha, ci95_or_nan(with_difference.alpha_blocks, B));
  return out;
}

nlohmann::json lag_json(std::size_t lag, double dt, double T, double gdot_global) {
  const double time = static_cast<double>(lag) * dt;
  return {{"frames", lag},
          {"time", time},
          {"strain", time * gdot_global},
          {"rescaled", time * std::sqrt(T) / d}};
}

// Why a layer is left out of the scalings (empty if it is used).
std::string scaling_exclusion(const LayerGeometry& geometry, std::size_t l, const LayerWindow& w,
                              bool fitted, const nlohmann::json& D, double max_relative_ci) {
  const std::size_t L = geometry.count;
  if (geometry.wall(l)) return "wall layer";
  if ((l > 0 && geometry.wall(l - 1)) || (l + 1 < L && geometry.wall(l + 1)))
    return "adjacent to a wall layer";
  if (!fitted) return w.reason.empty() ? "not fitted" : w.reason;
  const double value = D["yy"]["value"].get<double>();
  const double ci = D["yy"]["ci95"].is_number() ? D["yy"]["ci95"].get<double>() : nan;
  if (!(ci / std::abs(value) < max_relative_ci))
    return fmt::format("relative ci95 of D_yy {:.3g} >= {}", ci / std::abs(value),
                       max_relative_ci);
  return {};
}

}  // namespace

LayerProfileInterpolation::LayerProfileInterpolation(const std::vector<double>& values,
                                                     const LayerGeometry& geometry)
    : h_(geometry.h) {
  const std::size_t L = values.size();
  if (L != geometry.count)
    throw std::invalid_argument("LayerProfileInterpolation: one value per layer needed");
  const auto has = [&](std::size_t l) { return l < L && std::isfinite(values[l]); };
  centre_value_.assign(L, nan);
  anchor_z_.assign(L, nan);
  slope_below_.assign(L, 0.0);
  slope_above_.assign(L, 0.0);
  anchor_.assign(L, L);
  for (std::size_t l = 0; l < L; ++l) {
    if (!has(l)) continue;
    const bool below = l > 0 && has(l - 1);
    const bool above = has(l + 1);
    const double s_below = below ? (values[l] - values[l - 1]) / h_ : nan;
    const double s_above = above ? (values[l + 1] - values[l]) / h_ : nan;
    slope_below_[l] = below ? s_below : (above ? s_above : 0.0);
    slope_above_[l] = above ? s_above : (below ? s_below : 0.0);
    centre_value_[l] = values[l];
    anchor_z_[l] = geometry.centre(l);
    anchor_[l] = l;
  }
  // A layer without a value takes the extension of the nearest layer with one (the lower on a
  // tie).
  for (std::size_t l = 0; l < L; ++l) {
    if (anchor_[l] == l) continue;
    std::size_t best = L;
    for (std::size_t k = 0; k < L; ++k) {
      if (!has(k)) continue;
      const auto distance = [&](std::size_t a) { return a > l ? a - l : l - a; };
      if (best == L || distance(k) < distance(best)) best = k;
    }
    if (best == L) throw std::invalid_argument("LayerProfileInterpolation: no layer has a value");
    anchor_[l] = best;
    centre_value_[l] = values[best];
    anchor_z_[l] = geometry.centre(best);
    slope_below_[l] = slope_below_[best];
    slope_above_[l] = slope_above_[best];
  }
}

double LayerProfileInterpolation::operator()(double z) const {
  const auto L = static_cast<double>(centre_value_.size());
  const double f = std::floor(z / h_);
  const std::size_t l = f > 0.0 ? static_cast<std::size_t>(std::min(f, L - 1.0)) : 0;
  const double dz = z - anchor_z_[l];
  return centre_value_[l] + (dz >= 0.0 ? slope_above_[l] : slope_below_[l]) * dz;
}

MeanFlow mean_flow(const std::vector<std::vector<double>>& layer_u,
                   const std::vector<std::vector<double>>& counts,
                   const std::vector<double>& u_mean, const LayerGeometry& geometry,
                   double frame_interval) {
  MeanFlow flow;
  flow.time_averaged = LayerProfileInterpolation(u_mean, geometry);
  flow.instantaneous.reserve(layer_u.size());
  std::vector<double> values(geometry.count);
  for (std::size_t f = 0; f < layer_u.size(); ++f) {
    for (std::size_t l = 0; l < geometry.count; ++l)
      values[l] = has_instantaneous_mean(counts[f][l], layer_u[f][l]) ? layer_u[f][l] : u_mean[l];
    flow.instantaneous.emplace_back(values, geometry);
  }
  flow.plug_advection = advection_integral(layer_u, u_mean, frame_interval);
  return flow;
}

LayerTracks concave_tracks(const FrameSeries& z, const std::vector<bool>& flowing,
                           const LayerGeometry& geometry) {
  LayerTracks tracks;
  tracks.layers = geometry.count;
  tracks.counted = flowing;
  tracks.label.resize(z.rows(), z.cols());
  for (Eigen::Index f = 0; f < z.rows(); ++f)
    for (Eigen::Index i = 0; i < z.cols(); ++i)
      tracks.label(f, i) = static_cast<std::int64_t>(geometry.index(z(f, i)));
  return tracks;
}

LayerTracks periodic_tracks(const FrameSeries& z, double h, std::size_t layers) {
  LayerTracks tracks;
  tracks.layers = layers;
  tracks.counted.assign(static_cast<std::size_t>(z.cols()), true);
  tracks.label.resize(z.rows(), z.cols());
  for (Eigen::Index f = 0; f < z.rows(); ++f)
    for (Eigen::Index i = 0; i < z.cols(); ++i)
      tracks.label(f, i) = static_cast<std::int64_t>(std::floor(z(f, i) / h));
  return tracks;
}

std::vector<std::vector<std::size_t>> layer_pieces(const LayerTracks& tracks) {
  std::vector<std::vector<std::size_t>> lengths(tracks.layers);
  const auto F = static_cast<std::size_t>(tracks.label.rows());
  for (Eigen::Index i = 0; i < tracks.label.cols(); ++i) {
    if (!tracks.counted[static_cast<std::size_t>(i)]) continue;
    const auto label = [&](std::size_t f) { return tracks.label(static_cast<Eigen::Index>(f), i); };
    for_each_piece(label, F, [&](std::size_t start, std::size_t end, std::int64_t l) {
      if (end > start) lengths[tracks.layer(l)].push_back(end - start + 1);
    });
  }
  return lengths;
}

double independent_segments(const std::vector<std::size_t>& lengths, std::size_t lag) {
  double segments = 0.0;
  for (const std::size_t length : lengths) segments += static_cast<double>((length - 1) / lag);
  return segments;
}

MsdSums& MsdSums::operator+=(const MsdSums& other) {
  count += other.count;
  xx_instantaneous += other.xx_instantaneous;
  xx_time_averaged += other.xx_time_averaged;
  xx_plug += other.xx_plug;
  yy += other.yy;
  xy += other.xy;
  return *this;
}

Eigen::MatrixXd advection_integral(const std::vector<std::vector<double>>& u_instant,
                                   const std::vector<double>& u_mean, double frame_interval) {
  const std::size_t F = u_instant.size();
  const std::size_t L = u_mean.size();
  Eigen::MatrixXd integral = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(F),
                                                   static_cast<Eigen::Index>(L));
  for (std::size_t l = 0; l < L; ++l) {
    const double fallback = std::isfinite(u_mean[l]) ? u_mean[l] : 0.0;
    const auto u = [&](std::size_t f) {
      return std::isfinite(u_instant[f][l]) ? u_instant[f][l] : fallback;
    };
    for (std::size_t f = 1; f < F; ++f)
      integral(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(l)) =
          integral(static_cast<Eigen::Index>(f - 1), static_cast<Eigen::Index>(l)) +
          frame_interval * (u(f - 1) + u(f)) / 2.0;
  }
  return integral;
}

LayerPieceMsd layer_piece_msd(const FrameSeries& x, const FrameSeries& y, const FrameSeries& z,
                              const LayerTracks& tracks, const MeanFlow& flow,
                              double frame_interval, const std::vector<std::size_t>& lags,
                              const FrameBlocks& blocks) {
  const auto F = static_cast<std::size_t>(x.rows());
  const auto N = static_cast<std::size_t>(x.cols());
  const std::size_t L = tracks.layers;
  const std::size_t K = lags.size();
  if (y.rows() != x.rows() || z.rows() != x.rows() || y.cols() != x.cols() ||
      z.cols() != x.cols() || tracks.label.rows() != x.rows() || tracks.label.cols() != x.cols() ||
      tracks.counted.size() != N || flow.instantaneous.size() != F ||
      static_cast<std::size_t>(flow.plug_advection.rows()) != F ||
      static_cast<std::size_t>(flow.plug_advection.cols()) != L)
    throw std::invalid_argument("layer_piece_msd: inconsistent shapes");
  if (!std::ranges::is_sorted(lags) || (K > 0 && (lags.front() == 0 || lags.back() >= F)))
    throw std::invalid_argument("layer_piece_msd: lags must be sorted, within 1 .. F-1");
  if (blocks.edges.back() != F - 1)
    throw std::invalid_argument("layer_piece_msd: blocks do not cover the frames");

  LayerPieceMsd result;
  result.layers = L;
  result.blocks = blocks.count();
  result.lags = lags;
  const std::size_t S = result.blocks + 1;
  result.sums.assign(L * K * S, MsdSums{});
  result.segments.assign(L * K, 0.0);
  result.pieces.assign(L, 0);

  const std::vector<std::size_t> block_of = blocks.interval_blocks();

  // Per particle: displacements, and the two advections integrated along its path.
  std::vector<double> xi(F), yi(F), A_instantaneous(F), A_time_averaged(F);
  for (std::size_t i = 0; i < N; ++i) {
    if (!tracks.counted[i]) continue;
    const auto column = static_cast<Eigen::Index>(i);
    double u_inst_previous = 0.0, u_mean_previous = 0.0;
    for (std::size_t f = 0; f < F; ++f) {
      const auto r = static_cast<Eigen::Index>(f);
      xi[f] = x(r, column);
      yi[f] = y(r, column);
      const double u_inst = flow.instantaneous[f](z(r, column));
      const double u_mean = flow.time_averaged(z(r, column));
      A_instantaneous[f] =
          f == 0 ? 0.0 : A_instantaneous[f - 1] + frame_interval * (u_inst_previous + u_inst) / 2.0;
      A_time_averaged[f] =
          f == 0 ? 0.0 : A_time_averaged[f - 1] + frame_interval * (u_mean_previous + u_mean) / 2.0;
      u_inst_previous = u_inst;
      u_mean_previous = u_mean;
    }
    const auto label = [&](std::size_t f) { return tracks.label(static_cast<Eigen::Index>(f), column); };
    for_each_piece(label, F, [&](std::size_t start, std::size_t end, std::int64_t piece_label) {
      if (end == start) return;
      const std::size_t l = tracks.layer(piece_label);
      const std::size_t length = end - start + 1;
      ++result.pieces[l];
      for (std::size_t j = 0; j < K; ++j)
        result.segments[l * K + j] += static_cast<double>((length - 1) / lags[j]);
      const auto plug = flow.plug_advection.col(static_cast<Eigen::Index>(l));
      for (std::size_t f1 = start; f1 < end; ++f1) {
        const std::size_t b = block_of[f1];
        const std::size_t block_end = blocks.edges[b + 1];
        for (std::size_t j = 0; j < K; ++j) {
          const std::size_t f2 = f1 + lags[j];
          if (f2 > end) break;
          const double dx = xi[f2] - xi[f1];
          const double dx_i = dx - (A_instantaneous[f2] - A_instantaneous[f1]);
          const double dx_ii = dx - (A_time_averaged[f2] - A_time_averaged[f1]);
          const double dx_plug =
              dx - (plug(static_cast<Eigen::Index>(f2)) - plug(static_cast<Eigen::Index>(f1)));
          const double dy = yi[f2] - yi[f1];
          const MsdSums pair{1.0, dx_i * dx_i, dx_ii * dx_ii, dx_plug * dx_plug, dy * dy, dx_i * dy};
          const std::size_t base = (l * K + j) * S;
          result.sums[base] += pair;
          if (f2 <= block_end) result.sums[base + 1 + b] += pair;
        }
      }
    });
  }
  return result;
}

namespace {

// The verdicts of the layer profiles (split, stationarity, global inertial numbers), which
// diffusion.json repeats.
void copy_profile_verdicts(ConcaveDiffusion& result, const Trajectory& trajectory,
                           const LayerSamples& samples, const ProfilesResult& profiles) {
  result.split_into_blocks = profiles.split_into_blocks;
  result.centre_phi = profiles.centre_phi;
  result.stationary = profiles.stationary;
  result.stationarity_summary = profiles.stationarity_summary;
  nlohmann::json& s = result.summary;
  s = provenance(trajectory);
  s["window"] = window_json(trajectory, samples);
  s["split_into_blocks"] = profiles.split_into_blocks;
  s["centre"] = profiles.summary["centre"];
  s["stationary"] = profiles.stationary;
  s["stationarity"] = profiles.summary["stationarity"];
  s["I_global_formula"] = profiles.summary["I_global_formula"];
  s["I_global_measured"] = profiles.summary["I_global_measured"];
}

// The lags (frames) at which the layer MSDs are computed: every stride-th frame up to the
// longest candidate lag of any layer, at most max_lags of them.
struct LagGrid {
  std::size_t stride = 1;
  std::vector<std::size_t> lags;
};

// InputError when no layer has a candidate lag (lag_needed = 0); sparse_reason says why.
LagGrid lag_grid(const Trajectory& trajectory, std::size_t lag_needed,
                 const std::string& sparse_reason, std::size_t max_lags) {
  if (lag_needed == 0)
    throw InputError(trajectory.path(),
                     "no flowing layer has a fit range: " +
                         (sparse_reason.empty() ? std::string("no flowing particles")
                                                : sparse_reason));
  LagGrid grid;
  grid.stride = (lag_needed + max_lags - 1) / max_lags;
  for (std::size_t lag = grid.stride; lag <= lag_needed; lag += grid.stride) grid.lags.push_back(lag);
  return grid;
}

// Positions and velocities of the window frames, and the layer of every flowing particle in each.
struct WindowTracks {
  FrameSeries x, y, z;
  std::array<FrameSeries, 3> v;  // lab-frame velocity components
  LayerTracks tracks;
};

WindowTracks window_tracks(const Trajectory& trajectory, std::size_t n, const LayerGeometry& geometry) {
  // Displacements of the window frames; x and y are unwrapped in the concave flow.
  const auto window_rows = [&](FrameSeries all) -> FrameSeries {
    return all.bottomRows(static_cast<Eigen::Index>(n));
  };
  WindowTracks w;
  w.x = window_rows(trajectory.vector_component("position", 0));
  w.y = window_rows(trajectory.vector_component("position", 1));
  w.z = window_rows(trajectory.vector_component("position", 2));
  for (int c = 0; c < 3; ++c) w.v[static_cast<std::size_t>(c)] = window_rows(trajectory.vector_component("velocity", c));
  const std::vector<std::int64_t> species = trajectory.particle_integers("species");
  std::vector<bool> flowing(species.size());
  for (std::size_t i = 0; i < species.size(); ++i) flowing[i] = species[i] == 0;
  w.tracks = concave_tracks(w.z, flowing, geometry);
  return w;
}

// Flowing particles per window frame and layer.
std::vector<std::vector<double>> flowing_counts(const LayerSamples& samples) {
  const std::size_t n = samples.size();
  const std::size_t L = samples.geometry.count;
  std::vector<std::vector<double>> counts(n, std::vector<double>(L));
  for (std::size_t f = 0; f < n; ++f)
    for (std::size_t l = 0; l < L; ++l) counts[f][l] = samples.frames[f][l].flowing.n;
  return counts;
}

// A layer's profile values and their intervals as written in diffusion.json "layers".
nlohmann::json layer_profile_json(const ProfilesResult& profiles, const LayerGeometry& geometry,
                                  std::size_t l, std::size_t n_pieces) {
  const Profile& profile = profiles.profile;
  nlohmann::json entry = {{"layer", l},
                          {"z", geometry.centre(l)},
                          {"wall", geometry.wall(l)},
                          {"population", finite_or_null(profile.population[l])},
                          {"phi", finite_or_null(profile.phi[l])},
                          {"u", finite_or_null(profile.u[l])},
                          {"T", finite_or_null(profile.T[l])},
                          {"T_window_mean", finite_or_null(profile.T_window_mean[l])},
                          {"shear_rate", finite_or_null(profile.shear_rate[l])},
                          {"pressure", finite_or_null(profile.pressure[l])},
                          {"inertial_number", finite_or_null(profile.inertial_number[l])},
                          {"dgradT_over_T", finite_or_null(profile.dgradT_over_T[l])},
                          {"n_pieces", n_pieces}};
  for (const char* key : {"u", "phi", "T", "shear_rate", "pressure", "inertial_number",
                          "dgradT_over_T"}) {
    for (const ProfileColumn& column : profiles.columns)
      if (column.name == key) entry[std::string(key) + "_ci95"] = finite_or_null(column.ci95[l]);
  }
  return entry;
}

// The lags a layer fitted, in frames, time, strain and rescaled lag (null if not eligible).
nlohmann::json layer_fit_window_json(const LayerWindow& w, const LayerPieceMsd& msd, std::size_t l,
                                     const LagGrid& grid, double dt, double T, double gdot_global,
                                     double tau_max) {
  if (!w.eligible) return nullptr;
  const std::vector<std::size_t>& lags = grid.lags;
  nlohmann::json fw = {{"lag_candidates", {{"frames_min", w.lag_lo}, {"frames_max", w.lag_hi}}},
                       {"n_lags", w.rows.size()},
                       {"limited_by", w.limited_by}};
  if (!w.rows.empty()) {
    fw["lag_min"] = lag_json(lags[w.rows.front()], dt, T, gdot_global);
    fw["lag_max"] = lag_json(lags[w.rows.back()], dt, T, gdot_global);
    const double reached = static_cast<double>(lags[w.rows.back()]) * dt * std::sqrt(T) / d;
    fw["tau_reached"] = reached;
    fw["short_of_tau_max"] =
        reached < tau_max - static_cast<double>(grid.stride) * dt * std::sqrt(T) / d;
    fw["segments_at_lag_max"] = msd.segments[l * lags.size() + w.rows.back()];
    fw["pairs_at_lag_max"] = msd.at(l, w.rows.back(), 0).count;
  }
  return fw;
}

// msd_layers.dat rows of one layer: every lag with pairs.
void append_layer_msd_rows(std::vector<LayerMsdRow>& rows, const LayerPieceMsd& msd, std::size_t l,
                           const LayerGeometry& geometry, const std::vector<std::size_t>& lags,
                           double dt, double T) {
  for (std::size_t j = 0; j < lags.size(); ++j) {
    const MsdSums& sums = msd.at(l, j, 0);
    if (!(sums.count > 0.0)) continue;
    const double time = static_cast<double>(lags[j]) * dt;
    rows.push_back({l, geometry.centre(l), lags[j], time, time * std::sqrt(T) / d,
                    sums.xx_instantaneous / sums.count, sums.xx_time_averaged / sums.count,
                    sums.xx_plug / sums.count, sums.yy / sums.count, sums.xy / sums.count,
                    sums.count, msd.segments[l * lags.size() + j]});
  }
}

// Mean over the fitted flowing layers not next to a wall, per component and per block.
struct FlowingMeanSums {
  std::map<std::string, std::vector<double>> value, block_sums;
  std::size_t layers = 0;
};

void add_to_flowing_mean(FlowingMeanSums& sums, const nlohmann::json& D, const BlockValues& D_blocks,
                         std::size_t B) {
  ++sums.layers;
  for (const Component& component : components()) {
    sums.value[component.name].push_back(D[component.name]["value"].get<double>());
    std::vector<double>& sum = sums.block_sums[component.name];
    sum.resize(B, 0.0);
    for (std::size_t b = 0; b < B; ++b) sum[b] += D_blocks.at(component.name)[b];
  }
}

nlohmann::json flowing_mean_json(const FlowingMeanSums& sums, std::size_t B) {
  nlohmann::json flowing_mean = {{"layers", sums.layers}};
  for (const Component& component : components()) {
    if (sums.layers == 0) break;
    std::vector<double> blocks_mean = sums.block_sums.at(component.name);
    for (double& v : blocks_mean) v /= static_cast<double>(sums.layers);
    flowing_mean["D"][component.name] =
        estimate(mean(sums.value.at(component.name)), ci95_or_nan(blocks_mean, B));
  }
  flowing_mean["definition"] =
      "mean of D over the fitted flowing layers not adjacent to a wall layer; ci95 from the "
      "blocks' means over the same layers (neighbouring layers' correlation included)";
  return flowing_mean;
}

// diffusion.json's statement of the fit rule, the mean-flow removal, the pieces, the layer
// selection and the blocks.
void add_concave_method(nlohmann::json& s, const ConcaveDiffusionOptions& options,
                        const LagGrid& grid, std::size_t B, std::size_t intervals) {
  s["fit_window"] = {
      {"rule",
       fmt::format("per layer, lags k (frames) from the first with tau = k dt sqrt(T_l)/d >= "
                   "tau_min upwards while tau <= tau_max, k dt <= window_time/{}, the layer holds "
                   "at least min_segments = {} independent segments of k (sum over its pieces of "
                   "floor((piece frames - 1)/k); relative error of the MSD ~ sqrt(2/{}) = {:.2g}) "
                   "and every block has pairs at k; at least {} lags are needed for a fit",
                   min_intervals_per_lag, options.min_segments, options.min_segments,
                   std::sqrt(2.0 / static_cast<double>(options.min_segments)), min_fit_lags)},
      {"form",
       "D from msd = 2 D lag over the fitted lags (least squares through the origin, the "
       "paper's Eq. 2); intercept_form: msd = a + 2 D lag; alpha: log-log slope over the same lags"},
      {"tau_min", options.tau_min},
      {"tau_max", options.tau_max},
      {"min_segments", options.min_segments},
      {"stride", grid.stride},
      {"lags_computed", {{"frames_min", grid.lags.front()}, {"frames_max", grid.lags.back()}}}};
  s["mean_flow"] = {
      {"interpolation",
       "layer means at the layer centres, linear between neighbouring centres; beyond the "
       "outermost layer with a mean, its value plus its one-sided gradient times (z - z_l)"},
      {"instantaneous",
       fmt::format("the frame's layer means (a layer with fewer than {} flowing particles in the "
                   "frame takes its window mean)",
                   min_particles_instantaneous)},
      {"time_averaged", "the window's layer means"},
      {"advection",
       "integral along the particle's own path: trapezoid rule between frames of the profile at "
       "its height in each frame"}};
  s["eddies"] =
      "per layer: v' = v minus the frame's mean flow at the particle's height (v_x: profile (i); v_y, v_z: "
      "the frame's layer means); c_cc(r) = <v'_c(a) v'_c(b)> / <v'_c^2> over the pairs of the layer at "
      "separation r along x (|dy| < d/2) or along y (|dx| < d/2), bins of d/4 up to half the side; "
      "xi = the integral of c from r = d/2 to the first bin with c <= 0 (reaches_half_cell: none before half "
      "the side, xi cut there); across_to_layer_above: with the particles of layer l + 1 within d/2 in the "
      "plane; ci95 from the blocks";
  s["green_kubo"] = LayerGreenKubo::method();
  s["velocity_frames"] = options.velocity_frames.empty() ? nlohmann::json(nullptr)
                                                         : nlohmann::json(options.velocity_frames.string());
  s["pieces"] =
      "a piece is a maximal run of consecutive frames in which a flowing particle's centre stays "
      "in one layer; every pair of frames of a piece contributes to the MSD at its lag (an exit "
      "and re-entry between two frames is not seen)";
  s["used_for_scalings_rule"] = fmt::format(
      "flowing layer, not adjacent to a wall layer, D fitted (>= {} lags in the window) and "
      "ci95(D_yy)/D_yy < {}",
      min_fit_lags, options.max_relative_ci);
  s["statistics"] = {
      {"method",
       "B contiguous non-overlapping blocks of frames; pieces are cut at the block boundaries, so "
       "blocks share no displacement; each block's MSD is fitted like the window's; ci95 = "
       "t_{B-1,0.975} sd_blocks / sqrt(B); D/(gdot d^2) and D/(d sqrt(T)) intervals from the "
       "per-block ratios with the block's own shear rate and T"},
      {"blocks", B},
      {"block_intervals", intervals / B},
      {"student_t", student_t_975(B - 1)}};
}

// The short run of --velocity-frames, as the Green-Kubo estimate takes it: its own profile (i),
// the run's window profile as (ii).
struct FineFrames {
  LayerVelocitySeries v;
  std::size_t frames = 0;
};

FineFrames fine_frames(const Trajectory& run, const std::filesystem::path& file, const Profile& profile,
                       const LayerGeometry& geometry) {
  const Trajectory fine(file);
  check_fine_frames(run, fine);
  const LayerSamples samples = sample_layers(fine);
  const WindowTracks window = window_tracks(fine, samples.size(), geometry);
  const MeanFlow flow = mean_flow(instantaneous_layer_velocity(samples), flowing_counts(samples), profile.u, geometry,
                                  fine.frame_interval());
  return {layer_velocity_series(window.v, window.z, window.tracks, flow, fine.frame_interval()), samples.size()};
}

}  // namespace

ConcaveDiffusion analyse_concave_diffusion(const Trajectory& trajectory,
                                           const ConcaveDiffusionOptions& options) {
  const LayerSamples samples = sample_layers(trajectory, options.from_strain);
  const ProfilesResult profiles = analyse_profiles(trajectory, samples, options.profiles);
  const LayerGeometry& geometry = samples.geometry;
  const Profile& profile = profiles.profile;
  const std::size_t L = geometry.count;

  ConcaveDiffusion result;
  copy_profile_verdicts(result, trajectory, samples, profiles);
  nlohmann::json& s = result.summary;
  if (profiles.split_into_blocks) {
    s["layers"] = nlohmann::json::array();
    return result;
  }

  const std::size_t n = samples.size();
  const std::size_t intervals = n - 1;
  const double dt = trajectory.frame_interval();
  const double gdot_global = trajectory.parameters().shear_rate;

  std::size_t lag_needed = 0;
  std::string sparse_reason;
  std::vector<LayerWindow> windows =
      candidate_windows(profile, geometry, dt, intervals, options, lag_needed, sparse_reason);
  const LagGrid grid = lag_grid(trajectory, lag_needed, sparse_reason, options.max_lags);
  const std::vector<std::size_t>& lags = grid.lags;
  const WindowTracks window = window_tracks(trajectory, n, geometry);

  std::string statistics_reason;
  const std::size_t lag_fit_max = select_fit_lags(windows, layer_pieces(window.tracks), lags,
                                                  options.min_segments, statistics_reason);
  // No layer with enough statistics (e.g. a flow whose every layer is either frozen or too
  // dilute for pieces to last): reported with each layer's reason, nothing fitted.
  if (lag_fit_max == 0) {
    result.no_fit_reason = "no flowing layer has enough statistics for a fit (" + statistics_reason +
                           "); a longer window or a wider cell is needed";
    s["no_fit_reason"] = result.no_fit_reason;
  }

  // The blocks are as long as the longest fitted lag allows.
  const std::size_t B = lag_fit_max == 0 ? std::min<std::size_t>(options.max_blocks, 4)
                                         : std::min(options.max_blocks, intervals / lag_fit_max);
  const FrameBlocks blocks = split_frames(n, B);
  const std::vector<std::vector<double>> layer_u = instantaneous_layer_velocity(samples);
  const std::vector<std::vector<double>> counts = flowing_counts(samples);
  const MeanFlow flow = mean_flow(layer_u, counts, profile.u, geometry, dt);
  const LayerPieceMsd msd =
      layer_piece_msd(window.x, window.y, window.z, window.tracks, flow, dt, lags, blocks);
  const EddyCorrelations eddies =
      measure_eddies(samples, window.x, window.y, window.z, window.v, window.tracks.counted, flow, blocks);
  std::optional<FineFrames> fine;
  if (!options.velocity_frames.empty()) fine = fine_frames(trajectory, options.velocity_frames, profile, geometry);
  const LayerGreenKubo green_kubo(layer_velocity_series(window.v, window.z, window.tracks, flow, dt), blocks,
                                  std::max<std::size_t>(lag_fit_max, 1), fine ? &fine->v : nullptr,
                                  fine ? fine->frames : 0);

  std::vector<Profile> block_profiles;
  for (std::size_t b = 0; b < B; ++b)
    block_profiles.push_back(profile_of(samples, blocks.owned_begin(b), blocks.owned_end(b)));

  nlohmann::json layers = nlohmann::json::array();
  FlowingMeanSums flowing_sums;
  for (std::size_t l = 0; l < L; ++l) {
    LayerWindow& w = windows[l];
    keep_covered_lags(w, msd, l);
    const bool fitted = w.eligible && w.rows.size() >= min_fit_lags;
    result.fitted_layers += fitted ? 1 : 0;
    const double T = profile.T[l];
    nlohmann::json entry = layer_profile_json(profiles, geometry, l, msd.pieces[l]);
    BlockValues D_blocks;
    const nlohmann::json D = fitted ? layer_D_json(msd, l, w, lags, dt, profile, block_profiles,
                                                   D_blocks)
                                    : nlohmann::json(nullptr);
    entry["D"] = D;
    entry["layer_mean_fluctuation"] = layer_fluctuation_json(layer_u, counts, profile.u[l], l, msd, w, fitted, lags,
                                                             dt, blocks, D_blocks, D, gdot_global);
    entry["eddies"] = layer_eddies_json(eddies, l);
    if (fitted) {
      std::vector<std::size_t> fit_lags;
      for (const std::size_t j : w.rows) fit_lags.push_back(lags[j]);
      entry["green_kubo"] = green_kubo.layer_json(l, fit_lags, D);
    } else {
      entry["green_kubo"] = nullptr;
    }
    const bool inner = !geometry.wall(l) && !(l > 0 && geometry.wall(l - 1)) &&
                       !(l + 1 < L && geometry.wall(l + 1));
    if (fitted && inner) add_to_flowing_mean(flowing_sums, D, D_blocks, B);
    entry["fit_window"] =
        layer_fit_window_json(w, msd, l, grid, dt, T, gdot_global, options.tau_max);
    const std::string not_used =
        scaling_exclusion(geometry, l, w, fitted, D, options.max_relative_ci);
    entry["used_for_scalings"] = not_used.empty();
    entry["not_used_because"] = not_used.empty() ? nlohmann::json(nullptr) : nlohmann::json(not_used);
    layers.push_back(entry);

    // msd_layers.dat rows.
    if (std::isfinite(T)) append_layer_msd_rows(result.msd, msd, l, geometry, lags, dt, T);
  }
  s["layers"] = layers;
  s["green_kubo_agreement"] = green_kubo_agreement(layers);
  s["flowing_mean"] = flowing_mean_json(flowing_sums, B);
  add_concave_method(s, options, grid, B, intervals);
  return result;
}

void write_layer_msd_table(std::ostream& out, const std::vector<LayerMsdRow>& rows,
                           const std::string& trajectory_path) {
  out << "# granular-analysis diffusion " << GRANULAR_VERSION
      << ": layer-piece displacement moments of " << trajectory_path << "\n"
      << "# per layer (gnuplot index = block of rows), per lag; msd_xx_i: advection along the path "
         "with the frame's mean-flow profile at the particle's height, msd_xx_ii: with the "
         "window's profile, msd_xx_plug: with the layer's mean only (diagnostic); tau = lag "
         "sqrt(T_l)/d; count = pairs of frames, segments = independent segments\n"
      << "# z lag tau msd_xx_i msd_xx_ii msd_yy msd_xy count layer lag_frames segments "
         "msd_xx_plug\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const LayerMsdRow& row = rows[r];
    if (r > 0 && rows[r - 1].layer != row.layer) out << "\n\n";
    out << fmt::format(
        "{:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.0f} {} {} {:.0f} {:.9g}\n", row.z,
        row.lag_time, row.tau, row.xx_instantaneous, row.xx_time_averaged, row.yy, row.xy,
        row.count, row.layer, row.lag_frames, row.segments, row.xx_plug);
  }
}

}  // namespace granular_analysis
