#include "granular_analysis/concave_diffusion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "granular_analysis/error.hpp"
#include "granular_analysis/fit.hpp"

namespace granular_analysis {

namespace {

constexpr double d = 1.0;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t min_fit_lags = 3;
constexpr std::size_t min_intervals_per_lag = 4;

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json estimate(double value, double ci95) {
  return {{"value", finite_or_null(value)}, {"ci95", finite_or_null(ci95)}};
}

// The 95% half-width of per-block values, NaN unless every block has one.
double ci95_or_nan(const std::vector<double>& values, std::size_t blocks) {
  if (values.size() != blocks || blocks < 2) return nan;
  if (!std::ranges::all_of(values, [](double v) { return std::isfinite(v); })) return nan;
  return ci95_of_blocks(values);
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

// Calls piece(start, end, layer) for every maximal run start..end (inclusive) of equal layers.
template <typename Piece>
void for_each_piece(const std::vector<std::size_t>& layer, Piece&& piece) {
  std::size_t start = 0;
  while (start < layer.size()) {
    std::size_t end = start;
    while (end + 1 < layer.size() && layer[end + 1] == layer[start]) ++end;
    piece(start, end, layer[start]);
    start = end + 1;
  }
}

// The layer of particle `column` in every frame.
void layers_of(const FrameSeries& z, Eigen::Index column, const LayerGeometry& geometry,
               std::vector<std::size_t>& layer) {
  layer.resize(static_cast<std::size_t>(z.rows()));
  for (Eigen::Index f = 0; f < z.rows(); ++f)
    layer[static_cast<std::size_t>(f)] = geometry.index(z(f, column));
}

}  // namespace

std::vector<std::vector<std::size_t>> layer_pieces(const FrameSeries& z,
                                                   const std::vector<bool>& flowing,
                                                   const LayerGeometry& geometry) {
  std::vector<std::vector<std::size_t>> lengths(geometry.count);
  std::vector<std::size_t> layer;
  for (Eigen::Index i = 0; i < z.cols(); ++i) {
    if (!flowing[static_cast<std::size_t>(i)]) continue;
    layers_of(z, i, geometry, layer);
    for_each_piece(layer, [&](std::size_t start, std::size_t end, std::size_t l) {
      if (end > start) lengths[l].push_back(end - start + 1);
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
                              const std::vector<bool>& flowing, const LayerGeometry& geometry,
                              const Eigen::MatrixXd& advection, const std::vector<double>& u_mean,
                              double frame_interval, const std::vector<std::size_t>& lags,
                              const FrameBlocks& blocks) {
  const auto F = static_cast<std::size_t>(x.rows());
  const auto N = static_cast<std::size_t>(x.cols());
  const std::size_t L = geometry.count;
  const std::size_t K = lags.size();
  if (y.rows() != x.rows() || z.rows() != x.rows() || y.cols() != x.cols() ||
      z.cols() != x.cols() || flowing.size() != N ||
      static_cast<std::size_t>(advection.rows()) != F ||
      static_cast<std::size_t>(advection.cols()) != L || u_mean.size() != L)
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

  // The block in which an interval starting at frame f lies, and where that block ends.
  std::vector<std::size_t> block_of(F, result.blocks - 1);
  for (std::size_t b = 0; b < result.blocks; ++b)
    for (std::size_t f = blocks.edges[b]; f < blocks.edges[b + 1]; ++f) block_of[f] = b;

  std::vector<double> xi(F), yi(F);
  std::vector<std::size_t> layer(F);
  for (std::size_t i = 0; i < N; ++i) {
    if (!flowing[i]) continue;
    const auto column = static_cast<Eigen::Index>(i);
    for (std::size_t f = 0; f < F; ++f) {
      xi[f] = x(static_cast<Eigen::Index>(f), column);
      yi[f] = y(static_cast<Eigen::Index>(f), column);
    }
    layers_of(z, column, geometry, layer);
    for_each_piece(layer, [&](std::size_t start, std::size_t end, std::size_t l) {
      if (end == start) return;
      const std::size_t length = end - start + 1;
      ++result.pieces[l];
      for (std::size_t j = 0; j < K; ++j)
        result.segments[l * K + j] += static_cast<double>((length - 1) / lags[j]);
      const auto A = advection.col(static_cast<Eigen::Index>(l));
      const double u = std::isfinite(u_mean[l]) ? u_mean[l] : 0.0;
      for (std::size_t f1 = start; f1 < end; ++f1) {
        const std::size_t b = block_of[f1];
        const std::size_t block_end = blocks.edges[b + 1];
        for (std::size_t j = 0; j < K; ++j) {
          const std::size_t f2 = f1 + lags[j];
          if (f2 > end) break;
          const double dx = xi[f2] - xi[f1];
          const double dx_i =
              dx - (A(static_cast<Eigen::Index>(f2)) - A(static_cast<Eigen::Index>(f1)));
          const double dx_ii = dx - u * static_cast<double>(lags[j]) * frame_interval;
          const double dy = yi[f2] - yi[f1];
          const MsdSums pair{1.0, dx_i * dx_i, dx_ii * dx_ii, dy * dy, dx_i * dy};
          const std::size_t base = (l * K + j) * S;
          result.sums[base] += pair;
          if (f2 <= block_end) result.sums[base + 1 + b] += pair;
        }
      }
    });
  }
  return result;
}

ConcaveDiffusion analyse_concave_diffusion(const Trajectory& trajectory,
                                           const ConcaveDiffusionOptions& options) {
  const LayerSamples samples = sample_layers(trajectory, options.from_strain);
  const ProfilesResult profiles = analyse_profiles(trajectory, samples, options.profiles);
  const LayerGeometry& geometry = samples.geometry;
  const Profile& profile = profiles.profile;
  const std::size_t L = geometry.count;

  ConcaveDiffusion result;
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
  if (profiles.split_into_blocks) {
    s["layers"] = nlohmann::json::array();
    return result;
  }

  const std::size_t n = samples.size();
  const std::size_t intervals = n - 1;
  const double dt = trajectory.frame_interval();
  const double gdot_global = trajectory.parameters().shear_rate;

  // Per-layer candidate lags from the rescaled-lag range and window/4.
  std::vector<LayerWindow> windows(L);
  std::size_t lag_needed = 0;
  std::string sparse_reason;
  for (std::size_t l = 0; l < L; ++l) {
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
  if (lag_needed == 0)
    throw InputError(trajectory.path(),
                     "no flowing layer has a fit range: " +
                         (sparse_reason.empty() ? std::string("no flowing particles")
                                                : sparse_reason));

  const std::size_t stride = (lag_needed + options.max_lags - 1) / options.max_lags;
  std::vector<std::size_t> lags;
  for (std::size_t lag = stride; lag <= lag_needed; lag += stride) lags.push_back(lag);

  // Displacements of the window frames; x and y are unwrapped in the concave flow.
  const auto window_rows = [&](FrameSeries all) -> FrameSeries {
    return all.bottomRows(static_cast<Eigen::Index>(n));
  };
  const FrameSeries x = window_rows(trajectory.vector_component("position", 0));
  const FrameSeries y = window_rows(trajectory.vector_component("position", 1));
  const FrameSeries z = window_rows(trajectory.vector_component("position", 2));
  const std::vector<std::int64_t> species = trajectory.particle_integers("species");
  std::vector<bool> flowing(species.size());
  for (std::size_t i = 0; i < species.size(); ++i) flowing[i] = species[i] == 0;

  // Fit lags from the whole-window pieces: from tau_min upwards while tau <= tau_max,
  // lag <= window/4 and the layer holds min_segments independent segments. The blocks are then
  // as long as the longest fitted lag allows.
  const std::vector<std::vector<std::size_t>> pieces = layer_pieces(z, flowing, geometry);
  std::size_t lag_fit_max = 0;
  std::string statistics_reason;
  for (std::size_t l = 0; l < L; ++l) {
    LayerWindow& w = windows[l];
    if (!w.eligible) continue;
    for (std::size_t j = 0; j < lags.size(); ++j) {
      if (lags[j] < w.lag_lo) continue;
      if (lags[j] > w.lag_hi) break;
      const double segments = independent_segments(pieces[l], lags[j]);
      if (segments < static_cast<double>(options.min_segments)) {
        w.limited_by = "independent segments";
        if (w.rows.empty())
          w.reason = fmt::format("{} independent segments of lag {} frames (tau = {}), {} needed",
                                 segments, lags[j], options.tau_min, options.min_segments);
        break;
      }
      w.rows.push_back(j);
    }
    if (w.rows.size() < min_fit_lags) {
      if (w.reason.empty())
        w.reason = fmt::format("{} lag(s) with at least {} independent segments, {} needed",
                               w.rows.size(), options.min_segments, min_fit_lags);
      statistics_reason = w.reason;
      continue;
    }
    lag_fit_max = std::max(lag_fit_max, lags[w.rows.back()]);
  }
  if (lag_fit_max == 0)
    throw InputError(trajectory.path(),
                     "no flowing layer has enough statistics for a fit (" + statistics_reason +
                         "); a longer window or a wider cell is needed");

  const std::size_t B = std::min(options.max_blocks, intervals / lag_fit_max);
  const FrameBlocks blocks = split_frames(n, B);
  const Eigen::MatrixXd advection =
      advection_integral(instantaneous_layer_velocity(samples), profile.u, dt);
  const LayerPieceMsd msd =
      layer_piece_msd(x, y, z, flowing, geometry, advection, profile.u, dt, lags, blocks);

  std::vector<Profile> block_profiles;
  for (std::size_t b = 0; b < B; ++b)
    block_profiles.push_back(profile_of(samples, blocks.owned_begin(b), blocks.owned_end(b)));

  const auto lag_json = [&](std::size_t lag, double T) {
    const double time = static_cast<double>(lag) * dt;
    return nlohmann::json{{"frames", lag},
                          {"time", time},
                          {"strain", time * gdot_global},
                          {"rescaled", time * std::sqrt(T) / d}};
  };
  struct Component {
    const char* name;
    double MsdSums::*member;
    bool diagonal;
    const char* source;
  };
  const std::vector<Component> components = {
      {"xx_instantaneous", &MsdSums::xx_instantaneous, true,
       "position x (unwrapped) minus the integral over the lag of the layer's instantaneous mean "
       "v_x (trapezoid rule between frames)"},
      {"xx_time_averaged", &MsdSums::xx_time_averaged, true,
       "position x (unwrapped) minus the layer's time-and-space mean v_x times the lag"},
      {"yy", &MsdSums::yy, true, "position y (unwrapped)"},
      {"xy", &MsdSums::xy, false, "instantaneous-corrected x times y displacement"}};

  nlohmann::json layers = nlohmann::json::array();
  for (std::size_t l = 0; l < L; ++l) {
    LayerWindow& w = windows[l];
    // Every block must hold pairs at every fitted lag.
    if (w.eligible && w.rows.size() >= min_fit_lags) {
      std::size_t keep = 0;
      while (keep < w.rows.size()) {
        bool covered = true;
        for (std::size_t b = 0; b < B; ++b)
          covered = covered && msd.at(l, w.rows[keep], 1 + b).count > 0.0;
        if (!covered) break;
        ++keep;
      }
      if (keep < w.rows.size()) {
        w.rows.resize(keep);
        w.limited_by = "block coverage";
        if (keep < min_fit_lags)
          w.reason = fmt::format("{} lag(s) with pairs in every block, {} needed", keep,
                                 min_fit_lags);
      }
    }
    const bool fitted = w.eligible && w.rows.size() >= min_fit_lags;
    const double T = profile.T[l];
    const double gdot = profile.shear_rate[l];

    nlohmann::json entry = {{"layer", l},
                            {"z", geometry.centre(l)},
                            {"wall", geometry.wall(l)},
                            {"population", finite_or_null(profile.population[l])},
                            {"phi", finite_or_null(profile.phi[l])},
                            {"u", finite_or_null(profile.u[l])},
                            {"T", finite_or_null(T)},
                            {"shear_rate", finite_or_null(gdot)},
                            {"dgradT_over_T", finite_or_null(profile.dgradT_over_T[l])},
                            {"n_pieces", msd.pieces[l]}};
    for (const char* key : {"phi", "T", "shear_rate", "dgradT_over_T"}) {
      for (const ProfileColumn& column : profiles.columns)
        if (column.name == key) entry[std::string(key) + "_ci95"] = finite_or_null(column.ci95[l]);
    }

    nlohmann::json D = nullptr;
    double yy_value = nan, yy_ci = nan;
    if (fitted) {
      std::vector<double> lag_times;
      for (const std::size_t j : w.rows) lag_times.push_back(static_cast<double>(lags[j]) * dt);
      D = nlohmann::json::object();
      for (const Component& component : components) {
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
        const double ci95 = ci95_or_nan(fit.D_blocks, B);
        std::vector<double> over_gdot(B), over_sqrtT(B);
        for (std::size_t b = 0; b < B; ++b) {
          over_gdot[b] = fit.D_blocks[b] / (std::abs(block_profiles[b].shear_rate[l]) * d * d);
          over_sqrtT[b] = fit.D_blocks[b] / (d * std::sqrt(block_profiles[b].T[l]));
        }
        nlohmann::json c = {
            {"value", fit.D},
            {"ci95", finite_or_null(ci95)},
            {"intercept", fit.intercept},
            {"source", component.source},
            {"D_over_gdot_d2",
             estimate(fit.D / (std::abs(gdot) * d * d), ci95_or_nan(over_gdot, B))},
            {"D_over_d_sqrtT", estimate(fit.D / (d * std::sqrt(T)), ci95_or_nan(over_sqrtT, B))}};
        c["alpha"] = component.diagonal ? finite_or_null(fit.alpha) : nlohmann::json(nullptr);
        c["alpha_ci95"] = component.diagonal ? finite_or_null(ci95_or_nan(fit.alpha_blocks, B))
                                             : nlohmann::json(nullptr);
        D[component.name] = c;
        if (std::string(component.name) == "yy") {
          yy_value = fit.D;
          yy_ci = ci95;
        }
      }
    }
    entry["D"] = D;
    if (w.eligible) {
      nlohmann::json fw = {{"lag_candidates",
                            {{"frames_min", w.lag_lo}, {"frames_max", w.lag_hi}}},
                           {"n_lags", w.rows.size()},
                           {"limited_by", w.limited_by}};
      if (!w.rows.empty()) {
        fw["lag_min"] = lag_json(lags[w.rows.front()], T);
        fw["lag_max"] = lag_json(lags[w.rows.back()], T);
        fw["segments_at_lag_max"] = msd.segments[l * lags.size() + w.rows.back()];
        fw["pairs_at_lag_max"] = msd.at(l, w.rows.back(), 0).count;
      }
      entry["fit_window"] = fw;
    } else {
      entry["fit_window"] = nullptr;
    }

    // Selection for the scaling plots.
    std::string not_used;
    if (geometry.wall(l))
      not_used = "wall layer";
    else if ((l > 0 && geometry.wall(l - 1)) || (l + 1 < L && geometry.wall(l + 1)))
      not_used = "adjacent to a wall layer";
    else if (!fitted)
      not_used = w.reason.empty() ? "not fitted" : w.reason;
    else if (!(yy_ci / std::abs(yy_value) < options.max_relative_ci))
      not_used = fmt::format("relative ci95 of D_yy {:.3g} >= {}", yy_ci / std::abs(yy_value),
                             options.max_relative_ci);
    entry["used_for_scalings"] = not_used.empty();
    entry["not_used_because"] = not_used.empty() ? nlohmann::json(nullptr) : nlohmann::json(not_used);
    layers.push_back(entry);

    // msd_layers.dat rows.
    if (!std::isfinite(T)) continue;
    for (std::size_t j = 0; j < lags.size(); ++j) {
      const MsdSums& sums = msd.at(l, j, 0);
      if (!(sums.count > 0.0)) continue;
      const double time = static_cast<double>(lags[j]) * dt;
      result.msd.push_back({l, geometry.centre(l), lags[j], time, time * std::sqrt(T) / d,
                            sums.xx_instantaneous / sums.count, sums.xx_time_averaged / sums.count,
                            sums.yy / sums.count, sums.xy / sums.count, sums.count,
                            msd.segments[l * lags.size() + j]});
    }
  }
  s["layers"] = layers;
  s["fit_window"] = {
      {"rule",
       fmt::format("per layer, lags k (frames) from the first with tau = k dt sqrt(T_l)/d >= "
                   "tau_min upwards while tau <= tau_max, k dt <= window_time/{}, the layer holds "
                   "at least min_segments = {} independent segments of k (sum over its pieces of "
                   "floor((piece frames - 1)/k); relative error of the MSD ~ sqrt(2/{}) = {:.2g}) "
                   "and every block has pairs at k; at least {} lags are needed for a fit",
                   min_intervals_per_lag, options.min_segments, options.min_segments,
                   std::sqrt(2.0 / static_cast<double>(options.min_segments)), min_fit_lags)},
      {"tau_min", options.tau_min},
      {"tau_max", options.tau_max},
      {"min_segments", options.min_segments},
      {"stride", stride},
      {"lags_computed", {{"frames_min", lags.front()}, {"frames_max", lags.back()}}}};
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
  return result;
}

void write_layer_msd_table(std::ostream& out, const std::vector<LayerMsdRow>& rows,
                           const std::string& trajectory_path) {
  out << "# granular-analysis diffusion " << GRANULAR_VERSION
      << ": layer-piece displacement moments of " << trajectory_path << "\n"
      << "# per layer (gnuplot index = block of rows), per lag; msd_xx_i: advection removed with "
         "the instantaneous layer velocity, msd_xx_ii: with the time-averaged one; tau = lag "
         "sqrt(T_l)/d; count = pairs of frames, segments = independent segments\n"
      << "# z lag tau msd_xx_i msd_xx_ii msd_yy msd_xy count layer lag_frames segments\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const LayerMsdRow& row = rows[r];
    if (r > 0 && rows[r - 1].layer != row.layer) out << "\n\n";
    out << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.0f} {} {} {:.0f}\n",
                       row.z, row.lag_time, row.tau, row.xx_instantaneous, row.xx_time_averaged,
                       row.yy, row.xy, row.count, row.layer, row.lag_frames, row.segments);
  }
}

}  // namespace granular_analysis
