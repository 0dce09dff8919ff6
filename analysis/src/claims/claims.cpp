#include "granular_analysis/claims.hpp"
#include "granular_analysis/common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "granular_analysis/scaling_claims.hpp"
#include "granular_analysis/statistics.hpp"

namespace granular_analysis {

namespace {

using nlohmann::json;
constexpr double z975 = 1.959963984540054;

bool usable(const ClaimEstimate& e) { return std::isfinite(e.value) && std::isfinite(e.ci95); }

}  // namespace

// The standard error behind a 95% half-width of B blocks (t = t_{B-1,0.975}).
double standard_error(const ClaimEstimate& e, double t) {
  return e.ci95 / (std::isfinite(t) && t > 0.0 ? t : z975);
}

namespace {

// Signed distance of the value from the nearest threshold, positive on the paper's side.
double margin(double value, const Threshold& t) {
  switch (t.kind) {
    case Threshold::Kind::above: return value - t.value;
    case Threshold::Kind::below: return t.value - value;
    case Threshold::Kind::inside: return std::min(value - t.lo, t.hi - value);
  }
  return nan;
}

json part_json(const ClaimPart& p) {
  json j = {{"name", p.name},
            {"value", finite_or_null(p.statistic.value)},
            {"ci95", finite_or_null(p.statistic.ci95)},
            {"method", p.method},
            {"threshold", threshold_json(p.threshold)},
            {"verdict", part_verdict(p)}};
  if (p.formula_only) j["formula_only"] = true;
  if (!p.details.empty()) j["details"] = p.details;
  return j;
}

}  // namespace

std::string part_verdict(const ClaimPart& p) {
  const std::string v = verdict(p.statistic, p.threshold);
  return p.formula_only && v == "not reproduced" ? "inconsistent" : v;
}

// The claim object: the verdict of its parts (all reproduced / any not reproduced / else
// unresolved), the part that decides it as `statistic`, and `needed` for an unresolved claim.
json claim_json(const ClaimText& text, const std::vector<ClaimPart>& parts, const std::string& tier,
                double measure_strain, json details) {
  std::vector<std::string> verdicts;
  for (const ClaimPart& p : parts) verdicts.push_back(part_verdict(p));
  std::string overall = "reproduced";
  if (parts.empty() || std::ranges::find(verdicts, "unresolved") != verdicts.end())
    overall = "unresolved";
  if (std::ranges::find(verdicts, "inconsistent") != verdicts.end()) overall = "inconsistent";
  if (std::ranges::find(verdicts, "not reproduced") != verdicts.end()) overall = "not reproduced";

  // The deciding part: the first not reproduced; the unresolved one that needs the most data;
  // for a reproduced claim the one with the smallest margin in units of its interval.
  std::size_t decide = 0;
  double worst = -1.0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (verdicts[k] != overall) continue;
    double score = 0.0;
    if (overall == "not reproduced" || overall == "inconsistent") {
      decide = k;
      break;
    }
    if (overall == "unresolved") {
      const double f = data_factor_needed(parts[k].statistic, parts[k].threshold);
      score = std::isfinite(f) ? f : 1e300;
    } else {
      const double m = margin(parts[k].statistic.value, parts[k].threshold);
      score = parts[k].statistic.ci95 > 0.0 ? parts[k].statistic.ci95 / m : 0.0;
    }
    if (score > worst) {
      worst = score;
      decide = k;
    }
  }
  json j = {{"id", text.id}, {"claim", text.claim}, {"paper", text.paper}};
  if (!parts.empty()) {
    const ClaimPart& p = parts[decide];
    j["statistic"] = {{"name", p.name},
                      {"value", finite_or_null(p.statistic.value)},
                      {"ci95", finite_or_null(p.statistic.ci95)},
                      {"method", p.method}};
    j["threshold"] = threshold_json(p.threshold);
  } else {
    j["statistic"] = {{"name", "none"}, {"value", nullptr}, {"ci95", nullptr},
                      {"method", "no data in this tier"}};
    j["threshold"] = nullptr;
  }
  j["verdict"] = overall;
  j["tier"] = tier;
  if (parts.size() > 1) {
    j["parts"] = json::array();
    for (const ClaimPart& p : parts) j["parts"].push_back(part_json(p));
  }
  if (overall == "unresolved" && !parts.empty()) {
    double factor = 0.0;
    for (std::size_t k = 0; k < parts.size(); ++k)
      if (verdicts[k] == "unresolved")
        factor = std::max(factor, data_factor_needed(parts[k].statistic, parts[k].threshold));
    if (std::isfinite(factor) && factor > 0.0) {
      j["needed"] = {
          {"data_factor", factor},
          {"measure_strain", finite_or_null(measure_strain * factor)},
          {"current_measure_strain", finite_or_null(measure_strain)},
          {"basis",
           "the 95% interval shrinks as 1/sqrt(independent data): a measuring window this many "
           "times longer (or a cross-section this many times larger) would decide the claim if "
           "the value stayed where it is"}};
    } else {
      j["needed"] = {{"data_factor", nullptr},
                     {"basis", "the value is not finite or sits on the threshold: more data of "
                               "the same kind cannot be estimated to decide it"}};
    }
  } else {
    j["needed"] = nullptr;
  }
  if (!details.empty()) j["details"] = details;
  return j;
}

namespace {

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

// The homogeneous curve of one scaled component: points with a positive value, sorted by phi.
struct Curve {
  std::vector<double> phi, value, se;
};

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

// Per point: excess e_i and the derivative of e_i with respect to ln D_hom at every curve point.
struct Excess {
  bool counted = false;
  double e = nan;
  std::vector<double> gradient;  // d e_i / d ln(curve value j)
};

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
  const ClaimEstimate c = cluster_mean(values, clusters);
  double shared = 0.0;
  for (std::size_t j = 0; j < mean_gradient.size(); ++j)
    shared += mean_gradient[j] * mean_gradient[j] * curve_se_rel[j] * curve_se_rel[j];
  return std::hypot(c.ci95, z975 * std::sqrt(shared));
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

}  // namespace

// Mean over group A minus mean over group B, cluster-robust (influence of each point).
ClaimEstimate cluster_difference(const std::vector<double>& a, const std::vector<std::string>& ca,
                                 const std::vector<double>& b, const std::vector<std::string>& cb) {
  if (a.empty() || b.empty()) return {};
  const double ma = mean(a), mb = mean(b);
  std::map<std::string, double> influence;
  for (std::size_t i = 0; i < a.size(); ++i)
    influence[ca[i]] += (a[i] - ma) / static_cast<double>(a.size());
  for (std::size_t i = 0; i < b.size(); ++i)
    influence[cb[i]] -= (b[i] - mb) / static_cast<double>(b.size());
  const double G = static_cast<double>(influence.size());
  if (influence.size() < 2) return {ma - mb, nan};
  double var = 0.0;
  for (const auto& [key, v] : influence) var += v * v;
  var *= G / (G - 1.0);
  return {ma - mb, student_t_975(influence.size() - 1) * std::sqrt(var)};
}

namespace {

// ---- the claims, one function each ----------------------------------------------------------

// The runs at profiles_phi, not split, by increasing g.
std::vector<const ConcaveRun*> profile_runs(const ClaimInputs& in) {
  std::vector<const ConcaveRun*> runs;
  for (const ConcaveRun& r : in.runs)
    if (std::abs(r.phi_mean - in.profiles_phi) < 1e-6 && r.measured() && r.layers.size() >= 3)
      runs.push_back(&r);
  std::ranges::sort(runs, [](auto* a, auto* b) { return a->g < b->g; });
  return runs;
}

// Centre: the layer nearest the middle of the flowing layers; edge: the lowest.
const ProfileLayer& centre_layer(const ConcaveRun& r) {
  const double mid = 0.5 * (r.layers.front().z + r.layers.back().z);
  const ProfileLayer* best = &r.layers.front();
  for (const ProfileLayer& l : r.layers)
    if (std::abs(l.z - mid) < std::abs(best->z - mid)) best = &l;
  return *best;
}

// The share of the wall-to-wall velocity difference taken up by the central half of the flow:
// (u(z0 + H/4) - u(z0 - H/4)) / (2 V), 1/2 for a linear profile and towards 1 for an S-shaped
// one; u linear between the two layers around each height.
ClaimEstimate central_share(const ConcaveRun& r) {
  const double z0 = 0.5 * (r.layers.front().z + r.layers.back().z);
  const auto u_at = [&](double z) -> ClaimEstimate {
    for (std::size_t k = 0; k + 1 < r.layers.size(); ++k) {
      const ProfileLayer& a = r.layers[k];
      const ProfileLayer& b = r.layers[k + 1];
      if (z < a.z || z > b.z) continue;
      const double w = (z - a.z) / (b.z - a.z);
      return {(1.0 - w) * a.u.value + w * b.u.value,
              std::hypot((1.0 - w) * a.u.ci95, w * b.u.ci95)};
    }
    return {};
  };
  const ClaimEstimate hi = u_at(z0 + r.flow_height / 4.0);
  const ClaimEstimate lo = u_at(z0 - r.flow_height / 4.0);
  const double span = 2.0 * r.wall_velocity;
  return {(hi.value - lo.value) / span, std::hypot(hi.ci95, lo.ci95) / span};
}

json s_shaped_profiles(const ClaimInputs& in) {
  const ClaimText text{
      "s_shaped_profiles",
      "As g grows the velocity profile of the concave flow turns S-shaped (the central half of "
      "the flow takes a growing share of the wall-to-wall velocity difference), with a hotter and "
      "more dilute centre",
      "Fig. 2 and its discussion (phi ~ 0.55, g = 1e-7 to 3e-6)"};
  const auto runs = profile_runs(in);
  std::vector<ClaimPart> parts;
  if (runs.size() >= 2) {
    const ConcaveRun& big = *runs.back();
    const ConcaveRun& small = *runs.front();
    const ProfileLayer& c = centre_layer(big);
    const ProfileLayer& e = big.layers.front();
    const std::string where =
        fmt::format("phi_mean {}, g = {:g} (the largest stationary unsplit g)", big.phi_mean, big.g);
    const ClaimEstimate s_big = central_share(big), s_small = central_share(small);
    parts.push_back({"central_share_largest_minus_smallest_g",
                     {s_big.value - s_small.value, std::hypot(s_big.ci95, s_small.ci95)},
                     Threshold::greater_than(0.0),
                     fmt::format("(u(z0 + H/4) - u(z0 - H/4)) / (2 V) at g = {:g} ({:.3f}) minus at "
                                 "g = {:g} ({:.3f}); 1/2 for a linear profile",
                                 big.g, s_big.value, small.g, s_small.value)});
    parts.push_back({"T_centre_over_edge", ratio(c.T, e.T), Threshold::greater_than(1.0),
                     "granular temperature of the layer nearest the mid-plane over that of the "
                     "lowest flowing layer not next to a wall, " + where});
    parts.push_back({"phi_edge_minus_centre",
                     {e.phi.value - c.phi.value, std::hypot(e.phi.ci95, c.phi.ci95)},
                     Threshold::greater_than(0.0), "solid fraction, same layers, " + where});
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json strong_temperature_gradients(const ClaimInputs& in) {
  const ClaimText text{"strong_temperature_gradients",
                       "In the most heterogeneous concave flows the temperature gradient is strong: "
                       "d grad(T)/T of order 1 (taken as between 0.5 and 2)",
                       "Fig. 2 discussion: d grad T / T ~ 1 in the most heterogeneous cases"};
  const ProfileLayer* best = nullptr;
  const ConcaveRun* where = nullptr;
  for (const ConcaveRun& r : in.runs) {
    if (!r.measured()) continue;
    for (const ProfileLayer& l : r.layers)
      if (l.used && std::isfinite(l.dgradT_over_T.value) &&
          (!best || l.dgradT_over_T.value > best->dgradT_over_T.value)) {
        best = &l;
        where = &r;
      }
  }
  std::vector<ClaimPart> parts;
  if (best)
    parts.push_back({"max_dgradT_over_T", best->dgradT_over_T, Threshold::between(0.5, 2.0),
                     fmt::format("largest d grad(T)/T over the layers of the scalings of the "
                                 "stationary concave runs (here {}, z = {}); interval of that "
                                 "layer (the largest of noisy values is biased upwards)",
                                 where->key, best->z)});
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json k_homogeneous(const ClaimInputs& in) {
  const ClaimText text{"k_homogeneous",
                       "In dense homogeneous shear D_yy = k d^2 gdot with k of order 0.05 (taken as "
                       "within a factor 2: 0.025 to 0.1), here at phi = 0.55",
                       "Introduction and Fig. 3: D ~ k d^2 gdot, k ~ 0.05 (the paper's references)"};
  std::vector<ClaimPart> parts;
  if (const ScaledPoint* p = homogeneous_at(in.homogeneous, 0.55))
    parts.push_back({"D_yy_over_gdot_d2", p->yy_gdot, Threshold::between(0.025, 0.1),
                     fmt::format("whole-cell D_yy/(gdot d^2) of the homogeneous run at phi = {:.3f}",
                                 p->phi)});
  return claim_json(text, parts, in.tier, in.homogeneous_measure_strain);
}

json anisotropy_xx_gt_yy(const ClaimInputs& in) {
  const ClaimText text{"anisotropy_xx_gt_yy",
                       "The streamwise diffusivity exceeds the transverse one, D_xx > D_yy, in "
                       "homogeneous shear and in the concave layers",
                       "Fig. 3 discussion: the hierarchy D_xx > D_yy holds in both flows"};
  const auto log_ratio = [](const ScaledPoint& p) {
    return p.D_xx.value > 0.0 && p.D_yy.value > 0.0 ? std::log(p.D_xx.value / p.D_yy.value) : nan;
  };
  std::vector<ClaimPart> parts;
  for (const auto& [name, points] : {std::pair{"homogeneous", &in.homogeneous},
                                     std::pair{"concave", &in.concave}}) {
    std::vector<double> v;
    std::vector<std::string> c;
    for (const ScaledPoint& p : *points)
      if (std::isfinite(log_ratio(p))) {
        v.push_back(log_ratio(p));
        c.push_back(p.cluster);
      }
    if (v.empty()) continue;
    parts.push_back({fmt::format("mean_ln_Dxx_over_Dyy_{}", name), cluster_mean(v, c),
                     Threshold::greater_than(0.0),
                     fmt::format("mean over the {} points of ln(D_xx/D_yy) (concave: "
                                 "instantaneous correction), interval with runs as clusters ({} "
                                 "points)",
                                 name, v.size())});
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json dilute_growth(const ClaimInputs& in) {
  const ClaimText text{
      "dilute_growth",
      "In homogeneous shear D_yy/(gdot d^2) and the gap (D_xx - D_yy)/(gdot d^2) grow as phi "
      "falls towards and below 0.5 (slopes against phi over the runs with phi < 0.54 negative)",
      "Fig. 3 discussion: the diffusivities and the difference between D_xx and D_yy increase "
      "when phi decreases below 0.5"};
  std::vector<double> x, ly, ly_se, gap, gap_se;
  for (const ScaledPoint& p : in.homogeneous) {
    if (!(p.phi < 0.54) || !(p.yy_gdot.value > 0.0) || !usable(p.xx_gdot)) continue;
    x.push_back(p.phi);
    ly.push_back(std::log(p.yy_gdot.value));
    ly_se.push_back(standard_error(p.yy_gdot, p.student_t) / p.yy_gdot.value);
    gap.push_back(p.xx_gdot.value - p.yy_gdot.value);
    gap_se.push_back(std::hypot(standard_error(p.xx_gdot, p.student_t),
                                standard_error(p.yy_gdot, p.student_t)));
  }
  std::vector<ClaimPart> parts;
  const std::string method = fmt::format(
      "weighted least-squares slope against phi over the {} homogeneous runs with phi < 0.54 "
      "(weights 1/se^2 of each run; interval 1.96 standard errors of the slope)",
      x.size());
  if (x.size() >= 3) {
    parts.push_back({"slope_ln_Dyy_over_gdot_d2", weighted_slope(x, ly, ly_se),
                     Threshold::less_than(0.0), method});
    parts.push_back({"slope_gap_over_gdot_d2", weighted_slope(x, gap, gap_se),
                     Threshold::less_than(0.0), method});
  }
  json details = {{"runs_below_0_54", x.size()}};
  if (x.size() < 3)
    details["note"] = "three or more homogeneous runs with phi < 0.54 are needed (phi 0.49, 0.51, 0.53)";
  return claim_json(text, parts, in.tier, in.homogeneous_measure_strain, details);
}

std::vector<ClaimPart> kinetic_theory_parts(const ClaimInputs& in, ContactRdf rdf) {
  std::vector<double> x, y, se;
  for (const ScaledPoint& p : in.homogeneous) {
    const double kt = kinetic_theory_D_over_d_sqrtT(rdf, p.phi, in.kinetic_theory);
    if (!(kt > 0.0) || !usable(p.yy_sqrtT)) continue;
    x.push_back(p.phi);
    y.push_back(p.yy_sqrtT.value / kt);
    se.push_back(standard_error(p.yy_sqrtT, p.student_t) / kt);
  }
  std::vector<ClaimPart> parts;
  const std::string name(rdf_name(rdf));
  if (x.size() >= 3)
    parts.push_back({"slope_ratio_vs_phi_" + name, weighted_slope(x, y, se), Threshold::greater_than(0.0),
                     fmt::format("weighted least-squares slope against phi of D_yy/(d sqrt T) measured "
                                 "over kinetic theory with {} ({} homogeneous runs)",
                                 rdf_formula(rdf), x.size())});
  // The densest run where this g0 is finite (the form diverging at phi_c has no value there).
  const ScaledPoint* dense = nullptr;
  for (const ScaledPoint& p : in.homogeneous)
    if (kinetic_theory_D_over_d_sqrtT(rdf, p.phi, in.kinetic_theory) > 0.0 && usable(p.yy_sqrtT) &&
        (!dense || p.phi > dense->phi))
      dense = &p;
  if (dense) {
    const double kt = kinetic_theory_D_over_d_sqrtT(rdf, dense->phi, in.kinetic_theory);
    parts.push_back({"ratio_at_densest_" + name, {dense->yy_sqrtT.value / kt, dense->yy_sqrtT.ci95 / kt},
                     Threshold::between(2.0, 4.5),
                     fmt::format("measured over kinetic theory at the densest homogeneous run where "
                                 "the theory is finite, phi = {:.3f} ('about 3' taken as 2 to 4.5)",
                                 dense->phi)});
  }
  return parts;
}

json kinetic_theory_ratio(const ClaimInputs& in) {
  const ClaimText text{
      "kinetic_theory_ratio",
      "Kinetic theory, D = d sqrt(pi T) / (8 (1 + e) phi g0(phi)), under-predicts the homogeneous "
      "D_yy by a factor that grows with phi to about 3 in the densest states (verdict with "
      "Torquato's g0, the form made for the dense branch above freezing, phi > 0.49, where every "
      "measured state lies; Carnahan-Starling and the form diverging at phi_c = 0.587 under "
      "alternatives)",
      "Fig. 4 discussion: kinetic theory underestimates D_yy by a factor increasing with phi and "
      "reaching about 3 for denser systems"};
  json j = claim_json(text, kinetic_theory_parts(in, ContactRdf::torquato), in.tier,
                      in.homogeneous_measure_strain);
  j["g0"] = std::string(rdf_formula(ContactRdf::torquato));
  j["alternatives"] = json::array();
  for (const ContactRdf rdf : {ContactRdf::carnahan_starling, ContactRdf::diverging}) {
    const ClaimText alt{fmt::format("kinetic_theory_ratio_{}", rdf_name(rdf)), text.claim, text.paper};
    json a = claim_json(alt, kinetic_theory_parts(in, rdf), in.tier, in.homogeneous_measure_strain);
    a["g0"] = rdf == ContactRdf::carnahan_starling
                  ? std::string(rdf_formula(rdf))
                  : fmt::format("{}, phi_f = {}, phi_c = {} (Torquato's form diverging at the "
                                "paper's phi_c instead of random close packing)",
                                rdf_formula(rdf), in.kinetic_theory.phi_f, in.kinetic_theory.phi_c);
    j["alternatives"].push_back(a);
  }
  return j;
}

// A mean over the concave points with runs as clusters.
ClaimPart concave_mean_part(const ClaimInputs& in, const std::string& name,
                       double (*value)(const ScaledPoint&), const std::vector<bool>& selected,
                       const Threshold& threshold, const std::string& what) {
  std::vector<double> v;
  std::vector<std::string> c;
  collect(in.concave, selected, value, v, c);
  return {name, cluster_mean(v, c), threshold,
          fmt::format("mean over {} concave layers of {}; interval with runs as clusters",
                      v.size(), what)};
}

json homogeneous_mean(const std::vector<ScaledPoint>& points, double (*value)(const ScaledPoint&)) {
  std::vector<double> v;
  for (const ScaledPoint& p : points)
    if (std::isfinite(value(p))) v.push_back(value(p));
  return v.empty() ? json(nullptr) : json(mean(v));
}

json alpha_yy_diffusive(const ClaimInputs& in) {
  const ClaimText text{"alpha_yy_diffusive",
                       "The transverse layer MSD is diffusive: alpha_yy close to 1 (taken as 0.9 to 1.1)",
                       "Self-diffusivity computation: the (yy) component is clearly diffusive, alpha ~ 1"};
  const auto alpha = [](const ScaledPoint& p) { return p.alpha_yy.value; };
  std::vector<ClaimPart> parts;
  parts.push_back(concave_mean_part(in, "mean_alpha_yy", alpha, {}, Threshold::between(0.9, 1.1),
                                    "the log-log slope of the yy MSD over the fitted lags"));
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"homogeneous_mean_alpha_yy", homogeneous_mean(in.homogeneous, alpha)}});
}

json Dxy_zero(const ClaimInputs& in) {
  const ClaimText text{"Dxy_zero",
                       "The mixed layer diffusivity vanishes: D_xy within a tenth of D_yy either side of 0",
                       "Self-diffusivity computation: the mixed (xy) component is close to zero"};
  const auto r = [](const ScaledPoint& p) {
    return p.D_yy.value > 0.0 ? p.D_xy.value / p.D_yy.value : nan;
  };
  std::vector<ClaimPart> parts;
  parts.push_back(concave_mean_part(in, "mean_Dxy_over_Dyy", r, {}, Threshold::between(-0.1, 0.1),
                                    "D_xy/D_yy (xy from the instantaneous-corrected x displacement)"));
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json alpha_xx_instantaneous_diffusive(const ClaimInputs& in) {
  const ClaimText text{
      "alpha_xx_instantaneous_diffusive",
      "With the instantaneous mean-flow profile removed, the streamwise layer MSD is diffusive: "
      "alpha_xx close to 1 (taken as 0.9 to 1.1)",
      "Self-diffusivity computation and supplementary material: the instantaneous average "
      "profile yields a diffusive behaviour"};
  const auto alpha = [](const ScaledPoint& p) { return p.alpha_xx_instantaneous.value; };
  std::vector<ClaimPart> parts;
  parts.push_back(concave_mean_part(in, "mean_alpha_xx_instantaneous", alpha, {},
                                    Threshold::between(0.9, 1.1),
                                    "the log-log slope of the xx MSD, instantaneous correction"));
  const auto hom = [](const ScaledPoint& p) { return p.alpha_xx_instantaneous.value; };
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"homogeneous_mean_alpha_xx_whole_cell", homogeneous_mean(in.homogeneous, hom)},
                     {"note", "homogeneous: whole-cell non-affine MSD over its own fit lags"}});
}

json alpha_xx_time_averaged_superdiffusive(const ClaimInputs& in) {
  const ClaimText text{
      "alpha_xx_time_averaged_superdiffusive_with_gradient",
      "With the time-averaged mean-flow profile removed, the streamwise layer MSD is "
      "super-diffusive where the temperature gradient is strong (alpha_xx > 1 in the layers with "
      "d grad(T)/T > 0.5), and more so than in the other layers",
      "Self-diffusivity computation and supplementary material: time-space averaging may give "
      "super-diffusion, stronger where d grad T / T -> 1"};
  const auto alpha = [](const ScaledPoint& p) { return p.alpha_xx_time_averaged.value; };
  const auto strong = by_gradient(in.concave, true);
  const auto weak = by_gradient(in.concave, false);
  std::vector<ClaimPart> parts;
  ClaimPart s = concave_mean_part(in, "mean_alpha_xx_time_averaged_strong_gradient", alpha, strong,
                             Threshold::greater_than(1.0),
                             "alpha_xx (time-averaged correction) in the layers with d grad(T)/T > 0.5");
  if (std::isfinite(s.statistic.value)) parts.push_back(s);
  std::vector<double> a, b;
  std::vector<std::string> ca, cb;
  collect(in.concave, strong, alpha, a, ca);
  collect(in.concave, weak, alpha, b, cb);
  if (!a.empty() && !b.empty())
    parts.push_back({"alpha_xx_time_averaged_strong_minus_weak", cluster_difference(a, ca, b, cb),
                     Threshold::greater_than(0.0),
                     fmt::format("mean alpha_xx (time-averaged) over the {} strong-gradient layers "
                                 "minus that over the {} others; runs as clusters",
                                 a.size(), b.size())});
  const auto gap = [](const ScaledPoint& p) {
    return p.alpha_xx_time_averaged.value - p.alpha_xx_instantaneous.value;
  };
  std::vector<double> g;
  std::vector<std::string> cg;
  collect(in.concave, strong, gap, g, cg);
  const ClaimEstimate gm = cluster_mean(g, cg);
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"alpha_time_averaged_minus_instantaneous_strong_gradient",
                      {{"value", finite_or_null(gm.value)}, {"ci95", finite_or_null(gm.ci95)}, {"points", g.size()}}}});
}

json inertial_number_ranges(const ClaimInputs& in) {
  const ClaimText text{
      "inertial_number_ranges",
      "The concave flows span I_glob = V d / (H sqrt(g H)) = 0.14 to 1.4 (each end taken as matched "
      "within a factor 2): the paper's formula with the paper's own V, H and g",
      "Numerical methods: I_glob = 0.14-1.4 for g = 1e-7 to 1e-5"};
  std::vector<ClaimPart> parts;
  const ConcaveRun* smallest = nullptr;
  for (const ConcaveRun& r : in.runs)
    if (r.g > 0.0 && (!smallest || r.g < smallest->g)) smallest = &r;
  if (smallest) {
    const double formula = smallest->wall_velocity / (smallest->flow_height *
                                                      std::sqrt(smallest->g * smallest->flow_height));
    const double stated = 1.4 * std::sqrt(1e-7 / smallest->g);
    ClaimPart p{"I_glob_formula_over_stated", {formula / stated, 0.0}, Threshold::between(0.5, 2.0),
                fmt::format("V d / (H sqrt(g H)) with the paper's protocol, V = {:g} (2V/H = 1e-3), H = {:g}, "
                            "at g = {:g}: {:.3g}, against the stated {:.3g} (the formula's ratio is the same "
                            "at every g); a number of the paper's own statements, not a measurement",
                            smallest->wall_velocity, smallest->flow_height, smallest->g, formula, stated)};
    p.formula_only = true;
    parts.push_back(p);
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json local_inertial_numbers(const ClaimInputs& in) {
  const ClaimText text{
      "local_inertial_numbers",
      "The local inertial numbers of the concave flows span 4e-2 to 5 (each end taken as matched within "
      "a factor 2)",
      "Numerical methods: I_loc = 4e-2 to 5"};
  std::vector<ClaimPart> parts;
  const ProfileLayer* lo = nullptr;
  const ProfileLayer* hi = nullptr;
  for (const ConcaveRun& r : in.runs) {
    if (!r.measured()) continue;
    for (const ProfileLayer& l : r.layers) {
      if (!(l.inertial_number.value > 0.0)) continue;
      if (!lo || l.inertial_number.value < lo->inertial_number.value) lo = &l;
      if (!hi || l.inertial_number.value > hi->inertial_number.value) hi = &l;
    }
  }
  if (lo && hi) {
    parts.push_back({"I_loc_min_over_4e-2",
                     {lo->inertial_number.value / 4e-2, lo->inertial_number.ci95 / 4e-2},
                     Threshold::between(0.5, 2.0),
                     "smallest local I = gdot_l d / sqrt(p_l/rho) over the flowing layers not next "
                     "to a wall of the stationary unsplit runs, over the stated 4e-2"});
    parts.push_back({"I_loc_max_over_5", {hi->inertial_number.value / 5.0, hi->inertial_number.ci95 / 5.0},
                     Threshold::between(0.5, 2.0), "largest local I over the stated 5"});
  }
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json time_scale_separation(const ClaimInputs& in) {
  const ClaimText text{
      "time_scale_separation",
      "The contacts stay stiff: locally tau_gamma = 1/gdot_l > 2e2 tau_s in every concave layer, "
      "and tau_p = d / sqrt(p/rho) >> tau_s (taken as > 10 tau_s); homogeneous shear at "
      "tau_gamma ~ 1e3 tau_s",
      "Numerical methods: tau_gamma ~ 1e3 tau_s, locally > 2e2 tau_s; tau_p >> tau_s"};
  const ProfileLayer* fastest = nullptr;
  const ProfileLayer* softest = nullptr;
  for (const ConcaveRun& r : in.runs) {
    if (!r.measured()) continue;
    for (const ProfileLayer& l : r.layers) {
      if (std::isfinite(l.shear_rate.value) &&
          (!fastest || std::abs(l.shear_rate.value) > std::abs(fastest->shear_rate.value)))
        fastest = &l;
      if (l.pressure.value > 0.0 && (!softest || l.pressure.value > softest->pressure.value))
        softest = &l;
    }
  }
  std::vector<ClaimPart> parts;
  if (fastest) {
    const double g = std::abs(fastest->shear_rate.value);
    parts.push_back({"min_tau_gamma_over_tau_s", {1.0 / g, fastest->shear_rate.ci95 / (g * g)},
                     Threshold::greater_than(200.0),
                     "1/gdot_l (tau_s = sqrt(m/k_n) = 1) of the fastest-sheared layer"});
  }
  if (softest) {
    const double tau_p = 1.0 / std::sqrt(softest->pressure.value / rho);
    parts.push_back({"min_tau_p_over_tau_s", {tau_p, 0.5 * tau_p * softest->pressure.ci95 / softest->pressure.value},
                     Threshold::greater_than(10.0), "d / sqrt(p_l/rho) of the layer of highest pressure"});
  }
  if (std::isfinite(in.shear_rate_homogeneous) && in.shear_rate_homogeneous > 0.0)
    parts.push_back({"homogeneous_tau_gamma_over_tau_s", {1.0 / in.shear_rate_homogeneous, 0.0},
                     Threshold::between(5e2, 2e3), "1/gdot of the homogeneous runs (imposed)"});
  return claim_json(text, parts, in.tier, in.concave_measure_strain);
}

json stationarity(const ClaimInputs& in) {
  const ClaimText text{
      "stationarity",
      "The measured concave flows are stationary over their measuring windows (the halves and "
      "trend rules of the profiles pass for every unsplit run)",
      "Numerical methods: a preparation of ~1e4 strain (locally > 1e3) gives a stationary state"};
  std::size_t unsplit = 0, not_stationary = 0;
  json failing = json::array(), extended = json::array();
  // The tier's runs and those in the paper's 20 d cell (keys L20_...).
  std::vector<ConcaveRun> runs = in.runs;
  if (in.basis)
    for (ConcaveRun r : in.basis->runs_L20) {
      r.key = "L20_" + r.key;
      runs.push_back(r);
    }
  for (const ConcaveRun& r : runs) {
    if (r.extensions > 0)
      extended.push_back({{"run", r.key},
                          {"windows_turned_into_preparation", r.extensions},
                          {"preparation_added_strain", finite_or_null(r.extensions * r.extension_strain)},
                          {"stationary_now", r.stationary}});
    if (r.split) continue;
    ++unsplit;
    if (!r.stationary) {
      ++not_stationary;
      failing.push_back({{"run", r.key}, {"worst", r.stationarity}});
    }
  }
  std::vector<ClaimPart> parts;
  if (unsplit > 0)
    parts.push_back({"runs_not_stationary", {static_cast<double>(not_stationary), 0.0},
                     Threshold::less_than(0.5),
                     fmt::format("unsplit concave runs whose profiles fail the stationarity rules, "
                                 "of {}",
                                 unsplit)});
  return claim_json(text, parts, in.tier, in.concave_measure_strain,
                    {{"not_stationary", failing},
                     {"unsplit_runs", unsplit},
                     {"prepared_longer", extended},
                     {"rule", "a run whose window fails the rules is prepared longer: the window becomes "
                              "preparation and a new one is measured (figures/run_case.cmake; up to 3 times in "
                              "the resolved tier, none in the small tier, whose budget is the test time)"}});
}

json split_above_some_g(const ClaimInputs& in) {
  const ClaimText text{
      "split_above_some_g",
      "Above a g that depends on phi the centre of the concave flow empties and the system "
      "splits into two solid blocks",
      "Fig. 2 discussion: above a certain g the central zone is empty of particles"};
  std::map<double, std::vector<const ConcaveRun*>> by_phi;
  for (const ConcaveRun& r : in.runs) by_phi[r.phi_mean].push_back(&r);
  std::size_t splitting = 0, contradicting = 0;
  json per_phi = json::object();
  for (auto& [phi, runs] : by_phi) {
    std::ranges::sort(runs, [](auto* a, auto* b) { return a->g < b->g; });
    double first_split = nan;
    bool unsplit_after_split = false;
    for (const ConcaveRun* r : runs) {
      if (r->split && !std::isfinite(first_split)) first_split = r->g;
      if (!r->split && std::isfinite(first_split)) unsplit_after_split = true;
    }
    const bool monotone_split = std::isfinite(first_split) && !unsplit_after_split && !runs.front()->split;
    splitting += monotone_split;
    contradicting += unsplit_after_split;
    per_phi[fmt::format("{:.3f}", phi)] = {{"g_values", runs.size()},
                                           {"smallest_split_g", finite_or_null(first_split)},
                                           {"unsplit_above_a_split", unsplit_after_split}};
  }
  // A count decides only when some phi splits (reproduced) or a split is followed by an unsplit
  // run at larger g (not reproduced); no split at all leaves the claim open.
  std::vector<ClaimPart> parts;
  json j;
  if (splitting > 0 || contradicting > 0) {
    parts.push_back({"phi_with_a_split_above_a_g", {static_cast<double>(contradicting > 0 ? 0 : splitting), 0.0},
                     Threshold::greater_than(0.5),
                     "mean solid fractions whose runs are unsplit up to some g and split above it "
                     "(0 if a split is followed by an unsplit run at a larger g)"});
    j = claim_json(text, parts, in.tier, in.concave_measure_strain, {{"per_phi", per_phi}});
  } else {
    j = claim_json(text, parts, in.tier, in.concave_measure_strain, {{"per_phi", per_phi}});
    j["needed"] = {{"data_factor", nullptr},
                   {"basis", "no run of this tier splits: a larger g (or a smaller phi) is needed "
                             "to see where the split starts"}};
  }
  return j;
}

}  // namespace

std::string verdict(const ClaimEstimate& s, const Threshold& t) {
  if (!std::isfinite(s.value) || !std::isfinite(s.ci95) || s.ci95 < 0.0) return "unresolved";
  const double lo = s.value - s.ci95, hi = s.value + s.ci95;
  switch (t.kind) {
    case Threshold::Kind::above:
      if (lo > t.value) return "reproduced";
      if (hi < t.value) return "not reproduced";
      return "unresolved";
    case Threshold::Kind::below:
      if (hi < t.value) return "reproduced";
      if (lo > t.value) return "not reproduced";
      return "unresolved";
    case Threshold::Kind::inside:
      if (lo > t.lo && hi < t.hi) return "reproduced";
      if (hi < t.lo || lo > t.hi) return "not reproduced";
      return "unresolved";
  }
  return "unresolved";
}

double data_factor_needed(const ClaimEstimate& s, const Threshold& t) {
  if (!std::isfinite(s.value) || !std::isfinite(s.ci95)) return nan;
  double distance = 0.0;
  if (t.kind == Threshold::Kind::inside) {
    // Inside: the nearer edge; outside: the edge it must be shown to lie beyond.
    distance = (s.value > t.lo && s.value < t.hi) ? std::min(s.value - t.lo, t.hi - s.value)
                                                  : std::min(std::abs(s.value - t.lo),
                                                             std::abs(s.value - t.hi));
  } else {
    distance = std::abs(s.value - t.value);
  }
  if (!(distance > 0.0)) return nan;
  const double f = s.ci95 / distance;
  return f * f;
}

nlohmann::json threshold_json(const Threshold& t) {
  switch (t.kind) {
    case Threshold::Kind::above:
      return {{"kind", "greater than"}, {"value", t.value}};
    case Threshold::Kind::below:
      return {{"kind", "less than"}, {"value", t.value}};
    case Threshold::Kind::inside:
      return {{"kind", "between"}, {"lo", t.lo}, {"hi", t.hi}};
  }
  return nullptr;
}

ClaimEstimate cluster_mean(const std::vector<double>& values,
                           const std::vector<std::string>& clusters) {
  if (values.empty()) return {};
  const double m = mean(values);
  std::map<std::string, double> sums;
  for (std::size_t i = 0; i < values.size(); ++i) sums[clusters[i]] += values[i] - m;
  if (sums.size() < 2) return {m, nan};
  const double G = static_cast<double>(sums.size());
  const double n = static_cast<double>(values.size());
  double var = 0.0;
  for (const auto& [key, s] : sums) var += s * s;
  var *= G / (G - 1.0) / (n * n);
  return {m, student_t_975(sums.size() - 1) * std::sqrt(var)};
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

nlohmann::json evaluate_claims(const ClaimInputs& in) {
  json list = json::array();
  list.push_back(s_shaped_profiles(in));
  list.push_back(strong_temperature_gradients(in));
  list.push_back(k_homogeneous(in));
  list.push_back(anisotropy_xx_gt_yy(in));
  list.push_back(dilute_growth(in));
  list.push_back(shear_scaling_fails_with_gradient_claim(in));
  list.push_back(temperature_scaling_better_claim(in, "yy"));
  list.push_back(temperature_scaling_better_claim(in, "xx"));
  list.push_back(kinetic_theory_ratio(in));
  list.push_back(alpha_yy_diffusive(in));
  list.push_back(Dxy_zero(in));
  list.push_back(alpha_xx_instantaneous_diffusive(in));
  list.push_back(alpha_xx_time_averaged_superdiffusive(in));
  list.push_back(inertial_number_ranges(in));
  list.push_back(local_inertial_numbers(in));
  list.push_back(time_scale_separation(in));
  list.push_back(stationarity(in));
  list.push_back(split_above_some_g(in));
  return list;
}

namespace {

std::string number(const json& v) {
  if (!v.is_number()) return "n/a";
  const double x = v.get<double>();
  return fmt::format("{:.3g}", x);
}

std::string threshold_text(const json& t) {
  if (!t.is_object()) return "n/a";
  const std::string kind = t["kind"];
  if (kind == "between") return fmt::format("{} to {}", number(t["lo"]), number(t["hi"]));
  return fmt::format("{} {}", kind == "greater than" ? ">" : "<", number(t["value"]));
}

std::string cell(std::string s) {
  std::ranges::replace(s, '|', '/');
  return s;
}

}  // namespace

namespace {
// One row of the tables: a claim, or an alternative of one (listed after it, under its id).
struct ClaimRow {
  std::string id, parent, claim, paper, statistic, interval, threshold, verdict, needed;
};

std::vector<ClaimRow> claim_rows(const nlohmann::json& claims) {
  std::vector<ClaimRow> rows;
  const auto row = [](const json& c, const std::string& parent, const std::string& claim) {
    const json& s = c["statistic"];
    std::string needed = "";
    if (c["needed"].is_object()) {
      const json& n = c["needed"];
      needed = n["data_factor"].is_number()
                   ? fmt::format("{}x the data (measuring strain {} per run)", number(n["data_factor"]),
                                 number(n["measure_strain"]))
                   : cell(n["basis"].get<std::string>());
    }
    const std::string interval =
        s["value"].is_number() && s["ci95"].is_number()
            ? fmt::format("{} +- {}", number(s["value"]), number(s["ci95"]))
            : "n/a";
    return ClaimRow{c["id"].get<std::string>(), parent, cell(claim), cell(c["paper"].get<std::string>()),
                    cell(s["name"].get<std::string>()), interval, threshold_text(c["threshold"]),
                    c["verdict"].get<std::string>(), needed};
  };
  for (const json& c : claims) {
    const std::string id = c["id"].get<std::string>();
    rows.push_back(row(c, id, c["claim"].get<std::string>()));
    if (c.contains("alternatives"))
      for (const json& a : c["alternatives"])
        rows.push_back(row(a, id, fmt::format("the same with {}", a["g0"].get<std::string>())));
  }
  return rows;
}
}  // namespace

std::string claims_table(const nlohmann::json& claims) {
  std::string out =
      "| claim | paper | statistic | 95% interval | threshold | verdict | would decide it |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const ClaimRow& r : claim_rows(claims))
    out += fmt::format("| `{}`: {} | {} | {} | {} | {} | **{}** | {} |\n", r.id, r.claim, r.paper, r.statistic,
                       r.interval, r.threshold, r.verdict, r.needed);
  return out;
}

std::string verdict_table(const nlohmann::json& claims) {
  std::string out =
      "| claim | verdict | statistic | 95% interval | threshold | would decide it |\n"
      "|---|---|---|---|---|---|\n";
  for (const ClaimRow& r : claim_rows(claims))
    out += fmt::format("| [`{}`](#claim-{}) | **{}** | {} | {} | {} | {} |\n", r.id, r.parent, r.verdict,
                       r.statistic, r.interval, r.threshold, r.needed);
  return out;
}

}  // namespace granular_analysis
