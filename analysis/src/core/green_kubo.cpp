#include "granular_analysis/core/green_kubo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "granular_analysis/core/common.hpp"
#include "granular_analysis/core/error.hpp"

namespace granular_analysis {

namespace {

// The series (spacing dt) at time t, linearly between its points.
double at_time(const std::vector<double>& C, double dt, double t) {
  const double u = t / dt;
  const auto k = static_cast<std::size_t>(std::floor(u + 1e-9));
  if (k + 1 >= C.size()) return k < C.size() && std::abs(u - static_cast<double>(k)) < 1e-9 ? C[k] : nan;
  return C[k] + (C[k + 1] - C[k]) * (u - static_cast<double>(k));
}

// Trapezoid integral of the series (spacing dt) from t0 to t1 over its own points, the ends
// interpolated; NaN where the series does not reach.
double integral(const std::vector<double>& C, double dt, double t0, double t1) {
  double I = 0.0, t = t0, c = at_time(C, dt, t0);
  for (auto k = static_cast<std::size_t>(std::floor(t0 / dt + 1e-9)) + 1; static_cast<double>(k) * dt < t1 - 1e-9 * dt;
       ++k) {
    if (k >= C.size()) return nan;
    const double tk = static_cast<double>(k) * dt;
    I += 0.5 * (tk - t) * (c + C[k]);
    t = tk;
    c = C[k];
  }
  return I + 0.5 * (t1 - t) * (c + at_time(C, dt, t1));
}
}  // namespace

double VelocityCorrelation::C(std::size_t label, std::size_t k, std::size_t slot) const {
  const std::size_t i = index(label, k, slot);
  return count[i] > 0.0 ? sum[i] / count[i] : nan;
}

std::vector<double> VelocityCorrelation::series(std::size_t label, std::size_t slot) const {
  std::vector<double> out(max_lag + 1);
  for (std::size_t k = 0; k <= max_lag; ++k) out[k] = C(label, k, slot);
  return out;
}

VelocityCorrelation velocity_correlation(const FrameSeries& v, const LabelSeries& label, std::size_t labels,
                                         std::size_t max_lag, const FrameBlocks& blocks,
                                         const std::vector<bool>& counted) {
  const auto F = static_cast<std::size_t>(v.rows());
  const auto N = static_cast<std::size_t>(v.cols());
  if (label.rows() != v.rows() || label.cols() != v.cols())
    throw std::invalid_argument("velocity_correlation: labels and velocities differ in shape");
  if (F < 2 || blocks.edges.back() != F - 1)
    throw std::invalid_argument("velocity_correlation: the blocks do not cover the frames");
  VelocityCorrelation out;
  out.labels = labels;
  out.max_lag = max_lag;
  out.blocks = blocks.count();
  out.sum.assign(labels * (max_lag + 1) * (out.blocks + 1), 0.0);
  out.count.assign(out.sum.size(), 0.0);
  const std::vector<std::size_t> block_of = blocks.interval_blocks();
  std::vector<double> series(F);
  for (std::size_t i = 0; i < N; ++i) {
    if (!counted.empty() && !counted[i]) continue;
    const auto c = static_cast<Eigen::Index>(i);
    for (std::size_t f = 0; f < F; ++f) series[f] = v(static_cast<Eigen::Index>(f), c);
    std::size_t start = 0;
    while (start < F) {
      const std::int64_t l = label(static_cast<Eigen::Index>(start), c);
      std::size_t end = start;  // inclusive
      while (end + 1 < F && label(static_cast<Eigen::Index>(end + 1), c) == l) ++end;
      if (l >= 0 && static_cast<std::size_t>(l) < labels) {
        const auto lu = static_cast<std::size_t>(l);
        for (std::size_t f = start; f <= end; ++f) {
          const std::size_t b = block_of[f];
          const std::size_t last = std::min(end, f + max_lag);
          for (std::size_t g = f; g <= last; ++g) {
            const double p = series[f] * series[g];
            const std::size_t k = g - f;
            const std::size_t w = out.index(lu, k, 0);
            out.sum[w] += p;
            out.count[w] += 1.0;
            if (g <= blocks.edges[b + 1]) {
              out.sum[w + 1 + b] += p;
              out.count[w + 1 + b] += 1.0;
            }
          }
        }
      }
      start = end + 1;
    }
  }
  return out;
}

std::vector<double> green_kubo_running(const std::vector<double>& fine, double dt_fine,
                                       const std::vector<double>& coarse, double dt_coarse) {
  std::vector<double> D(coarse.size(), nan);
  if (coarse.empty()) return D;
  D[0] = 0.0;
  std::size_t k0 = 0;  // the coarse lag from which the coarse series is integrated
  if (!fine.empty()) {
    if (coarse.size() < 2) return D;
    D[1] = integral(fine, dt_fine, 0.0, dt_coarse);  // NaN when the fine series stops short
    k0 = 1;
  }
  for (std::size_t k = k0 + 1; k < coarse.size(); ++k) D[k] = D[k - 1] + 0.5 * dt_coarse * (coarse[k - 1] + coarse[k]);
  return D;
}

void check_fine_frames(const Trajectory& coarse, const Trajectory& fine) {
  const RunInfo& a = coarse.parameters();
  const RunInfo& b = fine.parameters();
  const auto refuse = [&](const std::string& what) {
    throw InputError(fine.path(), "--velocity-frames: not a run of the flow of " + coarse.path().string() + ": " + what);
  };
  const auto same = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y)); };
  if (b.flow != a.flow) refuse("flow \"" + b.flow + "\" against \"" + a.flow + "\"");
  if (fine.particles() != coarse.particles())
    refuse(fmt::format("{} particles against {}", fine.particles(), coarse.particles()));
  for (int k = 0; k < 3; ++k)
    if (!same(fine.box()[k], coarse.box()[k])) refuse(fmt::format("box edge {} is {:g} against {:g}", k, fine.box()[k], coarse.box()[k]));
  if (!same(b.shear_rate, a.shear_rate)) refuse(fmt::format("shear rate {:g} against {:g}", b.shear_rate, a.shear_rate));
  if (!same(b.dt, a.dt)) refuse(fmt::format("timestep {:g} against {:g}", b.dt, a.dt));
  if (std::abs(b.phi - a.phi) > 1e-6) refuse(fmt::format("phi {:.6g} against {:.6g}", b.phi, a.phi));
  if (!same(b.g, a.g)) refuse(fmt::format("g {:g} against {:g}", b.g, a.g));
  if (!same(b.wall_velocity, a.wall_velocity))
    refuse(fmt::format("wall velocity {:g} against {:g}", b.wall_velocity, a.wall_velocity));
  if (b.layers != a.layers || !same(b.layer_thickness, a.layer_thickness))
    refuse(fmt::format("{} layers of {:g} against {} of {:g}", b.layers, b.layer_thickness, a.layers, a.layer_thickness));
  if (fine.window_time() < 2.0 * coarse.frame_interval())
    refuse(fmt::format("its window {:.6g} is shorter than two of the run's frame intervals ({:.6g})",
                       fine.window_time(), 2.0 * coarse.frame_interval()));
}

GreenKuboEstimate green_kubo_estimate(const VelocityCorrelation* fine, double dt_fine,
                                      const VelocityCorrelation& coarse, double dt_coarse, std::size_t label,
                                      const std::vector<std::size_t>& fit_lags) {
  if (fine && fine->blocks != coarse.blocks)
    throw std::invalid_argument("green_kubo_estimate: the fine and coarse series need the same number of blocks");
  GreenKuboEstimate out;
  // The fine series scaled to the coarse one's C(0): the fine run gives the shape of C over the
  // short lags, the run itself its amplitude <v'^2> (a short run's own temperature differs by its
  // fluctuation over a strain or so).
  const auto scaled_fine = [&](std::size_t slot) {
    std::vector<double> f = fine->series(label, slot);
    const double scale = coarse.C(label, 0, slot) / f.front();
    for (double& c : f) c *= scale;
    return f;
  };
  const std::vector<double> coarse_whole = coarse.series(label, 0);
  const std::vector<double> fine_whole = fine ? scaled_fine(0) : std::vector<double>{};
  const std::vector<double>& from_zero = fine ? fine_whole : coarse_whole;
  if (from_zero.size() < 2 || !(from_zero[0] > 0.0)) {
    out.not_resolved_because = "no velocity pairs in the layer";
    return out;
  }
  out.C0 = from_zero[0];
  if (fine) out.fine_C0_ratio = fine->C(label, 0, 0) / coarse.C(label, 0, 0);
  out.first_lag_ratio = from_zero[1] / from_zero[0];
  out.C_coarse_first = coarse_whole.size() > 1 ? coarse_whole[1] : nan;
  if (fine) out.C_fine_at_coarse_interval = at_time(fine_whole, dt_fine, dt_coarse);
  const double spacing = fine ? dt_fine : dt_coarse;
  if (!(out.first_lag_ratio >= min_first_lag_ratio)) {
    out.not_resolved_because = fmt::format(
        "the {} frames are {:.3g} time units apart and keep C(dt)/C(0) = {:.2f} < {}: the short lags are not "
        "resolved{}",
        fine ? "fine" : "", spacing, out.first_lag_ratio, min_first_lag_ratio,
        fine ? "" : " (a short run of the same flow with dense frames, --velocity-frames, resolves them)");
    return out;
  }
  const auto plateau = [&](const std::vector<double>& running) {
    double s = 0.0;
    for (const std::size_t k : fit_lags) s += k < running.size() ? running[k] : nan;
    return fit_lags.empty() ? nan : s / static_cast<double>(fit_lags.size());
  };
  out.running = green_kubo_running(fine_whole, dt_fine, coarse_whole, dt_coarse);
  out.D = plateau(out.running);
  for (std::size_t b = 0; b < coarse.blocks; ++b) {
    const std::vector<double> fine_b = fine ? scaled_fine(1 + b) : std::vector<double>{};
    out.D_blocks.push_back(plateau(green_kubo_running(fine_b, dt_fine, coarse.series(label, 1 + b), dt_coarse)));
  }
  // The coarse frames' trapezoid rule against the fine frames' over the lags both cover, on the
  // fine series: the quadrature error of the coarse part (as a fraction of D).
  if (fine) {
    const auto n = static_cast<std::size_t>(std::floor((static_cast<double>(fine_whole.size()) - 1.0) * dt_fine / dt_coarse + 1e-9));
    const std::size_t last = std::min<std::size_t>(n, max_quadrature_check_intervals + 1);
    if (last >= 2) {
      double coarse_rule = 0.0;
      for (std::size_t j = 1; j < last; ++j)
        coarse_rule += 0.5 * dt_coarse *
                       (at_time(fine_whole, dt_fine, static_cast<double>(j) * dt_coarse) +
                        at_time(fine_whole, dt_fine, static_cast<double>(j + 1) * dt_coarse));
      const double fine_rule = integral(fine_whole, dt_fine, dt_coarse, static_cast<double>(last) * dt_coarse);
      out.quadrature_lags = static_cast<double>(last) * dt_coarse;
      out.quadrature_error = (coarse_rule - fine_rule) / out.D;
    }
  }
  out.resolved = std::isfinite(out.D);
  if (!out.resolved) out.not_resolved_because = "a fit lag without velocity pairs";
  return out;
}

std::size_t fine_max_lag(std::size_t fine_frames, double dt_coarse, double dt_fine) {
  const auto lags = static_cast<std::size_t>(
      std::ceil(static_cast<double>(max_quadrature_check_intervals + 1) * dt_coarse / dt_fine));
  return std::min(fine_frames - 1, lags);
}

nlohmann::json green_kubo_json(const GreenKuboEstimate& e, const nlohmann::json& msd) {
  const nlohmann::json value = e.resolved ? finite_or_null(e.D) : nlohmann::json(nullptr);
  const nlohmann::json ci95 = e.resolved ? finite_or_null(ci95_of_finite_blocks(e.D_blocks)) : nlohmann::json(nullptr);
  const nlohmann::json none;
  nlohmann::json out = {
      {"value", value},
      {"ci95", ci95},
      {"msd", msd.is_object() ? msd.value("value", none) : none},
      {"msd_ci95", msd.is_object() ? msd.value("ci95", none) : none},
      {"C0", finite_or_null(e.C0)},
      {"first_lag_ratio", finite_or_null(e.first_lag_ratio)},
      {"velocity_frames_C0_over_run", finite_or_null(e.fine_C0_ratio)},
      {"C_at_frame_interval", {{"run", finite_or_null(e.C_coarse_first)}, {"velocity_frames", finite_or_null(e.C_fine_at_coarse_interval)}}},
      {"coarse_quadrature_error", {{"value", finite_or_null(e.quadrature_error)}, {"up_to_lag", finite_or_null(e.quadrature_lags)}}},
      {"against_msd_intercept_form",
       green_kubo_against_msd(value, ci95, msd.is_object() ? msd.value("intercept_form", none) : none)}};
  if (!e.resolved) out["not_resolved_because"] = e.not_resolved_because;
  return out;
}

nlohmann::json green_kubo_against_msd(const nlohmann::json& gk_value, const nlohmann::json& gk_ci95,
                                      const nlohmann::json& msd_intercept_form) {
  const auto number = [](const nlohmann::json& j) { return j.is_number() ? j.get<double>() : nan; };
  const double gk = number(gk_value), gk_ci = number(gk_ci95);
  const double msd = msd_intercept_form.is_object() ? number(msd_intercept_form.value("value", nlohmann::json())) : nan;
  const double msd_ci = msd_intercept_form.is_object() ? number(msd_intercept_form.value("ci95", nlohmann::json())) : nan;
  const double difference = gk - msd, ci = std::hypot(gk_ci, msd_ci);
  return {{"difference", finite_or_null(difference)},
          {"ci95", finite_or_null(ci)},
          {"relative", finite_or_null(difference / msd)},
          {"over_ci95", finite_or_null(difference / ci)}};
}

}  // namespace granular_analysis
