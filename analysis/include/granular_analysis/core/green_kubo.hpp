#pragma once
// The Green-Kubo estimator of a diffusivity, the second route to every D besides the MSD fit
// (paper/methods.md, "Green-Kubo"): D = int_0^inf C(t) dt with C(t) = <v'(s) v'(s + t)> the
// autocorrelation of a particle's fluctuation velocity, over the same pieces of trajectories as
// the MSDs (a piece: a run of frames in which the particle keeps one label, its layer).
//
// C falls within a few contact times, far below the frames' usual spacing (0.05 strain), and has
// a slow part over the MSD's own lags. Two series are therefore combined: a fine one, from a
// short run of the same flow with frames a few timesteps apart, integrated (trapezoid rule) from
// 0 to the coarse frame interval, and the coarse one of the run itself, integrated from there on.
// The running integral D(t) is averaged over the lags the MSD fit uses.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "granular_analysis/core/statistics.hpp"
#include "granular_analysis/core/trajectory.hpp"

namespace granular_analysis {

using LabelSeries = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Sums of v(f) v(f + k) over the pairs of frames of every piece, per label and lag k = 0 ..
// max_lag, for the window (slot 0) and per block (slot 1 + b: the pairs that start in block b
// and end by its last frame, the convention of the MSDs' blocks).
struct VelocityCorrelation {
  std::size_t labels = 0, max_lag = 0, blocks = 0;
  std::vector<double> sum, count;

  std::size_t index(std::size_t label, std::size_t k, std::size_t slot) const {
    return (label * (max_lag + 1) + k) * (blocks + 1) + slot;
  }
  // <v(f) v(f + k)>; NaN without pairs.
  double C(std::size_t label, std::size_t k, std::size_t slot) const;
  std::vector<double> series(std::size_t label, std::size_t slot) const;  // k = 0 .. max_lag
};

// v: frames x particles, one component of the fluctuation velocity; label(f, i) the particle's
// label in frame f, in [0, labels); counted: the particles taken (empty: all).
VelocityCorrelation velocity_correlation(const FrameSeries& v, const LabelSeries& label, std::size_t labels,
                                         std::size_t max_lag, const FrameBlocks& blocks,
                                         const std::vector<bool>& counted = {});

// The running integral D(k dt_coarse), k = 0 .. coarse.size() - 1: the fine series (spacing
// dt_fine, reaching beyond dt_coarse) integrated up to dt_coarse (the last piece to C
// interpolated linearly at dt_coarse), then the coarse series. An empty fine series integrates the coarse one from 0. NaN from the
// first lag without a value on.
std::vector<double> green_kubo_running(const std::vector<double>& fine, double dt_fine,
                                       const std::vector<double>& coarse, double dt_coarse);

// InputError unless `fine` is a run of the same flow as `coarse` (flow, particles, box, shear
// rate, timestep, phi, g, wall velocity, layers) whose window covers two coarse frame intervals.
void check_fine_frames(const Trajectory& coarse, const Trajectory& fine);

// One label's estimate: the running integral averaged over the fit lags (coarse frames), for the
// window and per block (fine block b paired with coarse block b: two independent runs; the fine
// series scaled to the coarse one's C(0), slot by slot), and how
// well the short lags are resolved (fine: the fine series needs lags up to
// (max_quadrature_check_intervals + 1) dt_coarse for the quadrature check): C(first lag) / C(0) of the series that integrates them must
// be at least min_first_lag_ratio (the trapezoid rule then errs by well under 10% there).
inline constexpr double min_first_lag_ratio = 0.5;
struct GreenKuboEstimate {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  bool resolved = false;
  std::string not_resolved_because;
  double D = nan;
  std::vector<double> D_blocks;
  std::vector<double> running;  // whole window, at the coarse lags 0 .. max_lag
  double C0 = nan;             // of the run (the fine series is scaled to it)
  double fine_C0_ratio = nan;  // the fine run's own C(0) over the run's
  double first_lag_ratio = nan;  // of the series integrated from 0
  // C at the coarse frame interval from both series (the same quantity; nan without fine).
  double C_coarse_first = nan, C_fine_at_coarse_interval = nan;
  // On the fine series, from the coarse frame interval to quadrature_lags (at most
  // max_quadrature_check_intervals of them): the coarse frames' trapezoid rule minus the fine
  // frames', over D: the quadrature error of the coarse part over those lags.
  double quadrature_error = nan, quadrature_lags = nan;
};
inline constexpr std::size_t max_quadrature_check_intervals = 4;
GreenKuboEstimate green_kubo_estimate(const VelocityCorrelation* fine, double dt_fine,
                                      const VelocityCorrelation& coarse, double dt_coarse, std::size_t label,
                                      const std::vector<std::size_t>& fit_lags);

// The lags of the fine series an estimate needs: up to (max_quadrature_check_intervals + 1) coarse
// frame intervals, within the fine run's frames.
std::size_t fine_max_lag(std::size_t fine_frames, double dt_coarse, double dt_fine);

// One component's JSON (diffusion.json green_kubo): the estimate with its block interval, the
// MSD fit's component (msd: {value, ci95, intercept_form}) beside it and against it, and the
// diagnostics of the short lags.
nlohmann::json green_kubo_json(const GreenKuboEstimate& e, const nlohmann::json& msd);

// The Green-Kubo value against the MSD's intercept form (the local slope of the MSD over the same
// lags, the quantity the plateau of the running integral estimates): their difference with the
// intervals combined in quadrature (conservative: both come from the same frames), and that
// difference over its interval. Null members where either is missing.
nlohmann::json green_kubo_against_msd(const nlohmann::json& gk_value, const nlohmann::json& gk_ci95,
                                      const nlohmann::json& msd_intercept_form);

}  // namespace granular_analysis
