// The slope claims of Figs. 3 and 4 (paper/methods.md, section 10, "The slope statistic"): within
// each concave run, does a layer's departure from the shear-rate scaling follow its temperature
// excess over homogeneous shear? Per layer
//   y = ln(D / (gdot_l d^2 k(phi_l)))                 k: the reference's D/(gdot d^2) over the layer's lags
//   x = 1/2 ln(T_l / (theta(phi_l) gdot_l^2 d^2))     theta: the reference's T/(gdot d)^2
// and b, the slope of y against x, is 1 if D follows d sqrt(T) and 0 if it follows gdot d^2. The
// paper's claim is b > 0.5. Levels of k and theta cancel (constant shifts of x and y); so does any
// level common to a run when the slope is taken within runs (the headline).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "granular_analysis/claims/estimators.hpp"
#include "granular_analysis/core/cluster_robust.hpp"
#include "granular_analysis/core/common.hpp"
#include "scaling_choices.hpp"

namespace granular_analysis {

using namespace scaling_choices;
using nlohmann::json;

namespace {

// theta(phi) = T / (gdot d)^2 of a reference's nodes (its base's, for a level reference), linear in
// phi between the nodes, with d ln theta / d ln T_node and the nodes' relative standard errors.
struct ThetaAt {
  bool ok = false;
  double theta = nan;
  std::vector<std::size_t> node;
  std::vector<double> weight, se_rel;
};

ThetaAt theta_at(const Reference& ref, double phi) {
  const Reference* r = &ref;
  while (r->kind == Reference::Kind::level && r->base) r = r->base.get();
  std::vector<std::size_t> idx;
  for (std::size_t j = 0; j < r->nodes.size(); ++j) {
    const ReferenceNode& n = r->nodes[j];
    if (n.T > 0.0 && n.shear_rate > 0.0 && std::isfinite(n.phi)) idx.push_back(j);
  }
  ThetaAt out;
  if (idx.size() < 2 || !std::isfinite(phi) || phi < r->nodes[idx.front()].phi || phi > r->nodes[idx.back()].phi)
    return out;
  std::size_t k = 1;
  while (k + 1 < idx.size() && r->nodes[idx[k]].phi < phi) ++k;
  const ReferenceNode& a = r->nodes[idx[k - 1]];
  const ReferenceNode& b = r->nodes[idx[k]];
  const double w = (phi - a.phi) / (b.phi - a.phi);
  const double ta = a.T / (a.shear_rate * a.shear_rate * d * d), tb = b.T / (b.shear_rate * b.shear_rate * d * d);
  out.theta = (1.0 - w) * ta + w * tb;
  out.ok = out.theta > 0.0;
  const auto rel = [](const ReferenceNode& n) {
    return std::isfinite(n.T_ci95) ? n.T_ci95 / estimators::z975 / n.T : 0.0;
  };
  out.node = {idx[k - 1], idx[k]};
  out.weight = {(1.0 - w) * ta / out.theta, w * tb / out.theta};
  out.se_rel = {rel(a), rel(b)};
  return out;
}

// A layer of the slope: x, y, their measurement noise (from the blocks), and how the shared noise
// of the reference moves them (per source: d value / d ln source times its relative error).
struct SlopePoint {
  double x = nan, y = nan, var_x = nan, var_y = nan, cov_xy = nan;
  double wall_distance = nan, g = nan;
  std::string cluster, run;
  std::vector<std::pair<std::size_t, double>> y_source, x_source;
};

bool in_layers(const ScaledPoint& p, const std::string& layers) {
  // The outermost layer of the scalings on each side sits 1.5 d from the wall plane; its
  // temperature excess is there at g = 0 too (heat from the walls' slip), so the headline leaves
  // it out: bulk layers are those more than 2 d from the wall plane.
  const bool wall_side = std::isfinite(p.wall_distance) && p.wall_distance <= 2.0;
  if (layers == "all") return true;
  if (layers == "wall_side") return wall_side;
  return !wall_side;
}

std::vector<SlopePoint> slope_points(const Reference& ref, const std::vector<ScaledPoint>& pts, Quantity q,
                                     const ScalingChoice& c, std::size_t& outside) {
  std::vector<SlopePoint> out;
  for (const ScaledPoint& p : pts) {
    if (!in_layers(p, c.layers)) continue;
    const ClaimEstimate S = scaled_value(p, q, c.fit);
    const ClaimEstimate& T = c.window_T ? p.T_window : p.T;
    const double gdot = std::abs(p.shear_rate.value);
    if (!(S.value > 0.0) || !std::isfinite(S.ci95) || !(T.value > 0.0) || !(gdot > 0.0)) continue;
    const ReferenceAt at = ref.at(p, q, c.fit);
    const ThetaAt th = theta_at(ref, p.phi);
    if (!at.ok || !th.ok) {
      ++outside;
      continue;
    }
    SlopePoint s;
    s.y = std::log(S.value / at.H);
    s.x = 0.5 * std::log(T.value / (th.theta * gdot * gdot * d * d));
    const double se_S = standard_error(S, p.student_t) / S.value;
    const double se_T = std::isfinite(T.ci95) ? standard_error(T, p.student_t) / T.value : 0.0;
    const double se_g = std::isfinite(p.shear_rate.ci95) ? standard_error(p.shear_rate, p.student_t) / gdot : 0.0;
    // gdot_l enters both: y through D/(gdot d^2), x through 1/gdot; D's and T's errors taken as
    // independent.
    s.var_y = se_S * se_S;
    s.var_x = 0.25 * se_T * se_T + se_g * se_g;
    s.cov_xy = se_g * se_g;
    s.wall_distance = p.wall_distance;
    s.g = p.g;
    // The points come with runs as clusters; the chain of preparation where the clusters are chains.
    s.run = p.cluster;
    s.cluster = c.clusters == "chains" && !p.chain.empty() ? p.chain : p.cluster;
    for (std::size_t k = 0; k < at.source.size(); ++k)
      s.y_source.emplace_back(at.source[k], -at.weight[k] * at.se_rel[k]);
    for (std::size_t k = 0; k < th.node.size(); ++k)
      s.x_source.emplace_back(th.node[k], -0.5 * th.weight[k] * th.se_rel[k]);
    out.push_back(std::move(s));
  }
  return out;
}

// The slope and everything reported beside it.
struct SlopeResult {
  Evaluated e;
  double reliability = nan, corrected = nan;
  json leverage = json::array();
};

SlopeResult slope_of(const ClaimInputs& in, const ScalingChoice& c, Quantity q) {
  SlopeResult r;
  const ReferenceHolder ref = reference_of(in, c.reference);
  if (!ref.ref) {
    r.e.note = "reference " + c.reference + " not available";
    return r;
  }
  // The runs carry the fixed effects whatever the clusters (runs or chains).
  ScalingChoice by_run = c;
  by_run.clusters = "runs";
  std::size_t outside = 0;
  const std::vector<SlopePoint> sp = slope_points(*ref.ref, points_of(in, by_run), q, c, outside);
  std::vector<double> x, y;
  std::vector<std::string> clusters, groups;
  for (const SlopePoint& s : sp) {
    x.push_back(s.x);
    y.push_back(s.y);
    clusters.push_back(s.cluster);
    groups.push_back(s.run);
  }
  r.e.points = sp.size();
  r.e.outside_range = outside;
  r.e.runs = run_count(groups);
  if (sp.size() < 3) {
    r.e.note = "fewer than 3 layers";
    return r;
  }
  const bool within = c.estimator != "pooled";
  const RobustEstimate b = cr2_slope(x, y, clusters, groups, within);
  // Demeaned x and y (within runs, or over all points), the slope's sums.
  std::map<std::string, std::pair<double, double>> mean_of;
  std::map<std::string, double> count_of;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const std::string key = within ? groups[i] : "all";
    mean_of[key].first += x[i];
    mean_of[key].second += y[i];
    count_of[key] += 1.0;
  }
  std::vector<double> xt(sp.size()), yt(sp.size());
  double Sxx = 0.0, Sxy = 0.0, var_x_sum = 0.0, cov_sum = 0.0, noise = 0.0;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const std::string key = within ? groups[i] : "all";
    const double n = count_of[key];
    xt[i] = x[i] - mean_of[key].first / n;
    yt[i] = y[i] - mean_of[key].second / n;
    Sxx += xt[i] * xt[i];
    Sxy += xt[i] * yt[i];
    var_x_sum += (1.0 - 1.0 / n) * sp[i].var_x;
    cov_sum += (1.0 - 1.0 / n) * sp[i].cov_xy;
  }
  if (!(Sxx > 0.0)) {
    r.e.note = "no spread of x";
    return r;
  }
  const double bv = Sxy / Sxx;
  for (std::size_t i = 0; i < sp.size(); ++i)
    noise += xt[i] * xt[i] * (sp[i].var_y + bv * bv * sp[i].var_x - 2.0 * bv * sp[i].cov_xy);
  noise /= Sxx * Sxx;
  // The reference's shared noise, by the delta method over its sources.
  std::map<std::size_t, double> dy, dx;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    for (const auto& [src, v] : sp[i].y_source) dy[src] += xt[i] / Sxx * v;
    for (const auto& [src, v] : sp[i].x_source) dx[src] += (yt[i] - 2.0 * bv * xt[i]) / Sxx * v;
  }
  double shared = 0.0;
  for (const auto& [src, v] : dy) shared += v * v;
  for (const auto& [src, v] : dx) shared += v * v;
  const RobustEstimate total = with_shared_noise(b, std::sqrt(shared));
  r.reliability = 1.0 - var_x_sum / Sxx;
  r.corrected = r.reliability > 0.0 ? (Sxy - cov_sum) / (Sxx - var_x_sum) : nan;
  if (c.estimator == "corrected") {
    r.e.statistic = {r.corrected, r.reliability > 0.0 ? total.ci95 / r.reliability : nan, total.dof};
  } else {
    r.e.statistic = estimators::estimate_of(total);
  }
  const double se = total.se;
  r.e.variance = {std::min(1.0, noise / (se * se)), static_cast<double>(b.clusters)};
  // Leverage: the share of the slope's sum of squares each distance from the wall carries.
  std::map<double, std::pair<double, int>> by_distance;
  std::map<double, double> mean_x;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const double key = std::isfinite(sp[i].wall_distance) ? std::round(sp[i].wall_distance * 2.0) / 2.0 : -1.0;
    by_distance[key].first += xt[i] * xt[i] / Sxx;
    by_distance[key].second += 1;
    mean_x[key] += sp[i].x;
  }
  for (const auto& [dist, v] : by_distance)
    r.leverage.push_back({{"wall_distance", dist},
                          {"layers", v.second},
                          {"share_of_sum_of_squares", v.first},
                          {"mean_x", mean_x[dist] / v.second}});
  r.e.note = fmt::format("{} layers of {} runs ({} clusters, {}), {}; reliability of x {:.3f}; {:.1f} degrees of "
                         "freedom",
                         sp.size(), r.e.runs, b.clusters, c.clusters, within ? "within runs" : "pooled",
                         r.reliability, total.dof);
  return r;
}

// The wall-side layers' temperature excess at g <= 1e-7 (near g = 0) and at larger g: it is there
// without a body force.
json wall_side_excess(const ClaimInputs& in, const ScalingChoice& h, Quantity q) {
  ScalingChoice c = h;
  c.layers = "wall_side";
  const ReferenceHolder ref = reference_of(in, c.reference);
  if (!ref.ref) return nullptr;
  std::size_t outside = 0;
  const std::vector<SlopePoint> sp = slope_points(*ref.ref, points_of(in, c), q, c, outside);
  ScalingChoice b = h;
  b.layers = "bulk";
  const std::vector<SlopePoint> bulk = slope_points(*ref.ref, points_of(in, b), q, b, outside);
  const auto mean_x = [](const std::vector<SlopePoint>& v, bool low_g) {
    std::vector<double> xs;
    for (const SlopePoint& s : v)
      if (std::isfinite(s.g) && (low_g ? s.g <= 1.0001e-7 : s.g > 1.0001e-7)) xs.push_back(s.x);
    return xs.empty() ? json(nullptr) : json{{"mean_x", mean(xs)}, {"layers", xs.size()}};
  };
  return {{"wall_side_at_g_le_1e-07", mean_x(sp, true)},
          {"wall_side_at_larger_g", mean_x(sp, false)},
          {"bulk_at_g_le_1e-07", mean_x(bulk, true)},
          {"bulk_at_larger_g", mean_x(bulk, false)},
          {"note", "mean temperature excess x of the layers 1.5 d from the wall plane (the outermost of the "
                   "scalings) and of the bulk layers, near g = 0 and above: an excess already there at g = 1e-7 "
                   "is the walls', not the gradient's that gravity makes"}};
}

}  // namespace

std::map<std::string, RunDeparture> run_departures(const Reference& ref, const std::vector<ScaledPoint>& points,
                                                   Quantity q) {
  ScalingChoice c;
  std::size_t outside = 0;
  std::map<std::string, std::vector<const SlopePoint*>> by_run;
  const std::vector<SlopePoint> sp = slope_points(ref, points, q, c, outside);
  for (const SlopePoint& s : sp) by_run[s.run].push_back(&s);
  std::map<std::string, RunDeparture> out;
  for (const auto& [run, v] : by_run) {
    RunDeparture dep;
    double mx = 0.0, my = 0.0;
    for (const SlopePoint* s : v) {
      mx += s->x / static_cast<double>(v.size());
      my += s->y / static_cast<double>(v.size());
    }
    double sxx = 0.0, sxy = 0.0;
    for (const SlopePoint* s : v) {
      sxx += (s->x - mx) * (s->x - mx);
      sxy += (s->x - mx) * (s->y - my);
    }
    dep.mean_y = my;
    dep.slope = v.size() >= 3 && sxx > 0.0 ? sxy / sxx : nan;
    out[run] = dep;
  }
  return out;
}

double reference_theta(const Reference& ref, double phi) { return theta_at(ref, phi).theta; }

SlopeScores slope_run_scores(const ClaimInputs& in, Quantity q) {
  SlopeScores out;
  ScalingChoice h = headline_choice(in, "all");
  if (has_cell(in, "both")) h.cell = "both";
  h.clusters = "runs";
  out.reference = h.reference;
  const ReferenceHolder ref = reference_of(in, h.reference);
  if (!ref.ref) return out;
  std::size_t outside = 0;
  const std::vector<SlopePoint> sp = slope_points(*ref.ref, points_of(in, h), q, h, outside);
  std::map<std::string, std::vector<const SlopePoint*>> by_run;
  for (const SlopePoint& s : sp) by_run[s.run].push_back(&s);
  std::map<std::string, std::pair<double, double>> mean_of;
  double Sxx = 0.0, Sxy = 0.0;
  for (const auto& [run, v] : by_run) {
    double mx = 0.0, my = 0.0;
    for (const SlopePoint* s : v) {
      mx += s->x / static_cast<double>(v.size());
      my += s->y / static_cast<double>(v.size());
    }
    mean_of[run] = {mx, my};
    for (const SlopePoint* s : v) {
      Sxx += (s->x - mx) * (s->x - mx);
      Sxy += (s->x - mx) * (s->y - my);
    }
  }
  if (!(Sxx > 0.0)) return out;
  out.slope = Sxy / Sxx;
  for (const auto& [run, v] : by_run) {
    SlopeRunScore r{run, 0.0, 0.0};
    for (const SlopePoint* s : v) {
      const double xt = s->x - mean_of[run].first, yt = s->y - mean_of[run].second;
      r.leverage += xt * xt;
      r.score += xt * (yt - out.slope * xt);
    }
    out.runs.push_back(r);
  }
  return out;
}

std::vector<SlopeLayer> slope_layers(const ClaimInputs& in, Quantity q) {
  ScalingChoice h = headline_choice(in, "all");
  if (has_cell(in, "both")) h.cell = "both";
  h.clusters = "runs";
  const ReferenceHolder ref = reference_of(in, h.reference);
  if (!ref.ref) return {};
  ScalingChoice all = h;
  all.layers = "all";
  std::size_t outside = 0;
  const std::vector<ScaledPoint> pts = points_of(in, all);
  // The run means over the bulk layers (the headline's), then every layer against them.
  std::map<std::string, std::pair<double, double>> sum;
  std::map<std::string, double> count;
  const std::vector<SlopePoint> bulk = slope_points(*ref.ref, points_of(in, h), q, h, outside);
  for (const SlopePoint& s : bulk) {
    sum[s.run].first += s.x;
    sum[s.run].second += s.y;
    count[s.run] += 1.0;
  }
  std::map<std::string, int> flows_of;
  for (const ScaledPoint& p : pts)
    flows_of[p.cluster] = p.flows == "design" ? 2 : (p.cluster.rfind("L20_", 0) == 0 ? 1 : 0);
  std::vector<SlopeLayer> out;
  for (const SlopePoint& s : slope_points(*ref.ref, pts, q, all, outside)) {
    if (!count.contains(s.run)) continue;
    SlopeLayer l;
    l.x = s.x;
    l.y = s.y;
    l.x_in_run = s.x - sum[s.run].first / count[s.run];
    l.y_in_run = s.y - sum[s.run].second / count[s.run];
    l.flows = flows_of[s.run];
    l.wall_side = std::isfinite(s.wall_distance) && s.wall_distance <= 2.0;
    out.push_back(l);
  }
  return out;
}

json temperature_slope_claim(const ClaimInputs& in, const std::string& component) {
  const bool yy = component == "yy";
  const ClaimText text{
      "diffusivity_follows_temperature_" + component,
      fmt::format("Within a concave flow, a layer's D_{0} departs from the shear-rate scaling in proportion "
                  "to its temperature excess over homogeneous shear, as D_{0} proportional to d sqrt(T) "
                  "requires: the slope b of ln(D_{0}/(gdot d^2 k)) against 1/2 ln(T/(theta gdot^2 d^2)) is "
                  "above 1/2 (1: D follows sqrt(T); 0: it follows the shear rate)",
                  component),
      "Figs. 3 and 4 and the conclusions: D/(d sqrt T) superposes the concave layers on homogeneous shear, "
      "D/(gdot d^2) does not where the temperature gradient is strong"};
  const Quantity q = yy ? Quantity::yy_gdot : Quantity::xx_gdot;
  const auto evaluate = [&](const ScalingChoice& c) { return slope_of(in, c, q).e; };
  // Headline: every run of both cells (a slope within runs carries no level of the cell), so that
  // the runs of the 10 x 10 x 20 d family and of the paper's 20 d cell decide it together; each
  // cell alone is an alternative, and their difference says whether the lateral size moves it.
  ScalingChoice h = headline_choice(in, "all");
  if (has_cell(in, "both")) h.cell = "both";
  h.layers = "bulk";
  h.estimator = "within";
  const SlopeResult head = slope_of(in, h, q);
  json lateral = nullptr;
  if (h.cell == "both") {
    ScalingChoice c10 = h, c20 = h;
    c10.cell = "L10";
    c20.cell = "L20";
    const ClaimEstimate b10 = slope_of(in, c10, q).e.statistic, b20 = slope_of(in, c20, q).e.statistic;
    lateral = {{"L20_minus_L10", finite_or_null(b20.value - b10.value)},
               {"ci95", finite_or_null(std::hypot(b10.ci95, b20.ci95))},
               {"note", "the slope of the 20 x 20 x 20 d runs minus that of the 10 x 10 x 20 d runs, intervals combined "
                        "as independent (the cells' runs share the chains of preparation at one phi, so the combined "
                        "interval is approximate)"}};
  }
  json statistics = {{"reliability_of_x", finite_or_null(head.reliability)},
                     {"errors_in_variables_corrected_slope", finite_or_null(head.corrected)},
                     {"leverage", head.leverage},
                     {"wall_side_layers", wall_side_excess(in, h, q)},
                     {"lateral_size", lateral}};
  const std::string method =
      "least-squares slope of y = ln(D/(gdot_l d^2 k(phi_l))) against x = 1/2 ln(T_l/(theta(phi_l) gdot_l^2 "
      "d^2)) within runs (a level per run), over the bulk layers (more than 2 d from the wall plane) of the runs "
      "of both cells; CR2 interval with runs as clusters (Bell-McCaffrey degrees of freedom) plus the reference's "
      "shared noise";
  json j = decide(in, text, h, Threshold::greater_than(0.5), "slope_b", method, evaluate, {},
                  {"reference_shape", "cell_both", "T", "fit", "clusters", "layers", "estimator", "flows", "flows_L20"},
                  statistics, true);
  j["details"]["layers_used"] =
      "bulk: the layers of the scalings more than 2 d from the wall plane; the outermost layer of the scalings "
      "on each side (1.5 d from it) carries a temperature excess at g = 0 as well (statistics.wall_side_layers) "
      "and is an alternative (layers all, wall_side)";
  return j;
}

}  // namespace granular_analysis
