#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/core/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "granular_analysis/core/cluster_robust.hpp"
#include "granular_analysis/core/statistics.hpp"

namespace granular_analysis {

namespace estimators {

// Weighted least-squares slope of y against x with known standard errors of y; the interval
// is z_0.975 times the standard error of the slope.
ClaimEstimate weighted_slope(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& se) {
  double sw = 0.0, swx = 0.0, swy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1.0 / (se[i] * se[i]);
    sw += w;
    swx += w * x[i];
    swy += w * y[i];
  }
  if (x.size() < 3 || !(sw > 0.0)) return {};
  const double mx = swx / sw, my = swy / sw;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1.0 / (se[i] * se[i]);
    sxx += w * (x[i] - mx) * (x[i] - mx);
    sxy += w * (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) return {};
  return {sxy / sxx, z975 / std::sqrt(sxx)};
}

// a / b with the first-order interval of a ratio of independent estimates.
ClaimEstimate ratio(const ClaimEstimate& a, const ClaimEstimate& b) {
  const double r = a.value / b.value;
  return {r, std::abs(r) * std::hypot(a.ci95 / a.value, b.ci95 / b.value)};
}

Curve curve_of(const std::vector<ScaledPoint>& homogeneous, ScaledComponent c) {
  Curve curve;
  for (const ScaledPoint& p : homogeneous) {
    const ClaimEstimate& e = p.*c;
    if (!(std::isfinite(p.phi) && e.value > 0.0 && std::isfinite(e.ci95))) continue;
    curve.phi.push_back(p.phi);
    curve.value.push_back(e.value);
    curve.se.push_back(standard_error(e, p.student_t));
  }
  return curve;
}

Excess excess_of(const Curve& curve, const ScaledPoint& p, ScaledComponent c) {
  Excess x;
  const ClaimEstimate& e = p.*c;
  const std::size_t n = curve.phi.size();
  if (n < 2 || !(e.value > 0.0) || !std::isfinite(e.ci95) || !std::isfinite(p.phi)) return x;
  if (p.phi < curve.phi.front() || p.phi > curve.phi.back()) return x;
  std::size_t k = 1;
  while (k + 1 < n && curve.phi[k] < p.phi) ++k;
  const std::size_t j = k - 1;
  const double w = (p.phi - curve.phi[j]) / (curve.phi[k] - curve.phi[j]);
  const double H = (1.0 - w) * curve.value[j] + w * curve.value[k];
  const double var_lnH = ((1.0 - w) * (1.0 - w) * curve.se[j] * curve.se[j] +
                          w * w * curve.se[k] * curve.se[k]) /
                         (H * H);
  const double se = standard_error(e, p.student_t);
  const double r = std::log(e.value / H);
  x.counted = true;
  x.e = r * r - (se * se / (e.value * e.value) + var_lnH);
  x.gradient.assign(n, 0.0);
  x.gradient[j] = -2.0 * r * (1.0 - w) * curve.value[j] / H;
  x.gradient[k] = -2.0 * r * w * curve.value[k] / H;
  return x;
}

// Interval of a mean of point values from clusters and a shared curve (delta method).
double combined_ci95(const std::vector<double>& values, const std::vector<std::string>& clusters,
                     const std::vector<double>& mean_gradient, const std::vector<double>& curve_se_rel) {
  double shared = 0.0;
  for (std::size_t j = 0; j < mean_gradient.size(); ++j)
    shared += mean_gradient[j] * mean_gradient[j] * curve_se_rel[j] * curve_se_rel[j];
  return with_shared_noise(cr2_mean(values, clusters), std::sqrt(shared)).ci95;
}

std::vector<double> relative_se(const Curve& curve) {
  std::vector<double> out(curve.phi.size());
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = curve.se[j] / curve.value[j];
  return out;
}

// The homogeneous run nearest phi (within 0.006), or nullptr.
const ScaledPoint* homogeneous_at(const std::vector<ScaledPoint>& homogeneous, double phi) {
  const ScaledPoint* best = nullptr;
  for (const ScaledPoint& p : homogeneous)
    if (std::abs(p.phi - phi) < 0.006 && (!best || std::abs(p.phi - phi) < std::abs(best->phi - phi)))
      best = &p;
  return best;
}

// Point values of one estimate (and their clusters) over the points that have it.
void collect(const std::vector<ScaledPoint>& points, const std::vector<bool>& selected,
             double (*value)(const ScaledPoint&), std::vector<double>& values,
             std::vector<std::string>& clusters) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!selected.empty() && !selected[i]) continue;
    const double v = value(points[i]);
    if (!std::isfinite(v)) continue;
    values.push_back(v);
    clusters.push_back(points[i].cluster);
  }
}

std::vector<bool> by_gradient(const std::vector<ScaledPoint>& points, bool strong) {
  std::vector<bool> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double g = std::abs(points[i].dgradT_over_T);
    out[i] = std::isfinite(g) && (strong ? g > 0.5 : g <= 0.5);
  }
  return out;
}

nlohmann::json homogeneous_mean(const std::vector<ScaledPoint>& points, double (*value)(const ScaledPoint&)) {
  std::vector<double> v;
  for (const ScaledPoint& p : points)
    if (std::isfinite(value(p))) v.push_back(value(p));
  return v.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean(v));
}

}  // namespace estimators

using namespace estimators;

ClaimEstimate estimators::estimate_of(const RobustEstimate& r) { return {r.value, r.ci95, r.dof}; }

ClaimEstimate cluster_difference(const std::vector<double>& a, const std::vector<std::string>& ca,
                                 const std::vector<double>& b, const std::vector<std::string>& cb) {
  return estimate_of(cr2_difference(a, ca, b, cb));
}

ClaimEstimate cluster_mean(const std::vector<double>& values,
                           const std::vector<std::string>& clusters) {
  return estimate_of(cr2_mean(values, clusters));
}

CollapseStatistic collapse_statistic(const std::vector<ScaledPoint>& homogeneous,
                                     const std::vector<ScaledPoint>& concave, ScaledComponent c,
                                     const std::vector<bool>& selected) {
  const Curve curve = curve_of(homogeneous, c);
  CollapseStatistic s;
  std::vector<double> gradient(curve.phi.size(), 0.0);
  for (std::size_t i = 0; i < concave.size(); ++i) {
    if (!selected.empty() && !selected[i]) continue;
    const ClaimEstimate& e = concave[i].*c;
    if (!(e.value > 0.0) || !std::isfinite(e.ci95)) continue;
    const Excess x = excess_of(curve, concave[i], c);
    if (!x.counted) {
      ++s.outside_range;
      continue;
    }
    s.excess.push_back(x.e);
    s.clusters.push_back(concave[i].cluster);
    s.index.push_back(i);
    for (std::size_t j = 0; j < gradient.size(); ++j) gradient[j] += x.gradient[j];
  }
  s.points = s.excess.size();
  if (s.points == 0) return s;
  for (double& g : gradient) g /= static_cast<double>(s.points);
  s.mean_excess = {mean(s.excess), combined_ci95(s.excess, s.clusters, gradient, relative_se(curve))};
  return s;
}

ClaimEstimate collapse_difference(const std::vector<ScaledPoint>& homogeneous,
                                  const std::vector<ScaledPoint>& concave, ScaledComponent by_g,
                                  ScaledComponent by_T, const std::vector<bool>& selected) {
  const Curve cg = curve_of(homogeneous, by_g);
  const Curve cT = curve_of(homogeneous, by_T);
  if (cg.phi != cT.phi) return {};  // the same runs must make both curves
  std::vector<double> delta;
  std::vector<std::string> clusters;
  std::vector<double> gradient(cg.phi.size(), 0.0);
  for (std::size_t i = 0; i < concave.size(); ++i) {
    if (!selected.empty() && !selected[i]) continue;
    const Excess xg = excess_of(cg, concave[i], by_g);
    const Excess xT = excess_of(cT, concave[i], by_T);
    if (!xg.counted || !xT.counted) continue;
    delta.push_back(xg.e - xT.e);
    clusters.push_back(concave[i].cluster);
    // The two curves share each run's D: their errors move together (delta method on a common
    // ln D error per run).
    for (std::size_t j = 0; j < gradient.size(); ++j) gradient[j] += xg.gradient[j] - xT.gradient[j];
  }
  if (delta.empty()) return {};
  for (double& g : gradient) g /= static_cast<double>(delta.size());
  std::vector<double> se_rel(cg.phi.size());
  for (std::size_t j = 0; j < se_rel.size(); ++j)
    se_rel[j] = std::max(cg.se[j] / cg.value[j], cT.se[j] / cT.value[j]);
  return {mean(delta), combined_ci95(delta, clusters, gradient, se_rel)};
}

ClaimPart estimators::concave_mean_part(const ClaimInputs& in, const std::string& name,
                                       double (*value)(const ScaledPoint&), const std::vector<bool>& selected,
                                       const Threshold& threshold, const std::string& what) {
  std::vector<double> v;
  std::vector<std::string> c;
  collect(in.concave, selected, value, v, c);
  return {name, cluster_mean(v, c), threshold,
          fmt::format("mean over {} concave layers of {}; interval with runs as clusters",
                      v.size(), what)};
}

}  // namespace granular_analysis
